#!/usr/bin/env python3
"""Checks the paper's Table 6 (Husky's final costs) against its Table 5 (Husky's aggregated L)
by the paper's own Eq. 6-7 with w = (1, 0.5) and rho = 0.95, from the transcriptions in
tests/fixtures/paper/. Standard library only; independent of locomap's code.

Run: python3 scripts/paper_tables.py
"""

import csv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIX = ROOT / "tests" / "fixtures" / "paper"
W_V, W_S, RHO = 1.0, 0.5, 0.95


def main():
    t5 = {
        (int(r["slope_class"]), r["land_cover"]): (float(r["l_velocity"]), float(r["l_smoothness"]))
        for r in csv.DictReader(open(FIX / "husky_table5.csv"))
    }
    t6 = {
        (int(r["slope_class"]), r["land_cover"]): float(r["cost"])
        for r in csv.DictReader(open(FIX / "husky_table6.csv"))
    }
    close, at_edge, one_without_limit, fit_rows = [], [], [], []
    for key, (lv, ls) in sorted(t5.items()):
        c = 1.0 if max(lv, ls) >= RHO else min(W_V * lv + W_S * ls, 1.0)
        printed = t6[key]
        if abs(c - printed) < 0.02 - 1e-9:
            close.append(key)
        elif abs(c - printed) <= 0.02 + 1e-9:
            at_edge.append(key)
        if printed == 1.0 and max(lv, ls) < RHO:
            one_without_limit.append((key, round(W_V * lv + W_S * ls, 3)))
        if printed < 1.0:
            fit_rows.append((lv, ls, printed))
    # Least squares printed = a*Lv + b*Ls (no intercept), by the normal equations.
    svv = sum(v * v for v, _, _ in fit_rows)
    sss = sum(s * s for _, s, _ in fit_rows)
    svs = sum(v * s for v, s, _ in fit_rows)
    svy = sum(v * y for v, _, y in fit_rows)
    ssy = sum(s * y for _, s, y in fit_rows)
    det = svv * sss - svs * svs
    a = (svy * sss - ssy * svs) / det
    b = (ssy * svv - svy * svs) / det
    print(f"measured cells: {len(t5)}")
    print(f"closer than 0.02 to Table 6 by Eq. 6-7: {len(close)}: {close}")
    print(f"exactly 0.02 off: {at_edge}")
    print(f"printed 1.00 although no L reaches rho: {one_without_limit}")
    print(f"least squares over the {len(fit_rows)} cells below 1.00: {a:.2f} L_v + {b:.2f} L_s")


if __name__ == "__main__":
    main()
