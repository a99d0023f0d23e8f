#!/usr/bin/env python3
"""What a recalibration fitted on validation scenes would do to a model's calibration elsewhere.

A distributional model's range r_a is too far when more than a of the truths lie below it. A map
fitted on validation data, asked level a -> the model level m whose validation coverage is a, would
fix that on data like the validation scenes; this measures how much of it carries over to other
splits (tools/train/fit_risk_calibration.py then writes the map into the weights file). Inputs are
hallucinate-eval --calibration CSVs: every split's coverage at the levels 0.001 .. 0.009 and 0.01 ..
0.99, each with the belief's own level in column belief_level (before session 13 from 0.01 only,
before session 14 without belief_level). A model level below the grid's first cannot be read off
the CSVs: such rows say so instead of guessing.

  usage: recalibration_study.py --fit VAL.csv [--fit-split val] OTHER.csv ...
"""
import argparse
import csv
import sys

import numpy as np

LEVELS = (0.01, 0.05, 0.1, 0.5)


def curves(path):
    """split -> (model levels, coverage of all beams, coverage of hidden beams), from one CSV."""
    out = {}
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = {"split", "a", "all", "hidden"} - set(reader.fieldnames or [])
            if missing:
                sys.exit(f"error: {path}: not a hallucinate-eval --calibration CSV (no {', '.join(sorted(missing))} column)")
            # The belief's own level (a file with a risk_calibration reads each a at another level).
            level = "belief_level" if "belief_level" in reader.fieldnames else "a"
            for r in reader:
                a, c, h = out.setdefault(r["split"], ([], [], []))
                a.append(float(r[level]))
                c.append(float(r["all"]))
                h.append(float(r["hidden"]))
    except (OSError, ValueError) as e:
        sys.exit(f"error: {path}: {e}")
    return {k: tuple(np.array(x) for x in v) for k, v in out.items()}


def fitted_levels(levels, coverage, asked):
    """The model level whose coverage is each asked level (coverage rises with the level: it
    counts the truths below r_m, and r_m rises with m); "below" or "above" off the grid's ends."""
    out = []
    for a in asked:
        if a < coverage[0]:
            out.append("below")
        elif a > coverage[-1]:
            out.append("above")
        else:
            out.append(float(np.interp(a, coverage, levels)))
    return out


def at(levels, coverage, m):
    return m if isinstance(m, str) else float(np.interp(m, levels, coverage))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fit", required=True, help="calibration CSV holding the validation split")
    p.add_argument("--fit-split", default="val")
    p.add_argument("csv", nargs="+")
    a = p.parse_args()
    fit = curves(a.fit)
    if a.fit_split not in fit:
        sys.exit(f"error: {a.fit}: no split '{a.fit_split}' (it has {', '.join(sorted(fit))})")
    levels, coverage, _ = fit[a.fit_split]
    if np.any(np.diff(coverage) < 0):
        sys.exit(f"error: {a.fit}: the coverage of split '{a.fit_split}' falls somewhere as the level rises")
    mapped = fitted_levels(levels, coverage, LEVELS)
    fmt = lambda v: f"{v} the grid" if isinstance(v, str) else f"{v:.4f}"
    print(f"fitted on {a.fit_split}: asked a -> model level: " +
          ", ".join(f"{x:g} -> {fmt(m)}" for x, m in zip(LEVELS, mapped)))
    print()
    print("| split | group | " + " | ".join(f"a = {x:g}: raw / recalibrated" for x in LEVELS) + " |")
    print("| --- | --- |" + " ---: |" * len(LEVELS))
    for path in a.csv:
        for split, (lv, c, h) in curves(path).items():
            for group, cov in (("all", c), ("hidden", h)):
                cells = [f"{at(lv, cov, x):.4f} / {fmt(at(lv, cov, m))}" for x, m in zip(LEVELS, mapped)]
                print(f"| {split} | {group} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
