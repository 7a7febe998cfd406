#!/usr/bin/env python3
"""Writes tests/fixtures/costdist/mcp.json: cost-distance surfaces computed by scikit-image's
MCP_Geometric (8 neighbours, the mean of the two cells' costs times the step length), the
independent reference for `locomap costdist` on single-band (isotropic) maps.

Usage: python scripts/costdist_fixtures.py   (needs numpy and scikit-image from PyPI)

Each case: a cols x rows grid of 2 m cells, costs as float32 (null = impassable), the source
cells [col, row], and the accumulated cost per cell (null = not reached).
"""
import json
import pathlib

import numpy as np
import skimage
from skimage.graph import MCP_Geometric

CELL_M = 2.0


def case(rng, cols, rows, n_sources, blocked):
    # Smooth-ish costs: a coarse field upsampled plus noise, in [0.05, 1].
    coarse = rng.uniform(0.05, 1.0, size=(rows // 5 + 2, cols // 5 + 2))
    field = np.kron(coarse, np.ones((5, 5)))[:rows, :cols]
    costs = np.clip(field + rng.normal(0, 0.05, size=(rows, cols)), 0.05, 1.0).astype(np.float32)
    wall = rng.uniform(size=(rows, cols)) < blocked
    sources = []
    while len(sources) < n_sources:
        r, c = int(rng.integers(rows)), int(rng.integers(cols))
        if not wall[r, c] and (r, c) not in sources:
            sources.append((r, c))
    mcp_costs = costs.astype(np.float64)
    mcp_costs[wall] = -1.0  # impassable for MCP
    mcp = MCP_Geometric(mcp_costs, fully_connected=True, sampling=(CELL_M, CELL_M))
    cum, _ = mcp.find_costs(sources)
    return {
        "cols": cols,
        "rows": rows,
        "cell_m": CELL_M,
        "costs": [None if wall[r, c] else float(costs[r, c]) for r in range(rows) for c in range(cols)],
        "sources": [[c, r] for r, c in sources],
        "cost_distance": [
            None if not np.isfinite(cum[r, c]) else float(cum[r, c])
            for r in range(rows)
            for c in range(cols)
        ],
    }


def main():
    rng = np.random.default_rng(20261215)
    cases = [case(rng, 40, 30, 1, 0.08), case(rng, 37, 23, 3, 0.15), case(rng, 25, 25, 1, 0.3)]
    out = pathlib.Path(__file__).resolve().parent.parent / "tests/fixtures/costdist/mcp.json"
    out.write_text(json.dumps({"skimage": skimage.__version__, "cases": cases}) + "\n")
    print(f"{out}: {len(cases)} cases")


if __name__ == "__main__":
    main()
