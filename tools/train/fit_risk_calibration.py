#!/usr/bin/python3
"""Fits a distributional model's risk calibration on VALIDATION scenes and writes it into the weights
file's metadata (risk_calibration, checksum re-sealed; include/hallucinate/risk_calibration.hpp).

The input is `hallucinate-eval --weights W --data DIR --split val --calibration VAL.csv`: the fraction
of validation beams whose truth is nearer than the belief's quantile, at each of its levels. For each
asked level a below, the knot's belief level is the one whose validation coverage is a (linear between
the CSV's levels). An asked level outside the coverage the CSV reaches gets no knot: the map runs on
to (0, 0) or (1, 1) there. The CSV's belief_level column is the belief's own level, so a file that
already has a calibration is fitted afresh from its raw curve, not on top of the old map.

Fit on validation scenes only: the test and held-out splits are where the map is judged
(tools/train/recalibration_study.py shows what a fit would do there before it is written).

    /usr/bin/python3 tools/train/fit_risk_calibration.py --csv VAL.csv [--split val] --weights W [--out W2]
"""
import argparse
import csv
import os
import struct
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from hallucinate_ref import load_file, save_file  # noqa: E402

# The asked levels that get a knot: dense at the conservative end, where a planner reads them.
ASKED = (0.001, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6,
         0.7, 0.8, 0.9, 0.95, 0.98, 0.99)
CAPACITY = 32  # RiskCalibration::capacity


def belief_curve(path, split):
    """(belief levels, coverage of all beams) of one split, rising in the level."""
    levels, coverage = [], []
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = {"split", "a", "all"} - set(reader.fieldnames or [])
            if missing:
                sys.exit(f"fit_risk_calibration.py: error: {path}: not a hallucinate-eval --calibration CSV "
                         f"(no {', '.join(sorted(missing))} column)")
            level_column = "belief_level" if "belief_level" in reader.fieldnames else "a"
            splits = set()
            for r in reader:
                splits.add(r["split"])
                if r["split"] == split:
                    levels.append(float(r[level_column]))
                    coverage.append(float(r["all"]))
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"fit_risk_calibration.py: error: {path}: {e}")
    if not levels:
        sys.exit(f"fit_risk_calibration.py: error: {path}: no split '{split}' (it has {', '.join(sorted(splits))})")
    levels, coverage = np.array(levels), np.array(coverage)
    order = np.argsort(levels)
    levels, coverage = levels[order], coverage[order]
    if len(levels) < 2 or not np.all(np.isfinite(levels)) or not np.all(np.isfinite(coverage)):
        sys.exit(f"fit_risk_calibration.py: error: {path}: split '{split}' has no curve of finite levels "
                 "(a point model has no risk levels)")
    if np.any(np.diff(coverage) < 0):
        sys.exit(f"fit_risk_calibration.py: error: {path}: the coverage of split '{split}' falls as the level rises")
    return levels, coverage


def knots(levels, coverage):
    """(asked, belief level) pairs, both strictly rising as written (5 significant digits), for the
    asked levels the coverage reaches."""
    # Where the coverage is flat over several levels, the lowest of them: np.interp needs rising x.
    coverage, first = np.unique(coverage, return_index=True)
    levels = levels[first]
    out = []
    for a in ASKED:
        if a < coverage[0] or a > coverage[-1]:
            continue
        m = float(f"{float(np.interp(a, coverage, levels)):.5g}")
        if 0 < m < 1 and (not out or m > out[-1][1]):
            out.append((a, m))
    return out[:CAPACITY]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--csv", required=True, help="hallucinate-eval --calibration CSV holding the validation split")
    p.add_argument("--split", default="val")
    p.add_argument("--weights", required=True)
    p.add_argument("--out", help="default: rewrite --weights in place")
    a = p.parse_args()
    levels, coverage = belief_curve(a.csv, a.split)
    pairs = knots(levels, coverage)
    if not pairs:
        sys.exit(f"fit_risk_calibration.py: error: {a.csv}: the coverage of split '{a.split}' reaches none of the asked levels")
    try:
        tensors, meta = load_file(a.weights)
    except (OSError, ValueError, struct.error) as e:
        sys.exit(f"fit_risk_calibration.py: error: {a.weights}: {e}")
    if meta.get("head", "point") == "point":
        sys.exit(f"fit_risk_calibration.py: error: {a.weights}: a point head has no risk levels to calibrate")
    meta["risk_calibration"] = ",".join(f"{x:g}:{m:g}" for x, m in pairs)
    meta["risk_calibration_fitted_on"] = f"{os.path.basename(a.csv)}: split {a.split}, all beams"
    meta.pop("risk_levels_from", None)  # hallucinate-train --init's mark: these levels are no longer only the base's
    out = a.out or a.weights
    # Written beside the target and renamed over it, so that a failed write leaves the file as it was.
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".fit_risk_calibration.", suffix=".safetensors",
                                   dir=os.path.dirname(os.path.abspath(out)))
        os.close(fd)
        save_file(tensors, tmp, metadata=meta)
        os.replace(tmp, out)
    except OSError as e:
        if tmp and os.path.exists(tmp):
            os.unlink(tmp)
        sys.exit(f"fit_risk_calibration.py: error: cannot write {out}: {e.strerror or e}")
    for x, m in pairs:
        print(f"asked {x:g} -> belief level {m:g}")
    print(f"risk_calibration ({len(pairs)} knots) -> {out}")
    for key in ("default_risk", "default_far"):
        if key in meta:
            print(f"{key} {meta[key]} kept: an asked level now; choose it again with choose_risk.py "
                  "on a benchmark run of this file")


if __name__ == "__main__":
    main()
