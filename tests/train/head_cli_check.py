#!/usr/bin/python3
"""hallucinate-train / hallucinate-eval with the heads and losses beyond the paper's (tiny synthetic
data). Fails (non-zero exit, a line per failure) when: a bad --head, --loss or --quantile, a loss the
head cannot use, or an --init file of another model is not refused with one error line, its exit
status and no output file; a mixture fine-tuned from a point model, or one trained by truncated_nll,
does not state its head and loss; --init without --head does not keep the file's head;
hallucinate-eval does not print the NLL and calibration lines, or not the likelihood the model was
validated by, or its --calibration CSV lacks the grid; a pinball model's evaluation does not give its
level's calibration; tools/train/reliability.py does not draw the diagram; a risk calibration
fitted by tools/train/fit_risk_calibration.py on the validation split does not give that split's
coverage back at its knots through hallucinate-eval, or --uncalibrated does not undo it, or the fit
does not refuse a point model; a model fine-tuned from the shipped file (or resumed) does not keep
its default_risk and risk calibration, or one started from a point model has any; --frozen-statistics
is taken from scratch, changes the running statistics, moves no weight, or a resume ignores it; the
wide mixture (mixture2_wide) does not state its channels, is not read back as itself by --init and
hallucinate-eval, or (with --cli) does not load in hallucinate, or a five-level file of another width
is not refused there with one line."""
import argparse
import csv
import os
import shutil
import subprocess
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
sys.path.insert(0, HERE)
from cli_check import scans  # noqa: E402
from hallucinate_ref import load_file, save_file  # noqa: E402

RELIABILITY = os.path.join(HERE, "..", "..", "tools", "train", "reliability.py")
FIT = os.path.join(HERE, "..", "..", "tools", "train", "fit_risk_calibration.py")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(args, expect=0):
    p = subprocess.run(args, capture_output=True, text=True)
    check(p.returncode == expect, f"{' '.join(map(str, args))}: exit {p.returncode}, expected {expect}; stderr: {p.stderr.strip()}")
    return p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--train", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--cli", help="the hallucinate program: loads the wide file through cli::load_model too")
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    data = os.path.join(a.work, "data")
    os.makedirs(data)
    rng = np.random.default_rng(5)
    for split, n in (("train", 96), ("val", 64), ("test", 64)):
        x, y = scans(rng, n)
        np.save(os.path.join(data, f"{split}_x.npy"), x)
        np.save(os.path.join(data, f"{split}_y.npy"), y)
    out = lambda name: os.path.join(a.work, name)  # noqa: E731
    common = [a.train, "--data", data, "--seed", "1", "--quiet", "--epochs", "1"]

    # Models to start from and to evaluate.
    run(common + ["--out", out("point.safetensors")])
    run(common + ["--skip", "none", "--out", out("point_none.safetensors")])
    run(common + ["--head", "laplace", "--out", out("laplace.safetensors")])
    run(common + ["--head", "mixture2", "--init", out("point.safetensors"), "--out", out("mixture.safetensors")])
    run(common + ["--loss", "pinball", "--quantile", "0.1", "--out", out("pinball.safetensors")])
    run(common + ["--head", "mixture2", "--loss", "truncated_nll", "--out", out("truncated.safetensors")])
    run(common + ["--head", "mixture2_wide", "--out", out("wide.safetensors")])

    # 1. The fine-tuned mixture states its head, its loss and where it started.
    _, meta = load_file(out("mixture.safetensors"))
    for key, want in (("head", "laplace_mixture"), ("components", "2"), ("loss", "nll"), ("init", out("point.safetensors"))):
        check(meta.get(key) == want, f"mixture metadata {key} = {meta.get(key)!r}, expected {want!r}")
    check("val_nll" in meta and "val_rmsle" in meta, f"mixture metadata lacks val_nll / val_rmsle: {sorted(meta)}")
    _, tmeta = load_file(out("truncated.safetensors"))
    check(tmeta.get("loss") == "truncated_nll" and "val_truncated_nll" in tmeta and "val_nll" not in tmeta,
          f"truncated_nll mixture metadata: loss {tmeta.get('loss')!r}, keys {sorted(tmeta)}")
    # hallucinate-eval's likelihood is the one the model was validated by: on the validation split it
    # gives the file's val_nll / val_truncated_nll.
    for name, key in (("mixture", "val_nll"), ("truncated", "val_truncated_nll")):
        p = run([a.eval, "--weights", out(name + ".safetensors"), "--data", data, "--split", "val"])
        words = p.stdout.split()
        label = key[len("val_"):]
        _, m = load_file(out(name + ".safetensors"))
        got = float(words[words.index(label) + 1]) if label in words else float("nan")
        check(abs(got - float(m.get(key, "nan"))) <= 1e-5 * max(1.0, abs(got)),
              f"{name}: hallucinate-eval {label} {got} on the validation split, the file's {key} {m.get(key)}")
    # The wide mixture (WideMixtureSpec) is a network of its own: twice the channels of every layer,
    # named in the metadata, read back as mixture2_wide by --init (the head kept) and by
    # hallucinate-eval, and refused where another network is asked for.
    wide_tensors, wmeta = load_file(out("wide.safetensors"))
    check(wmeta.get("channels") == "32,64,128,256,512" and wmeta.get("head") == "laplace_mixture",
          f"wide metadata channels {wmeta.get('channels')!r}, head {wmeta.get('head')!r}")
    first = wide_tensors.get("convs.0.weight")
    check(first is not None and tuple(first.shape) == (32, 1, 5), f"wide convs.0.weight {None if first is None else tuple(first.shape)}")
    p = run([a.eval, "--weights", out("wide.safetensors"), "--data", data, "--split", "val"])
    words = p.stdout.split()
    got = float(words[words.index("nll") + 1]) if "nll" in words else float("nan")
    check(abs(got - float(wmeta.get("val_nll", "nan"))) <= 1e-5 * max(1.0, abs(got)),
          f"wide: hallucinate-eval nll {got} on the validation split, the file's val_nll {wmeta.get('val_nll')}")
    if a.cli:
        # The programs that load through cli::load_model (hallucinate, navbench, the Python module, ROS)
        # find the wide network by its first level's width; a five-level file of another width is
        # refused with one line that names it.
        scan_file = out("one_scan.txt")
        np.savetxt(scan_file, np.load(os.path.join(data, "val_x.npy"))[:1], fmt="%.4f")
        p = run([a.cli, "--weights", out("wide.safetensors"), "--mode", "raw", scan_file])
        values = p.stdout.split()
        check(len(values) == 126 and all(0.0 <= float(v) <= 30.0 for v in values),
              f"hallucinate with the wide file: {len(values)} values, {values[:3]}")
        other = dict({k: v for k, v in wmeta.items() if k != "crc32"}, channels="24,48,96,192,384")
        save_file(wide_tensors, out("wide_24.safetensors"), other)
        p = run([a.cli, "--weights", out("wide_24.safetensors"), scan_file], expect=1)
        check(p.stderr.count("\n") == 1 and "no compiled network" in p.stderr and "24 channels at the first level" in p.stderr,
              f"a five-level file 24 channels wide: {p.stderr!r}")
    run([a.train, "--data", data, "--quiet", "--epochs", "1", "--init", out("wide.safetensors"), "--out", out("wide_again.safetensors")])
    if os.path.exists(out("wide_again.safetensors")):
        _, again = load_file(out("wide_again.safetensors"))
        check(again.get("channels") == wmeta.get("channels"), f"--init of the wide file made channels {again.get('channels')!r}")
    _, pmeta = load_file(out("pinball.safetensors"))
    check(pmeta.get("loss") == "pinball" and float(pmeta.get("quantile", "nan")) == 0.1, f"pinball metadata {pmeta}")
    _, point_meta = load_file(out("point.safetensors"))
    check("loss" not in point_meta and "head" not in point_meta, "an rmsle point model's metadata gained head or loss keys")

    # 2. Evaluation of a distributional model: the split line with nll, four levels and the beam
    # counts; the CSV's grid; the diagram.
    p = run([a.eval, "--weights", out("mixture.safetensors"), "--data", data, "--split", "test", "--calibration",
             out("mixture.csv")])
    lines = p.stdout.strip().splitlines()
    check(len(lines) == 6 and lines[0].startswith("split test samples 64 ") and " nll " in lines[0], f"eval output {p.stdout!r}")
    levels = [ln.split()[3] for ln in lines[1:5]] if len(lines) == 6 else []
    check(levels == ["0.01", "0.05", "0.1", "0.5"], f"calibration levels printed: {levels}")
    check(len(lines) == 6 and lines[5] == f"calibration test beams all {64 * 126} hidden " + lines[5].split()[6] +
          " near_hidden " + lines[5].split()[8], f"beam count line {lines[-1] if lines else ''!r}")
    with open(out("mixture.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    grid = [j / 1000 for j in range(1, 10)] + [j / 100 for j in range(1, 100)]
    check([float(r["a"]) for r in rows] == grid, "CSV grid is not 0.001 .. 0.009, 0.01 .. 0.99")
    fractions = [float(r["all"]) for r in rows]
    check(all(0 <= v <= 1 for v in fractions) and fractions == sorted(fractions), "CSV fractions are not non-decreasing in a")
    if len(lines) == 6:
        printed = float(lines[2].split()[5])
        at = grid.index(0.05)
        check(abs(printed - fractions[at]) <= 1e-4, f"printed fraction at 0.05 {printed} vs CSV {fractions[at]}")
    p = run(["/usr/bin/python3", RELIABILITY, "--split", "test", "--out", out("diagram.svg"), out("mixture.csv")])
    check(os.path.exists(out("diagram.svg")) and "<svg" in open(out("diagram.svg")).read(), "no reliability SVG")

    # 2b. A risk calibration (include/hallucinate/risk_calibration.hpp) fitted on the validation split
    # by tools/train/fit_risk_calibration.py: read back by hallucinate-eval, each asked knot's coverage
    # on that split is a to within the step of the curve it was read off; --uncalibrated is the file
    # without it.
    run([a.eval, "--weights", out("mixture.safetensors"), "--data", data, "--split", "val", "--calibration",
         out("val.csv")])
    run(["/usr/bin/python3", FIT, "--csv", out("val.csv"), "--weights", out("mixture.safetensors"),
         "--out", out("calibrated.safetensors")])
    _, cmeta = load_file(out("calibrated.safetensors"))
    knots = [tuple(float(v) for v in k.split(":")) for k in cmeta.get("risk_calibration", "").split(",") if k]
    check(len(knots) >= 4 and all(b[0] > a_[0] and b[1] > a_[1] for a_, b in zip(knots, knots[1:])),
          f"fitted knots {knots}")
    with open(out("val.csv"), newline="") as f:
        plain = list(csv.DictReader(f))
    levels = [float(r["belief_level"]) for r in plain]
    coverage = [float(r["all"]) for r in plain]
    check(levels == grid, "an uncalibrated file's belief_level column is not its a")
    run([a.eval, "--weights", out("calibrated.safetensors"), "--data", data, "--split", "val", "--calibration",
         out("val_calibrated.csv")])
    with open(out("val_calibrated.csv"), newline="") as f:
        fitted = {float(r["a"]): r for r in csv.DictReader(f)}
    for asked, level in knots:
        r = fitted.get(asked)
        if r is None:
            check(False, f"asked knot {asked} is not on the CSV grid")
            continue
        check(abs(float(r["belief_level"]) - level) <= 1e-6 * level + 1e-9,
              f"asked {asked}: CSV belief_level {r['belief_level']}, knot {level}")
        j = max(i for i, m in enumerate(levels) if m <= level)
        step = coverage[min(j + 1, len(coverage) - 1)] - coverage[j]
        check(abs(float(r["all"]) - asked) <= step + 1e-9,
              f"asked {asked}: calibrated coverage {r['all']} on the split it was fitted on (curve step {step:.4f})")
    run([a.eval, "--weights", out("calibrated.safetensors"), "--data", data, "--split", "val", "--calibration",
         out("val_uncalibrated.csv"), "--uncalibrated"])
    check(open(out("val_uncalibrated.csv")).read() == open(out("val.csv")).read(),
          "--uncalibrated on the calibrated file differs from the file without the map")
    # The fit refuses a point model, and a CSV without the split, with one line and no file.
    run([a.eval, "--weights", out("point.safetensors"), "--data", data, "--split", "val", "--calibration",
         out("point_val.csv")])
    for args, words in ((["--csv", out("point_val.csv"), "--weights", out("point.safetensors")], "no curve"),
                        (["--csv", out("val.csv"), "--split", "train", "--weights", out("mixture.safetensors")], "no split 'train'"),
                        (["--csv", out("val.csv"), "--weights", out("point.safetensors")], "point head")):
        target = out("refused.safetensors")
        p = run(["/usr/bin/python3", FIT] + args + ["--out", target], expect=1)
        check(words in p.stderr and p.stderr.count("\n") == 1 and not os.path.exists(target),
              f"fit_risk_calibration.py {args}: {p.stderr!r}")

    # 3. A pinball model: its pinball loss and the calibration of its level.
    p = run([a.eval, "--weights", out("pinball.safetensors"), "--data", data, "--split", "test", "--calibration",
             out("pinball.csv")])
    lines = p.stdout.strip().splitlines()
    check(len(lines) == 3 and " pinball " in lines[0] and lines[1].startswith("calibration test a 0.1 all "),
          f"pinball eval output {p.stdout!r}")
    with open(out("pinball.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == 1 and float(rows[0]["a"]) == 0.1, f"pinball CSV {rows}")
    # An rmsle point model: the paper's one line, unchanged.
    p = run([a.eval, "--weights", out("point.safetensors"), "--data", data, "--split", "test"])
    check(len(p.stdout.strip().splitlines()) == 1, f"point eval output {p.stdout!r}")

    # 4. Bad settings and incompatible --init files: one error line, the exit status, no file.
    cases = [
        (["--head", "gaussian"], 2, "--head must be"),
        (["--loss", "mse"], 2, "--loss must be"),
        (["--loss", "nll"], 2, "distributional head"),
        (["--loss", "truncated_nll"], 2, "distributional head"),
        (["--head", "laplace", "--loss", "rmsle"], 2, "trains by nll"),
        (["--head", "mixture2", "--loss", "pinball", "--quantile", "0.1"], 2, "trains by nll"),
        (["--loss", "pinball"], 2, "needs --quantile"),
        (["--loss", "pinball", "--quantile", "1.5"], 2, "strictly between 0 and 1"),
        (["--loss", "pinball", "--quantile", "0"], 2, "strictly between 0 and 1"),
        (["--loss", "pinball", "--quantile", "x"], 2, "not a number"),
        (["--quantile", "0.1"], 2, "with --loss pinball"),
        (["--head", "laplace", "--skip", "none"], 2, "skip add and gamma 2 only"),
        (["--head", "laplace", "--gamma", "1/2"], 2, "skip add and gamma 2 only"),
        (["--head", "laplace", "--init", out("point_none.safetensors")], 1, "skip none, this run add"),
        (["--head", "mixture2", "--init", out("laplace.safetensors")], 1, "is a laplace model"),
        (["--head", "point", "--init", out("mixture.safetensors")], 1, "is a mixture2 model"),
        (["--head", "mixture2_deep", "--init", out("wide.safetensors")], 1, "is a mixture2_wide model"),
        (["--head", "mixture2_wide", "--init", out("laplace.safetensors")], 1, "convs.9.weight' is missing"),
        (["--head", "laplace", "--init", os.path.join(data, "train_x.npy")], 1, "train_x.npy"),
        (["--head", "mixture2", "--frozen-statistics"], 2, "--init file"),
    ]
    for i, (extra, code, words) in enumerate(cases):
        name = out(f"bad{i}.safetensors")
        p = run([a.train, "--data", data, "--quiet", "--epochs", "1", "--out", name] + extra, expect=code)
        check(p.stderr.count("\n") == 1 and "error:" in p.stderr and words in p.stderr,
              f"{extra}: stderr not one error line with '{words}': {p.stderr!r}")
        check(not os.path.exists(name) and not os.path.exists(name + ".tmp"), f"{extra}: output file left behind")
    # 5. --init without --head fine-tunes the file's own head (a mixture stays a mixture).
    run([a.train, "--data", data, "--quiet", "--epochs", "1", "--init", out("mixture.safetensors"), "--out", out("again.safetensors")])
    if os.path.exists(out("again.safetensors")):
        _, started = load_file(out("mixture.safetensors"))
        _, again = load_file(out("again.safetensors"))
        check(again.get("head") == started.get("head") and again.get("components") == started.get("components"),
              f"--init without --head: head {again.get('head')}/{again.get('components')}, the file's {started.get('head')}/{started.get('components')}")
    # 6. A fine-tuned copy keeps its base's risk levels (default_risk, risk_calibration), so it runs
    #    at the level the base was chosen at, not at the median; a --resume keeps them too (read from
    #    the checkpoint, which every epoch writes). A model started from a point model has none, even
    #    from a point file that carries such keys.
    base_tensors, base = load_file(os.path.join(HERE, "..", "..", "weights", "default.safetensors"))
    for key in ("default_risk", "risk_calibration"):
        check(key in base, f"the shipped file lacks {key}: this check needs it")
    # The shipped file with a far level (whether or not it has one), so that default_far is kept too.
    shipped = out("shipped_far.safetensors")
    base = dict({k: v for k, v in base.items() if k != "crc32"}, default_far="2.5:0.6", default_far_chosen_on="here")
    save_file(base_tensors, shipped, base)
    kept_keys = ("default_risk", "default_far", "default_risk_chosen_on", "default_far_chosen_on", "risk_calibration",
                 "risk_calibration_fitted_on")
    tuned = out("tuned.safetensors")
    p = run([a.train, "--data", data, "--epochs", "1", "--init", shipped, "--out", tuned])
    check("kept" in p.stdout and "risk levels" in p.stdout, f"fine-tuning does not say it kept the risk levels: {p.stdout!r}")
    run([a.train, "--data", data, "--quiet", "--epochs", "2", "--head", "mixture2_deep", "--resume", "--checkpoint",
         tuned + ".ckpt", "--out", out("tuned_resumed.safetensors")])
    for name, epoch in ((tuned, None), (tuned + ".ckpt", "2")):
        check(os.path.exists(name), f"{os.path.basename(name)} was not written")
        if not os.path.exists(name):
            continue
        _, m = load_file(name)
        if epoch:
            check(m.get("epoch") == epoch, f"{os.path.basename(name)}: epoch {m.get('epoch')!r}, the resume's {epoch}")
        for key in kept_keys:
            check(m.get(key) == base.get(key), f"{os.path.basename(name)}: {key} = {m.get(key)!r}, the base's {base.get(key)!r}")
        check(m.get("risk_levels_from") == shipped, f"{os.path.basename(name)}: risk_levels_from = {m.get('risk_levels_from')!r}")
    point_tensors, point_meta = load_file(out("point.safetensors"))
    point_meta = {k: v for k, v in point_meta.items() if k != "crc32"}
    save_file(point_tensors, out("point_risky.safetensors"),
              dict(point_meta, default_risk="0.3", default_far="3:0.5", risk_calibration="0.5:0.4", risk_levels_from="x"))
    run([a.train, "--data", data, "--quiet", "--epochs", "1", "--head", "mixture2", "--init", out("point_risky.safetensors"),
         "--out", out("from_risky_point.safetensors")])
    if os.path.exists(out("from_risky_point.safetensors")):
        _, m = load_file(out("from_risky_point.safetensors"))
        check(not any(k in m for k in kept_keys + ("risk_levels_from",)),
              f"a mixture started from a point model took its risk levels: {sorted(m)}")
    # 7. --frozen-statistics: the copy's BatchNorm running statistics are the base's, bit for bit,
    #    while its weights moved; without it they move. A resume must say the same as the checkpoint,
    #    and a resumed frozen run keeps them still. A point model's statistics cannot be frozen into
    #    a mixture (its new channels have none).
    frozen = out("frozen.safetensors")
    run([a.train, "--data", data, "--quiet", "--epochs", "1", "--init", shipped, "--frozen-statistics", "--out", frozen])
    check(os.path.exists(frozen), "frozen.safetensors was not written")
    run([a.train, "--data", data, "--quiet", "--epochs", "2", "--head", "mixture2_deep", "--frozen-statistics", "--resume",
         "--checkpoint", frozen + ".ckpt", "--out", out("frozen_resumed.safetensors")])
    for name, want_same in ((frozen, True), (frozen + ".ckpt", True), (tuned, False)):
        if not os.path.exists(name):
            continue
        t, m = load_file(name)
        stats = [k for k in base_tensors if "running_" in k]
        same = all(torch.equal(t[k], base_tensors[k]) for k in stats)
        check(stats and same == want_same,
              f"{os.path.basename(name)}: running statistics {'equal to' if same else 'not'} the base's")
        moved = any(not torch.equal(t[k], base_tensors[k]) for k in base_tensors if k.endswith(".weight"))
        check(moved, f"{os.path.basename(name)}: no weight moved")
        check((m.get("batchnorm") == "frozen statistics") == want_same, f"{os.path.basename(name)}: batchnorm = {m.get('batchnorm')!r}")
    for ckpt, flag, words in ((frozen + ".ckpt", [], "made with --frozen-statistics"),
                              (tuned + ".ckpt", ["--frozen-statistics"], "made without --frozen-statistics")):
        p = run([a.train, "--data", data, "--quiet", "--epochs", "3", "--head", "mixture2_deep", "--resume", "--checkpoint",
                 ckpt, "--out", out("refused_resume.safetensors")] + flag, expect=1)
        check(words in p.stderr and p.stderr.count("\n") == 1, f"resuming {os.path.basename(ckpt)} {flag}: {p.stderr!r}")
    p = run([a.train, "--data", data, "--quiet", "--epochs", "1", "--head", "mixture2", "--init", out("point.safetensors"),
             "--frozen-statistics", "--out", out("frozen_from_point.safetensors")], expect=1)
    check("point model" in p.stderr and p.stderr.count("\n") == 1 and not os.path.exists(out("frozen_from_point.safetensors")),
          f"--frozen-statistics from a point model into a mixture: {p.stderr!r}")
    if failures:
        print(f"{len(failures)} failure(s)")
        sys.exit(1)
    print("heads and losses: hallucinate-train / hallucinate-eval checks passed")


if __name__ == "__main__":
    main()
