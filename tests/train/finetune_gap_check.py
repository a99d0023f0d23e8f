#!/usr/bin/env python3
"""tools/train/finetune_gap.py on made-up hallucinate-navbench --pairs tables whose answers are known.

Base RMSLE 0.050, reference 0.040: a copy at 0.045 closes 50 % of the gap, one at 0.052 -20 %; a
reference at 0.0496 (0.8 % better than the base) leaves 'no gap'. Over risk levels the base's near
phantom 0.030 lies halfway between a copy's 0.040 (near miss 0.50) and 0.020 (near miss 0.70): its near
miss there is 0.600; a copy whose phantom never falls to 0.030 gets '-'. A missing base row, a missing
curve split and a table that is not a --pairs table are refused with one line. Rows with a far
level (' a=0.1 far=3:0.5') make a curve of their own.
"""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
sys.path.insert(0, HERE)
from cli_check import check, failures  # noqa: E402

tool = os.path.join(HERE, "..", "..", "tools", "train", "finetune_gap.py")


def table(path, rows):
    """rows: (pairs, name, rmsle, near miss, near phantom)."""
    with open(path, "w") as f:
        f.write("| pairs | row | beams | RMSLE | near miss (hidden beams) | near phantom (right beams) |\n")
        f.write("| --- | --- | ---: | ---: | ---: | ---: |\n")
        for pairs, name, rmsle, miss, phantom in rows:
            f.write(f"| {pairs} | {name} | 1000 | {rmsle:.5f} | {miss:.3f} (100) | {phantom:.3f} (900) |\n")


def run(*args):
    return subprocess.run([sys.executable, tool, *args], capture_output=True, text=True)


def cells(out, split, name):
    for line in out.splitlines():
        parts = [p.strip() for p in line.strip("|").split("|")]
        if len(parts) >= 3 and parts[0] == split and parts[1] == name:
            return parts[2:]
    return None


with tempfile.TemporaryDirectory() as d:
    study, curve = os.path.join(d, "study.md"), os.path.join(d, "curve.md")
    split = "/w/building/test_building"
    table(study, [(split, "raw laser", 0.08, 1.0, 0.0), (split, "base", 0.050, 0.6, 0.030),
                  (split, "half", 0.045, 0.5, 0.035), (split, "worse", 0.052, 0.7, 0.020),
                  (split, "ref", 0.040, 0.4, 0.050), (split, "close", 0.0496, 0.6, 0.030)])
    table(curve, [(split, "base a=0.1", 0.05, 0.4, 0.040), (split, "base a=0.2", 0.05, 0.6, 0.030),
                  (split, "half a=0.1", 0.05, 0.50, 0.040), (split, "half a=0.3", 0.05, 0.70, 0.020),
                  (split, "timid a=0.1", 0.05, 0.9, 0.010), (split, "timid a=0.2", 0.05, 0.95, 0.005),
                  (split, "half a=0.1 far=3:0.5", 0.05, 0.30, 0.040), (split, "half a=0.3 far=3:0.5", 0.05, 0.50, 0.020)])
    p = run(study, "--base", "base", "--reference", "ref", "--reference", "close", "--curve", curve)
    check(p.returncode == 0, f"exit {p.returncode}: {p.stderr.strip()}")
    out = p.stdout
    check(cells(out, "test_building", "half") == ["0.04500", "50%", "no gap", "0.500", "0.035"],
          f"half: {cells(out, 'test_building', 'half')}")
    check(cells(out, "test_building", "worse")[1] == "-20%", f"worse: {cells(out, 'test_building', 'worse')}")
    check(cells(out, "test_building", "base")[1:3] == ["-", "-"], f"base: {cells(out, 'test_building', 'base')}")
    check(cells(out, "test_building", "ref")[1] == "-", f"ref against itself: {cells(out, 'test_building', 'ref')}")
    check(cells(out, "test_building", "raw laser") is None, "the raw laser has no gap row")
    check(cells(out, "test_building", "half (at 0.030)") == ["0.600"], f"half at the base's phantom: {cells(out, 'test_building', 'half (at 0.030)')}")
    check(cells(out, "test_building", "base (at 0.030)") == ["0.600"], f"base at its own phantom: {cells(out, 'test_building', 'base (at 0.030)')}")
    far = cells(out, "test_building", "half far=3:0.5 (at 0.030)")  # its own curve, beside the one-level one
    check(far == ["0.400"], f"half with a far level: {far}")
    check(cells(out, "test_building", "timid (at 0.030)") == ["-"], f"timid: {cells(out, 'test_building', 'timid (at 0.030)')}")

    def refused(p, needle, what):
        lines = p.stderr.strip().splitlines()
        check(p.returncode != 0 and len(lines) == 1 and needle in lines[0], f"{what}: exit {p.returncode}, {p.stderr.strip()!r}")

    refused(run(study, "--base", "nobody", "--reference", "ref"), "no row 'nobody'", "a missing base")
    other = os.path.join(d, "other.md")
    table(other, [("/w/building/test_sister", "base a=0.2", 0.05, 0.6, 0.03)])
    refused(run(study, "--base", "base", "--reference", "ref", "--curve", other), "no rows for", "a curve without the split")
    bad = os.path.join(d, "bad.md")
    with open(bad, "w") as f:
        f.write("| split | a | b | c | d | e |\n| x | y | z | 0.1 | w | v |\n")
    refused(run(bad, "--base", "base", "--reference", "ref"), "not a hallucinate-navbench --pairs row", "a table of another kind")
    refused(run(os.path.join(d, "absent.md"), "--base", "base", "--reference", "ref"), "absent.md", "no file")

print(f"{len(failures)} failures" if failures else "finetune_gap.py: all checks passed")
sys.exit(1 if failures else 0)
