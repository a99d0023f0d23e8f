#!/usr/bin/python3
"""The share of the gap between a base model and each reference that every row closes, per pairs
split, from a `hallucinate-navbench --pairs ... --markdown` table (tools/train/finetune_study.sh):
(base - row) / (base - reference) of the RMSLE, with the near miss and near phantom beside it. A
reference no better than the base leaves no gap to close ('no gap').
  usage: finetune_gap.py TABLE.md --base "shipped model" --reference truth_drive [--reference ...]"""
import argparse
import collections
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("table")
    ap.add_argument("--base", required=True)
    ap.add_argument("--reference", required=True, action="append")
    a = ap.parse_args()
    rows = collections.OrderedDict()
    try:
        lines = open(a.table).read().splitlines()
    except OSError as e:
        sys.exit(f"finetune_gap.py: {e.strerror}: {a.table}")
    for line in lines:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 6 or cells[0] in ("pairs", "---"):
            continue
        try:
            rows.setdefault(cells[0], {})[cells[1]] = (float(cells[3]), cells[4].split()[0], cells[5].split()[0])
        except (ValueError, IndexError):
            sys.exit(f"finetune_gap.py: {a.table}: not a hallucinate-navbench --pairs row: {line}")
    if not rows:
        sys.exit(f"finetune_gap.py: {a.table}: no hallucinate-navbench --pairs rows")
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
                closed.append("-" if name in (a.base, r) else "no gap" if ref >= base else f"{(base - rmsle) / (base - ref):.0%}")
            print(f"| {split.rsplit('/', 1)[-1]} | {name} | {rmsle:.5f} | " + " | ".join(closed) + f" | {miss} | {phantom} |")

if __name__ == "__main__":
    main()
