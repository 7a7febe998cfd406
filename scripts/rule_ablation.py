#!/usr/bin/env python3
"""Measures each cleaning rule beyond the paper on the demo (issue 14 §2, docs/method.md).

For each rule, the demo's platform configs with that rule on and with it off, everything else
as committed (`implausible_speed`: table.drop_implausible_speed; `stationary`:
window.min_speed_mps = 0.1 or 0; `mixed_land_cover`: table.drop_mixed_land_cover), runs
`locomap run` on a freshly simulated demo world and prints per platform:
  - the mean held-out error over the repeats (the paper's combined row, vs C_p), and
  - how far the rule moves the measured classes' velocity L against the simulator's truth:
    max and mean over the classes measured both with and without the rule of
    |L_with - L*| - |L_without - L*|, speeds normalised on one scale (see velocity_errors;
    positive = the rule takes the class further from the truth).
A rule earns its default only if it lowers the held-out error and moves no class by > 0.05.

Usage: scripts/rule_ablation.py [--locomap PATH] [--work DIR]   (standard library only)
"""

import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLATFORMS = ["tracked", "wheeled", "legged", "ackermann"]
# A class counts for the shift criterion at every size, and separately only with at least this many
# samples in both runs: a bin of ε ≈ 6 samples cannot resolve a 0.05 shift (the standard error of
# its mean speed is larger), so its shift says more about the bin than about the rule.
MIN_N = 30
# rule: (section, key, value with the rule on, value with it off)
RULES = {
    "implausible_speed": ("table", "drop_implausible_speed", "true", "false"),
    "stationary": ("window", "min_speed_mps", "0.1", "0.0"),
    "mixed_land_cover": ("table", "drop_mixed_land_cover", "true", "false"),
}


def set_key(text: str, section: str, key: str, value: str) -> str:
    """Sets `key = value` in `[section]` of a TOML text (adds the key if the section lacks it)."""
    lines = text.splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip().startswith(f"[{section}]"))
    end = next(
        (i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")),
        len(lines),
    )
    for i in range(start + 1, end):
        if re.match(rf"\s*{key}\s*=", lines[i]):
            lines[i] = f"{key} = {value}"
            break
    else:
        lines.insert(start + 1, f"{key} = {value}")
    return "\n".join(lines) + "\n"


def run_variant(locomap: str, world: Path, work: Path, name: str, rule: str, on: bool) -> dict:
    d = work / name
    if d.exists():
        shutil.rmtree(d)
    (d / "platforms").mkdir(parents=True)
    for sub in ["rasters", "recordings"]:
        os.symlink(world / sub, d / sub)
    for p in PLATFORMS:
        text = (ROOT / "platforms" / f"{p}.toml").read_text()
        section, key, with_rule, without_rule = RULES[rule]
        text = set_key(text, section, key, with_rule if on else without_rule)
        (d / "platforms" / f"{p}.toml").write_text(text)
    shutil.copy(world / "demo.toml", d / "demo.toml")
    out = subprocess.run(
        [locomap, "--quiet", "run", "--config", str(d / "demo.toml"), "--out", str(d / "out"), "--json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    summary = json.loads(out)
    result = {}
    for ps in summary["platforms"]:
        p = ps["name"]
        tables = d / "out" / "cost_tables" / p
        table = json.loads((tables / "cost_table.json").read_text())
        result[p] = {
            "holdout": ps["validation"]["repeat_mean_pct"],
            "truth_mae": ps["truth"]["measured_mae"] if ps.get("truth") else float("nan"),
            "velocity_error": velocity_errors(
                table, tables / "features.csv", world / "recordings" / p / "truth.csv"
            ),
        }
    return result


def velocity_errors(table: dict, features_csv: Path, truth: Path) -> dict:
    """|L - L*| of the velocity per measured class on one scale for every variant: the class's
    mean raw speed (features.csv) and the truth's, both normalised by the truth's own speed range
    over the traversable classes. (Each table's own scaling would move every L whenever a rule
    changes the sample extremes, which is not what the rule does to the class.)"""
    true_speed = {}
    with truth.open() as f:
        for row in csv.DictReader(f):
            if row["traversable"] == "true":
                true_speed[(row["land_cover"], int(row["slope_class"]))] = float(row["speed_mps"])
    lo, hi = min(true_speed.values()), max(true_speed.values())
    measured = {
        (next(lc["abbr"] for lc in table["land_covers"] if lc["code"] == c["land_cover"]), c["slope_class"])
        for c in table["cells"]
        if c["provenance"] in ("measured", "saturated", "over_limit")
    }
    out = {}
    with features_csv.open() as f:
        for row in csv.DictReader(f):
            if row["slope_class"] == "all" or row["land_cover"] == "all":
                continue
            key = (row["land_cover"], int(row["slope_class"]))
            if key in measured and key in true_speed:
                out[key] = (abs(float(row["velocity_raw"]) - true_speed[key]) / (hi - lo), int(row["n"]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--locomap", default=str(Path(os.environ.get("CARGO_TARGET_DIR", Path.home() / ".cache/locomap-target")) / "release/locomap"))
    ap.add_argument("--work", default="/tmp/locomap-rule-ablation")
    a = ap.parse_args()
    work = Path(a.work)
    world = work / "world"
    if not (world / "demo.toml").exists():
        subprocess.run([a.locomap, "--quiet", "simulate", "--out", str(world)], check=True)
    print(
        "rule               platform    hold-out with / without [%]   truth MAE with / without"
        "   worst velocity |L-L*| moved (classes measured both ways)"
    )
    for rule in RULES:
        with_rule = run_variant(a.locomap, world, work, f"with_{rule}", rule, True)
        without = run_variant(a.locomap, world, work, f"without_{rule}", rule, False)
        for p in PLATFORMS:
            w, wo = with_rule[p], without[p]
            ew, ewo = w["velocity_error"], wo["velocity_error"]
            both = sorted(set(ew) & set(ewo))
            moved = {c: ew[c][0] - ewo[c][0] for c in both}
            big = {c: v for c, v in moved.items() if min(ew[c][1], ewo[c][1]) >= MIN_N}

            def worst(m):
                if not m:
                    return "   nan"
                c = max(m, key=m.get)
                return f"{m[c]:+.3f} at {c[0]} {c[1]:+d} (n {ew[c][1]})"

            print(
                f"{rule:<18} {p:<10} {w['holdout']:6.2f} / {wo['holdout']:6.2f}"
                f"                  {w['truth_mae']:.3f} / {wo['truth_mae']:.3f}"
                f"          all {len(both)}: {worst(moved)}; n >= {MIN_N} ({len(big)}): {worst(big)}"
            )
        mean_w = sum(with_rule[p]["holdout"] for p in PLATFORMS) / len(PLATFORMS)
        mean_wo = sum(without[p]["holdout"] for p in PLATFORMS) / len(PLATFORMS)
        mae_w = sum(with_rule[p]["truth_mae"] for p in PLATFORMS) / len(PLATFORMS)
        mae_wo = sum(without[p]["truth_mae"] for p in PLATFORMS) / len(PLATFORMS)
        print(
            f"{rule:<18} {'mean':<10} {mean_w:6.2f} / {mean_wo:6.2f}"
            f"                  {mae_w:.3f} / {mae_wo:.3f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
