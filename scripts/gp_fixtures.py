#!/usr/bin/env python3
"""Writes tests/fixtures/models/gp_sklearn.json: Gaussian-process predictions computed by
scikit-learn, the independent reference for locomap's exact GP (src/models/gp.rs).

Usage: python scripts/gp_fixtures.py   (needs numpy and scikit-learn from PyPI)

Descriptors are (land-cover index, slope [deg]); scikit-learn sees them as the one-hot vector of
the land cover followed by slope / slope_unit_deg, which is what locomap's kernel distance means.
Kernel: ConstantKernel(amplitude) * RBF(length_scale) + WhiteKernel(noise) — or Matern(nu=0.5),
the exponential kernel — with optimizer=None, normalize_y=False (prior mean 0) and alpha=0 (no
jitter: the WhiteKernel is the noise), fitted on
cost - prior_mean so that locomap's constant prior mean is checked too. scikit-learn's
predictive std includes the WhiteKernel's noise; the latent sd written here removes it
(sqrt(std^2 - noise)), which is what locomap reports.
"""
import json
import pathlib

import numpy as np
import sklearn
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel

LAND_COVERS = 3


def encode(lc, slope, unit):
    x = np.zeros((len(lc), LAND_COVERS + 1))
    x[np.arange(len(lc)), lc] = 1.0
    x[:, LAND_COVERS] = np.asarray(slope) / unit
    return x


def case(rng, name, shape, n, amplitude, length_scale, noise, unit, prior_mean):
    lc = rng.integers(0, LAND_COVERS, size=n)
    slope = rng.uniform(-30, 30, size=n)
    cost = 0.2 + 0.1 * lc + 0.004 * slope + 0.0002 * slope**2 + rng.normal(0, 0.03, size=n)
    t_lc = rng.integers(0, LAND_COVERS, size=25)
    t_slope = rng.uniform(-40, 40, size=25)
    shape_kernel = (RBF(length_scale=length_scale) if shape == "rbf"
                    else Matern(length_scale=length_scale, nu=0.5))
    kernel = ConstantKernel(amplitude) * shape_kernel + WhiteKernel(noise)
    gp = GaussianProcessRegressor(kernel=kernel, optimizer=None, normalize_y=False, alpha=0.0)
    gp.fit(encode(lc, slope, unit), cost - prior_mean)
    mean, std = gp.predict(encode(t_lc, t_slope, unit), return_std=True)
    latent = np.sqrt(np.maximum(std**2 - noise, 0.0))
    return {
        "name": name,
        "kernel": shape,
        "amplitude": amplitude,
        "length_scale": length_scale,
        "noise": noise,
        "slope_unit_deg": unit,
        "prior_mean": prior_mean,
        "train": [[int(a), float(b), float(c)] for a, b, c in zip(lc, slope, cost)],
        "test": [[int(a), float(b)] for a, b in zip(t_lc, t_slope)],
        "mean": [float(m + prior_mean) for m in mean],
        "latent_sd": [float(s) for s in latent],
        "log_marginal_likelihood": float(gp.log_marginal_likelihood_value_),
    }


def main():
    rng = np.random.default_rng(19)
    cases = [
        case(rng, "rbf_prior_mean_0", "rbf", 60, 0.04, 1.3, 0.002, 10.0, 0.0),
        case(rng, "rbf_prior_mean_0.3", "rbf", 120, 0.02, 0.7, 0.001, 10.0, 0.3),
        case(rng, "exponential", "exponential", 80, 0.03, 2.0, 0.003, 15.0, 0.25),
    ]
    out = pathlib.Path(__file__).resolve().parent.parent / "tests/fixtures/models/gp_sklearn.json"
    out.write_text(json.dumps({"written_by": f"scripts/gp_fixtures.py, scikit-learn {sklearn.__version__}",
                               "cases": cases}, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
