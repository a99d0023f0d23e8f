#!/usr/bin/env python3
"""tools/train/recalibration_study.py on made-up calibration curves whose answers are known.

A model whose validation coverage is c(m) = m^0.8 (its ranges too far: more truths below r_m than m)
is fitted; the map m(a) = a^1.25 must then bring a split with that same curve to a, leave a split
that was already calibrated (c(m) = m) at a^1.25, mark a = 0.01 as below the grid (m(0.01) = 0.0032),
and a falling curve must be refused with one line.
"""
import os
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
tool = os.path.join(root, "tools", "train", "recalibration_study.py")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def write(path, splits):
    with open(path, "w") as f:
        f.write("split,a,all,hidden,near_hidden,beams_all,beams_hidden,beams_near_hidden\n")
        for name, curve in splits.items():
            for j in range(1, 100):
                m = j / 100
                f.write(f"{name},{m},{curve(m):.6f},{min(1.0, 2 * curve(m)):.6f},0,100,10,5\n")


def cells(out, split, group):
    for line in out.splitlines():
        parts = [p.strip() for p in line.strip("|").split("|")]
        if len(parts) == 6 and parts[0] == split and parts[1] == group:
            return [p.split(" / ") for p in parts[2:]]
    return None


with tempfile.TemporaryDirectory() as d:
    val, other, bad = (os.path.join(d, n) for n in ("val.csv", "other.csv", "bad.csv"))
    write(val, {"val": lambda m: m ** 0.8})
    write(other, {"same": lambda m: m ** 0.8, "calibrated": lambda m: m})
    p = subprocess.run([sys.executable, tool, "--fit", val, other], capture_output=True, text=True)
    check(p.returncode == 0, f"exit {p.returncode}: {p.stderr}")
    same, calibrated = cells(p.stdout, "same", "all"), cells(p.stdout, "calibrated", "all")
    check(same is not None and calibrated is not None, f"rows missing:\n{p.stdout}")
    if same and calibrated:
        check(same[0][1] == "below the grid" and calibrated[0][1] == "below the grid", "a = 0.01 not marked below the grid")
        for (raw, fixed), a in zip(same[1:], (0.05, 0.1, 0.5)):
            check(abs(float(raw) - a ** 0.8) < 1e-4, f"raw coverage at {a}: {raw}")
            check(abs(float(fixed) - a) < 2e-3, f"recalibrated coverage at {a}: {fixed}, not {a}")
        for (raw, fixed), a in zip(calibrated[1:], (0.05, 0.1, 0.5)):
            check(abs(float(fixed) - a ** 1.25) < 2e-3, f"calibrated split at {a}: {fixed}, not {a ** 1.25:.4f}")
    write(bad, {"val": lambda m: m if m < 0.5 else 0.4})
    p = subprocess.run([sys.executable, tool, "--fit", bad, other], capture_output=True, text=True)
    check(p.returncode != 0 and p.stderr.count("\n") == 1 and "error:" in p.stderr, f"falling curve: {p.returncode} {p.stderr!r}")
    notcsv = os.path.join(d, "other_table.csv")
    with open(notcsv, "w") as f:
        f.write("model,a,collisions\nm,0.1,0.5\n")
    for args in ([notcsv, other], [val, notcsv], [os.path.join(d, "none.csv"), other]):
        p = subprocess.run([sys.executable, tool, "--fit"] + args, capture_output=True, text=True)
        check(p.returncode != 0 and p.stderr.count("\n") == 1 and "error:" in p.stderr, f"{args}: {p.returncode} {p.stderr!r}")
    p = subprocess.run([sys.executable, tool, "--fit", val, "--fit-split", "nope", other], capture_output=True, text=True)
    check(p.returncode != 0 and p.stderr.count("\n") == 1 and "error:" in p.stderr, f"missing split: {p.returncode} {p.stderr!r}")

if failures:
    sys.exit(f"{len(failures)} failure(s)")
print("recalibration_study checks passed")
