#!/usr/bin/env python3
"""Writes tests/fixtures/sal_reference.json: SAL over a fixed band and the reference SPARC,
computed by an independent numpy implementation, for signals stored in the same file.

The test `features::sal::tests::matches_the_numpy_reference` compares locomap's SpectralArcLength
with these values to 1e-9. Neither shares code with locomap: the formulas follow the papers.

SAL (the paper's fixed band, after Balasubramanian et al. 2015): remove the mean, magnitude of the
FFT zero-padded to 2^(ceil(log2 N) + 4), normalised by its maximum; over the bins with
lo <= f <= hi, SAL = -sum sqrt((df / (hi - lo))^2 + dM^2).
SPARC (Balasubramanian's reference code, no mean removal): bins with f <= fc, trimmed to the
first..last bin whose magnitude >= the amplitude threshold, arc length with df normalised by the
trimmed band's width.

Usage: python3 -m venv /tmp/py && /tmp/py/bin/pip install numpy &&
       /tmp/py/bin/python scripts/sal_reference.py
"""

import json
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent.parent / "tests" / "fixtures" / "sal_reference.json"


def spectrum(x, fs, pad=4, demean=True):
    x = np.asarray(x, dtype=np.float64)
    if demean:
        x = x - x.mean()
    nfft = int(2 ** (np.ceil(np.log2(len(x))) + pad))
    m = np.abs(np.fft.rfft(x, nfft))
    if not np.isfinite(m.max()) or m.max() <= 0:
        return None, None
    return m / m.max(), np.arange(len(m)) * fs / nfft


def sal(x, fs, lo, hi):
    m, f = spectrum(x, fs)
    if m is None:
        return -1.0
    sel = (f >= lo) & (f <= hi)
    ms = m[sel]
    if len(ms) < 2:
        return -1.0
    df = f[1] - f[0]
    return float(-np.sum(np.sqrt((df / (hi - lo)) ** 2 + np.diff(ms) ** 2)))


def sparc(x, fs, fc, amp):
    m, f = spectrum(x, fs, demean=False)
    if m is None:
        return -1.0
    sel = f <= fc
    ms, fs_ = m[sel], f[sel]
    idx = np.nonzero(ms >= amp)[0]
    if len(idx) == 0 or idx[-1] <= idx[0]:
        return -1.0
    ms, fs_ = ms[idx[0] : idx[-1] + 1], fs_[idx[0] : idx[-1] + 1]
    return float(-np.sum(np.sqrt((np.diff(fs_) / (fs_[-1] - fs_[0])) ** 2 + np.diff(ms) ** 2)))


def signals():
    rng = np.random.default_rng(20261214)
    for fs in (100.0, 200.0, 400.0):
        for n in (int(fs), int(fs) + 1):  # a 1 s window, even and odd
            t = np.arange(n) / fs
            yield f"white noise {fs:.0f} Hz n={n}", fs, rng.normal(0.0, 0.3, n)
            yield f"chirp 5-45 Hz {fs:.0f} Hz n={n}", fs, np.sin(2 * np.pi * (5 * t + 20 * t * t))
            yield (
                f"two tones 8 + 27 Hz {fs:.0f} Hz n={n}",
                fs,
                np.sin(2 * np.pi * 8 * t) + 0.4 * np.sin(2 * np.pi * 27 * t + 0.3),
            )
            # Real-looking gyro: body motion at 1.3 Hz, vibration at 24 Hz growing with a bump,
            # sensor noise and a bias.
            bump = np.exp(-(((t - 0.6) / 0.1) ** 2))
            yield (
                f"imu-like {fs:.0f} Hz n={n}",
                fs,
                0.05
                + 0.2 * np.sin(2 * np.pi * 1.3 * t)
                + 0.08 * (1 + 3 * bump) * np.sin(2 * np.pi * 24 * t + 1.1)
                + rng.normal(0.0, 0.02, n),
            )


def main():
    cases = []
    for name, fs, x in signals():
        cases.append(
            {
                "name": name,
                "fs_hz": fs,
                "signal": [float(v) for v in x],
                "sal_20_35": sal(x, fs, 20.0, 35.0),
                "sal_10_45": sal(x, fs, 10.0, 45.0),
                "sparc_10_005": sparc(x, fs, 10.0, 0.05),
                "sparc_40_01": sparc(x, fs, 40.0, 0.1),
            }
        )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    # repr floats round-trip exactly.
    OUT.write_text(json.dumps({"numpy": np.__version__, "cases": cases}, indent=0) + "\n")
    print(f"{OUT}: {len(cases)} cases")


if __name__ == "__main__":
    main()
