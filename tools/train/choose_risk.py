#!/usr/bin/python3
"""Chooses a distributional model's default risk levels and writes them into the weights file's
metadata (default_risk, and default_far when a far level wins; checksum re-sealed), from a navigation
benchmark run on VALIDATION scenes: `hallucinate-navbench --seed S (not the benchmark's 2026)
--weights W --name NAME --risk A,B,... [--far D:B,...] --csv F`. The levels kept are the row with the
smallest collision rate plus false-block rate, averaged over both scan geometries, on the seen
styles only (the held-out styles stay unseen until the benchmark).

    /usr/bin/python3 tools/train/choose_risk.py --csv VAL.csv --name NAME --weights W [--out W2] [--risk A]

--risk A: choose among the rows at the risk level A only (a far level beside a level already chosen).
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
    p.add_argument("--risk", type=float, help="only the rows at this risk level (with their far levels)")
    a = p.parse_args()
    score = defaultdict(list)
    for r in csv.DictReader(open(a.csv)):
        if None in r:  # more fields than the header: e.g. a newer table appended to an older one
            sys.exit(f"choose_risk.py: {a.csv}: a row has more fields than the header ({r['row']}); "
                     "give one hallucinate-navbench --csv table")
        if r["styles"] != "seen" or re.sub(r" a=.*$", "", r["row"]) != a.name or not r["risk"]:
            continue
        if a.risk is not None and abs(float(r["risk"]) - a.risk) > 1e-6:
            continue
        far = (float(r["far_from"]), float(r["far_risk"])) if r.get("far_risk") else None
        score[(float(r["risk"]), far)].append(float(r["collision_rate"]) + float(r["false_block_rate"] or 0))
    if not score:
        sys.exit(f"choose_risk.py: no seen-style rows named '{a.name} a=...'"
                 + (f" at risk {a.risk:g}" if a.risk is not None else "") + f" in {a.csv}")

    def name(key):
        risk, far = key
        return f"a {risk:g}" + (f", {far[1]:g} beyond {far[0]:g} m" if far else "")

    def mean(key):
        return sum(score[key]) / len(score[key])

    # Ties go to the single level, then the more cautious: the lower risk, the far level from farther
    # out (fewer beams take it), the lower far level.
    order = lambda k: (mean(k), k[1] is not None, k[0], -(k[1] or (0, 0))[0], (k[1] or (0, 0))[1])  # noqa: E731
    for key in sorted(score, key=lambda k: (k[0], k[1] or (0, 0))):
        print(f"{name(key)}: collisions + false blocks {mean(key):.4f} (mean over {len(score[key])} geometries)")
    best = min(score, key=order)
    tensors, meta = load_file(a.weights)
    rule = f"{os.path.basename(a.csv)}: seen styles, min collisions + false blocks"
    # With --risk the level was chosen before (and its provenance stays, if it is the file's level);
    # only the far level was chosen here.
    same_level = a.risk is not None and meta.get("default_risk") == f"{best[0]:g}"
    meta["default_risk"] = f"{best[0]:g}"
    if not same_level:
        meta["default_risk_chosen_on"] = rule + (f", given as --risk {a.risk:g}" if a.risk is not None else "")
    if best[1]:
        meta["default_far"] = f"{best[1][0]:g}:{best[1][1]:g}"
    else:
        meta.pop("default_far", None)
    meta["default_far_chosen_on"] = rule + (f", beside risk {a.risk:g}" if a.risk is not None else "")
    meta.pop("risk_levels_from", None)  # hallucinate-train --init's mark: these levels are no longer only the base's
    save_file(tensors, a.out or a.weights, metadata=meta)
    print(f"default_risk {best[0]:g}" + (f", default_far {meta['default_far']}" if best[1] else "") +
          f" -> {a.out or a.weights}")


if __name__ == "__main__":
    main()
