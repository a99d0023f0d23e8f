#!/usr/bin/python3
"""Chooses a distributional model's default risk level a and writes it into the weights file's
metadata (default_risk, checksum re-sealed), from a navigation benchmark run on VALIDATION scenes:
`hallucinate-navbench --seed S (not the benchmark's 2026) --weights W --name NAME --risk A,B,... --csv F`.
The level kept is the one with the smallest collision rate plus false-block rate, averaged over both
scan geometries, on the seen styles only (the held-out styles stay unseen until the benchmark).

    /usr/bin/python3 tools/train/choose_risk.py --csv VAL.csv --name NAME --weights W [--out W2]
"""
import argparse
import csv
import os
import re
import sys
from collections import defaultdict

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from hallucinate_ref import load_file, save_file  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--csv", required=True)
    p.add_argument("--name", required=True, help="the navbench row name before ' a=...'")
    p.add_argument("--weights", required=True)
    p.add_argument("--out", help="default: rewrite --weights in place")
    a = p.parse_args()
    score = defaultdict(list)
    for r in csv.DictReader(open(a.csv)):
        if r["styles"] != "seen" or re.sub(r" a=[0-9.e-]+$", "", r["row"]) != a.name or not r["risk"]:
            continue
        score[float(r["risk"])].append(float(r["collision_rate"]) + float(r["false_block_rate"] or 0))
    if not score:
        sys.exit(f"choose_risk.py: no seen-style rows named '{a.name} a=...' in {a.csv}")
    for risk in sorted(score):
        print(f"a {risk:g}: collisions + false blocks {sum(score[risk]) / len(score[risk]):.4f} "
              f"(mean over {len(score[risk])} geometries)")
    best = min(score, key=lambda k: (sum(score[k]) / len(score[k]), k))
    tensors, meta = load_file(a.weights)
    meta["default_risk"] = f"{best:g}"
    meta["default_risk_chosen_on"] = f"{os.path.basename(a.csv)}: seen styles, min collisions + false blocks"
    meta.pop("risk_levels_from", None)  # hallucinate-train --init's mark: these levels are no longer only the base's
    save_file(tensors, a.out or a.weights, metadata=meta)
    print(f"default_risk {best:g} -> {a.out or a.weights}")


if __name__ == "__main__":
    main()
