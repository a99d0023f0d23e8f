#!/usr/bin/python3
"""tools/train/fit_risk_calibration.py on made-up calibration curves whose knots are known. Fails
(non-zero exit, a line per failure) when: a knot is not the lowest belief level whose coverage is
the asked level where the curve is flat; two knots that round to the same written level are both
kept; the written knots do not rise as written; asked levels outside the curve get a knot; a write
that cannot happen is not one line with exit status 1, or changes the weights file."""
import csv
import os
import subprocess
import sys
import tempfile

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
sys.path.insert(0, HERE)
from cli_check import check, failures  # noqa: E402
from hallucinate_ref import load_file, save_file  # noqa: E402

FIT = os.path.join(HERE, "..", "..", "tools", "train", "fit_risk_calibration.py")


def write_csv(path, levels, coverage, split="val"):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["split", "a", "belief_level", "all", "hidden", "near_hidden", "beams_all", "beams_hidden",
                    "beams_near_hidden"])
        for lv, c in zip(levels, coverage):
            w.writerow([split, f"{lv:g}", f"{lv:.7g}", f"{c:.6f}", "0", "0", "1000", "0", "0"])


def fit(d, levels, coverage, out="out.safetensors"):
    write_csv(os.path.join(d, "val.csv"), levels, coverage)
    p = subprocess.run(["/usr/bin/python3", FIT, "--csv", os.path.join(d, "val.csv"), "--weights",
                        os.path.join(d, "w.safetensors"), "--out", os.path.join(d, out)], capture_output=True, text=True)
    if p.returncode != 0:
        return p, None
    _, meta = load_file(os.path.join(d, out))
    return p, [tuple(float(v) for v in k.split(":")) for k in meta["risk_calibration"].split(",")]


def main():
    with tempfile.TemporaryDirectory() as d:
        weights = os.path.join(d, "w.safetensors")
        save_file({"w": torch.zeros(2)}, weights, {"head": "laplace_mixture", "components": "2", "default_risk": "0.2"})
        original = open(weights, "rb").read()

        # Flat at 0.1 over the levels 0.1 .. 0.3: the knot for 0.1 is the lowest, 0.1.
        levels = [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.9, 0.99]
        coverage = [0.02, 0.06, 0.1, 0.1, 0.1, 0.4, 0.95, 0.995]
        p, knots = fit(d, levels, coverage)
        check(knots is not None, f"fit failed: {p.stderr if p else ''}")
        if knots:
            got = dict(knots)
            check(abs(got.get(0.1, -1) - 0.1) < 1e-9, f"flat run: knot for 0.1 is {got.get(0.1)}, expected 0.1")
            # 0.05 lies between coverage 0.02 (level 0.01) and 0.06 (level 0.05): 0.01 + 0.03/0.04 * 0.04.
            check(abs(got.get(0.05, -1) - 0.04) < 1e-9, f"knot for 0.05 is {got.get(0.05)}, expected 0.04")
            # Nothing below the curve's first coverage (0.02) nor above its last (0.995).
            check(min(got) >= 0.02 and max(got) <= 0.995, f"knots outside the curve: {sorted(got)}")
            check("default_risk 0.2 kept" in p.stdout, f"no note about the kept default_risk: {p.stdout!r}")

        # A curve so steep that asked 0.3 and 0.4 read as one belief level once written to 5 digits.
        levels = [0.01, 0.5, 0.500004, 0.99]
        coverage = [0.01, 0.2, 0.6, 0.99]
        p, knots = fit(d, levels, coverage)
        check(knots is not None, f"steep fit failed: {p.stderr if p else ''}")
        if knots:
            check(all(b[0] > a[0] and b[1] > a[1] for a, b in zip(knots, knots[1:])),
                  f"written knots do not rise: {knots}")
            check(sum(1 for _, m in knots if m == 0.5) == 1, f"knots rounding to one level both kept: {knots}")

        # A write that cannot happen: one line, exit 1, the weights file as it was.
        write_csv(os.path.join(d, "val.csv"), [0.01, 0.5, 0.99], [0.02, 0.5, 0.98])
        p = subprocess.run(["/usr/bin/python3", FIT, "--csv", os.path.join(d, "val.csv"), "--weights", weights,
                            "--out", os.path.join(d, "no_such_dir", "x.safetensors")], capture_output=True, text=True)
        check(p.returncode == 1 and p.stderr.count("\n") == 1 and "cannot write" in p.stderr,
              f"unwritable --out: exit {p.returncode}, stderr {p.stderr!r}")
        check(open(weights, "rb").read() == original, "the weights file changed on a failed write")
        check(not any(n.startswith(".fit_risk_calibration.") for n in os.listdir(d)), "a temporary file was left")
    if failures:
        sys.exit(f"{len(failures)} failure(s)")
    print("fit_risk_calibration.py: checks passed")


if __name__ == "__main__":
    main()
