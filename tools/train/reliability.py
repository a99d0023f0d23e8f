#!/usr/bin/python3
"""Reliability diagram (SVG) from hallucinate-eval --calibration CSV files: for one split, the observed
fraction of beams whose truth is nearer than r_a against the nominal level a, over all beams, the
hidden-obstacle beams and the near hidden ones (definitions: docs/training.md), with the diagonal and a
band of +-2 points. A distributional model is a curve over a = 0.001 .. 0.99; a pinball point model one
marker per group at its level; an RMSLE point model (a = nan) is left out.

    /usr/bin/python3 tools/train/reliability.py --split test --out diagram.svg A.csv [B.csv ...] [--label A --label B]
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "hallucinate"  # the same file for the same data
import matplotlib.pyplot as plt  # noqa: E402

GROUPS = (("all", "-", "all beams"), ("hidden", "--", "hidden"), ("near_hidden", ":", "near hidden"))


def read(path, split):
    rows = []
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        missing = {"split", "a", "all", "hidden", "near_hidden"} - set(r.fieldnames or [])
        if missing:
            sys.exit(f"reliability.py: error: {path} is not a hallucinate-eval --calibration file (no {', '.join(sorted(missing))})")
        for row in r:
            if row["split"] == split and not math.isnan(float(row["a"])):
                rows.append({k: float(row[k]) for k in ("a", "all", "hidden", "near_hidden")})
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("csv", nargs="+")
    p.add_argument("--split", default="test")
    p.add_argument("--out", required=True)
    p.add_argument("--label", action="append", default=[], help="one per CSV (default: the file names)")
    a = p.parse_args()
    if a.label and len(a.label) != len(a.csv):
        sys.exit(f"reliability.py: error: {len(a.label)} --label for {len(a.csv)} files")
    labels = a.label or [os.path.splitext(os.path.basename(c))[0] for c in a.csv]
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    ax.fill_between([0, 1], [-0.02, 0.98], [0.02, 1.02], color="0.9", label="within 2 points")
    ax.plot([0, 1], [0, 1], color="0.5", lw=0.8)
    drawn = 0
    for i, (path, label) in enumerate(zip(a.csv, labels)):
        rows = read(path, a.split)
        if not rows:
            continue
        color = f"C{i}"
        xs = [r["a"] for r in rows]
        for key, style, name in GROUPS:
            ys = [r[key] for r in rows]
            if len(rows) == 1:
                ax.plot(xs, ys, marker={"all": "o", "hidden": "s", "near_hidden": "^"}[key], color=color, ls="none",
                        label=f"{label}, {name}")
            else:
                ax.plot(xs, ys, style, color=color, lw=1.4, label=f"{label}, {name}")
        drawn += 1
    if not drawn:
        sys.exit(f"reliability.py: error: no rows of split '{a.split}' with a level in {', '.join(a.csv)}")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("nominal level a")
    ax.set_ylabel("fraction of beams whose truth is nearer than r_a")
    ax.set_title(f"reliability, split {a.split}")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(a.out, format="svg", metadata={"Date": None})
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
