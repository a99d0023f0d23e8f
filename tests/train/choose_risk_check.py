#!/usr/bin/env python3
"""tools/train/choose_risk.py on made-up validation tables whose answer is known.

Seen-style collisions + false blocks, mean over the two geometries: a = 0.2 alone 0.40, a = 0.3
alone 0.35, a = 0.2 with 0.5 beyond 3 m 0.3125 (the best), a = 0.2 with 0.6 beyond 3 m 0.3125 too (a
tie, exact in binary: the lower far level wins). Held-out rows and other models' rows say 0.0 and must be ignored. The
chosen levels land in the file's metadata (default_risk, default_far), the weights unchanged; when a
single level wins, a default_far the file had is removed. --risk A keeps only the rows at A. A table
without the model's rows is refused with one line.
"""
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

tool = os.path.join(HERE, "..", "..", "tools", "train", "choose_risk.py")
FIELDS = ["row", "risk", "beams", "styles", "blocked", "collision_rate", "reachable", "false_block_rate",
          "near_miss", "near_phantom", "rmsle", "far_from", "far_risk"]


def table(path, rows):
    """rows: (name, risk, far (D, B) or None, styles, beams, collisions, false blocks)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS)
        w.writeheader()
        for name, risk, far, styles, beams, coll, fb in rows:
            w.writerow({"row": name, "risk": f"{risk:.6f}", "beams": beams, "styles": styles, "blocked": 80,
                        "collision_rate": f"{coll:.6f}", "reachable": 50, "false_block_rate": f"{fb:.6f}",
                        "near_miss": "0.5", "near_phantom": "0.1", "rmsle": "0.02",
                        "far_from": f"{far[0]:.6f}" if far else "", "far_risk": f"{far[1]:.6f}" if far else ""})


def rows_for(name, risk, far, seen_sum_126, seen_sum_541):
    label = f"{name} a={risk:g}" + (f" far={far[0]:g}:{far[1]:g}" if far else "")
    return [(label, risk, far, "seen", 126, seen_sum_126 / 2, seen_sum_126 / 2),
            (label, risk, far, "seen", 541, seen_sum_541 / 2, seen_sum_541 / 2),
            (label, risk, far, "held_out", 126, 0.0, 0.0), (label, risk, far, "held_out", 541, 0.0, 0.0)]


def run(*args):
    return subprocess.run([sys.executable, tool, *args], capture_output=True, text=True)


with tempfile.TemporaryDirectory() as d:
    weights = os.path.join(d, "w.safetensors")
    tensors = {"layer.weight": torch.arange(6, dtype=torch.float32).reshape(2, 3)}
    save_file(tensors, weights, metadata={"head": "laplace_mixture", "default_risk": "0.5", "default_far": "9:0.9"})
    val = os.path.join(d, "val.csv")
    rows = (rows_for("m", 0.2, None, 0.40, 0.40) + rows_for("m", 0.3, None, 0.30, 0.40)
            + rows_for("m", 0.2, (3.0, 0.6), 0.25, 0.375) + rows_for("m", 0.2, (3.0, 0.5), 0.375, 0.25)
            + rows_for("other", 0.1, None, 0.0, 0.0))
    table(val, rows)
    out = os.path.join(d, "chosen.safetensors")
    p = run("--csv", val, "--name", "m", "--weights", weights, "--out", out)
    check(p.returncode == 0, f"choose_risk.py failed: {p.stderr!r}")
    if p.returncode == 0:
        t, meta = load_file(out)
        check(meta.get("default_risk") == "0.2", f"default_risk {meta.get('default_risk')!r}, 0.2 expected")
        check(meta.get("default_far") == "3:0.5", f"default_far {meta.get('default_far')!r}, 3:0.5 expected (the tie's lower level)")
        check(torch.equal(t["layer.weight"], tensors["layer.weight"]), "the weights changed")
        check("a 0.2, 0.5 beyond 3 m: collisions + false blocks 0.3125" in p.stdout, f"no score line: {p.stdout!r}")
        _, original = load_file(weights)
        check(original.get("default_far") == "9:0.9", "--out rewrote the input file")

    # --risk 0.3: only the rows at that level, here the one-level 0.3.
    p = run("--csv", val, "--name", "m", "--weights", weights, "--out", out, "--risk", "0.3")
    check(p.returncode == 0, f"choose_risk.py --risk 0.3 failed: {p.stderr!r}")
    if p.returncode == 0:
        _, meta = load_file(out)
        check(meta.get("default_risk") == "0.3" and "default_far" not in meta,
              f"--risk 0.3: default_risk {meta.get('default_risk')!r}, default_far {meta.get('default_far')!r}")
        check(meta.get("default_risk_chosen_on", "").endswith("given as --risk 0.3"),
              f"--risk 0.3 on a file at 0.5: default_risk_chosen_on {meta.get('default_risk_chosen_on')!r}")
        check(meta.get("default_far_chosen_on", "").endswith(", beside risk 0.3"),
              f"default_far_chosen_on {meta.get('default_far_chosen_on')!r}")
    # --risk at the file's own level: where that level was chosen stays as it was.
    at_02 = os.path.join(d, "at_02.safetensors")
    save_file(tensors, at_02, metadata={"head": "laplace_mixture", "default_risk": "0.2",
                                        "default_risk_chosen_on": "validation.csv: earlier"})
    p = run("--csv", val, "--name", "m", "--weights", at_02, "--out", out, "--risk", "0.2")
    check(p.returncode == 0, f"choose_risk.py --risk 0.2 failed: {p.stderr!r}")
    if p.returncode == 0:
        _, meta = load_file(out)
        check(meta.get("default_risk_chosen_on") == "validation.csv: earlier" and meta.get("default_far") == "3:0.5",
              f"--risk at the file's level: {meta.get('default_risk_chosen_on')!r}, default_far {meta.get('default_far')!r}")
    p = run("--csv", val, "--name", "m", "--weights", weights, "--out", out, "--risk", "0.7")
    check(p.returncode != 0 and p.stderr.count("\n") == 1 and "at risk 0.7" in p.stderr, f"--risk 0.7: {p.stderr!r}")

    # A single level wins: the file's old default_far goes.
    single = os.path.join(d, "single.csv")
    table(single, rows_for("m", 0.3, None, 0.2, 0.2) + rows_for("m", 0.2, (3.0, 0.5), 0.3, 0.3))
    p = run("--csv", single, "--name", "m", "--weights", weights, "--out", out)
    check(p.returncode == 0, f"choose_risk.py failed: {p.stderr!r}")
    if p.returncode == 0:
        _, meta = load_file(out)
        check(meta.get("default_risk") == "0.3" and "default_far" not in meta,
              f"single level: default_risk {meta.get('default_risk')!r}, default_far {meta.get('default_far')!r}")

    # A tie between two distances: the far level from farther out (fewer beams take it) wins.
    ties = os.path.join(d, "ties.csv")
    table(ties, rows_for("m", 0.2, (2.0, 0.5), 0.25, 0.375) + rows_for("m", 0.2, (4.0, 0.5), 0.375, 0.25)
          + rows_for("m", 0.2, None, 0.5, 0.5))
    p = run("--csv", ties, "--name", "m", "--weights", weights, "--out", out)
    check(p.returncode == 0, f"choose_risk.py failed: {p.stderr!r}")
    if p.returncode == 0:
        _, meta = load_file(out)
        check(meta.get("default_far") == "4:0.5", f"a tie of distances: default_far {meta.get('default_far')!r}, 4:0.5 expected")

    # An older table without the far columns with a newer one appended: refused, not misread.
    mixed = os.path.join(d, "mixed.csv")
    with open(mixed, "w") as f:
        f.write(",".join(FIELDS[:-2]) + "\n")
        f.write('"m a=0.2",0.2,126,seen,80,0.1,50,0.1,0.5,0.1,0.02\n')
        f.write('"m a=0.2 far=3:0.5",0.2,126,seen,80,0.1,50,0.05,0.5,0.1,0.02,3.0,0.5\n')
    p = run("--csv", mixed, "--name", "m", "--weights", weights, "--out", out)
    check(p.returncode != 0 and p.stderr.count("\n") == 1 and "more fields" in p.stderr,
          f"a table with more fields than its header: exit {p.returncode}, {p.stderr!r}")

    p = run("--csv", val, "--name", "absent", "--weights", weights, "--out", out)
    check(p.returncode != 0 and p.stderr.count("\n") == 1 and "absent" in p.stderr,
          f"a table without the model's rows: exit {p.returncode}, {p.stderr!r}")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("choose_risk.py: every check passed")
