#!/usr/bin/python3
"""The share of the gap between a base model and each reference that every row closes, per pairs
split, from a `hallucinate-navbench --pairs ... --markdown` table (tools/train/finetune_study.sh):
(base - row) / (base - reference) of the RMSLE, with the near miss and near phantom beside it. A
reference less than 1 % of the base's RMSLE better than the base leaves no gap to close ('no gap').
With --curve CURVE.md (the same models over risk levels: `hallucinate-navbench ... --weights W --name N
--risk A,B,... --pairs ... --markdown CURVE.md`), also each model's near miss where its near phantom is
the base's at the base's default level (linear between the two levels around it; '-' when the levels
do not reach it): the miss/phantom trade-off compared at one phantom rate, whatever level gets there.
  usage: finetune_gap.py TABLE.md --base "shipped model" --reference truth_drive [--reference ...]
                         [--curve CURVE.md]"""
import argparse
import collections
import re
import sys


def read_table(path):
    """{pairs split: {row name: (RMSLE, near miss, near phantom)}} in the table's order."""
    rows = collections.OrderedDict()
    try:
        lines = open(path).read().splitlines()
    except OSError as e:
        sys.exit(f"finetune_gap.py: {e.strerror}: {path}")
    for line in lines:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 6 or cells[0] in ("pairs", "---"):
            continue
        try:
            rows.setdefault(cells[0], {})[cells[1]] = (float(cells[3]), float(cells[4].split()[0]), float(cells[5].split()[0]))
        except (ValueError, IndexError):
            sys.exit(f"finetune_gap.py: {path}: not a hallucinate-navbench --pairs row: {line}")
    if not rows:
        sys.exit(f"finetune_gap.py: {path}: no hallucinate-navbench --pairs rows")
    return rows


def miss_at_phantom(points, phantom):
    """points: (level, near miss, near phantom) over rising levels; the near miss where the near
    phantom (falling with the level) passes `phantom`, or None."""
    for (_, m0, p0), (_, m1, p1) in zip(points, points[1:]):
        if p0 >= phantom >= p1 and p0 != p1:
            return m0 + (p0 - phantom) / (p0 - p1) * (m1 - m0)
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("table")
    ap.add_argument("--base", required=True)
    ap.add_argument("--reference", required=True, action="append")
    ap.add_argument("--curve")
    a = ap.parse_args()
    rows = read_table(a.table)
    print("| pairs | row | RMSLE | " + " | ".join(f"gap to {r} closed" for r in a.reference) + " | near miss | near phantom |")
    print("| --- | --- | ---: | " + " | ".join("---:" for _ in a.reference) + " | ---: | ---: |")
    for split, by_name in rows.items():
        for need in [a.base] + a.reference:
            if need not in by_name:
                sys.exit(f"finetune_gap.py: {a.table}: no row '{need}' for {split}")
        base = by_name[a.base][0]
        for name, (rmsle, miss, phantom) in by_name.items():
            if name in ("raw laser", "ground truth"):
                continue
            closed = []
            for r in a.reference:
                ref = by_name[r][0]
                closed.append("-" if name in (a.base, r) else "no gap" if base - ref < 0.01 * base
                              else f"{(base - rmsle) / (base - ref):.0%}")
            print(f"| {split.rsplit('/', 1)[-1]} | {name} | {rmsle:.5f} | " + " | ".join(closed) + f" | {miss:.3f} | {phantom:.3f} |")
    if not a.curve:
        return
    curve = read_table(a.curve)
    print()
    print("| pairs | row | near miss at the base's near phantom |")
    print("| --- | --- | ---: |")
    for split, by_name in rows.items():
        if split not in curve:
            sys.exit(f"finetune_gap.py: {a.curve}: no rows for {split}")
        phantom = by_name[a.base][2]
        models = collections.OrderedDict()
        for label in curve[split]:
            m = re.fullmatch(r"(.*) a=([0-9.e-]+)( far=\S+)?", label)  # one curve per model and far level
            if m:
                name = m.group(1) + (m.group(3) or "")
                models.setdefault(name, []).append((float(m.group(2)),) + curve[split][label][1:])
        for name, points in models.items():
            m = miss_at_phantom(sorted(points), phantom)
            print(f"| {split.rsplit('/', 1)[-1]} | {name} (at {phantom:.3f}) | {'-' if m is None else f'{m:.3f}'} |")

if __name__ == "__main__":
    main()
