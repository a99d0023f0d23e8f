#!/usr/bin/python3
"""The fine-tuning pipeline end to end on a tiny simulated drive (docs/finetune.md): hallucinate-sim
record, hallucinate-label, tools/train/finetune.sh. Fails (non-zero exit, a line per failure) when: a
recording the labeller cannot read (no folder, a missing key, a laser off the model's 0.5 degree grid,
a rate of 0, a NaN pose, --labels truth without truth.npy) or a command line the map cannot use (--laser-map
without --accumulate or with --labels truth, --min-return-frames without the laser map) is not refused with one
error line and no output folder; the labels
lack a label mask with both labelled and unlabelled beams, or labels.txt its figures; finetune.sh
does not write a model that hallucinate-eval loads, that says it was trained with a label mask, and
that differs from the model it started from."""
import argparse
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "python"))
sys.path.insert(0, HERE)
from head_cli_check import check, failures, run  # noqa: E402
from hallucinate_ref import load_file  # noqa: E402


def one_line_error(p, what, needle):
    lines = p.stderr.strip().splitlines()
    check(len(lines) == 1 and needle in p.stderr, f"{what}: expected one error line naming '{needle}', got {p.stderr.strip()!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    sim = os.path.join(a.build, "tools", "sim", "hallucinate-sim")
    label = os.path.join(a.build, "tools", "train", "hallucinate-label")
    evaluate = os.path.join(a.build, "tools", "train", "hallucinate-eval")
    w = lambda name: os.path.join(a.work, name)  # noqa: E731
    recipe = os.path.join(ROOT, "tools", "sim", "recipes", "new_building.recipe")
    run([sim, "record", "--recipe", recipe, "--split", "building", "--minutes", "1", "--out", w("rec"), "--quiet"])
    run([sim, "generate", "--recipe", recipe, "--split", "test_building", "--out", w("test"), "--quiet"])

    # Recordings the labeller must refuse.
    p = run([label, w("nothing"), "--out", w("bad")], expect=1)
    one_line_error(p, "no recording", "recording.txt")
    broken = w("broken")
    shutil.copytree(w("rec"), broken)
    with open(os.path.join(broken, "recording.txt")) as f:
        text = [line for line in f if not line.startswith("fx ")]
    with open(os.path.join(broken, "recording.txt"), "w") as f:
        f.writelines(text)
    one_line_error(run([label, broken, "--out", w("bad")], expect=1), "missing key", "'fx'")
    with open(os.path.join(broken, "recording.txt"), "w") as f:
        f.writelines(line if not line.startswith("laser_angle_increment") else "laser_angle_increment 0.017453292519943295\n"
                     for line in open(os.path.join(w("rec"), "recording.txt")))
    one_line_error(run([label, broken, "--out", w("bad")], expect=1), "1 degree laser", "0.5 degree")
    with open(os.path.join(broken, "recording.txt"), "w") as f:
        f.writelines(line if not line.startswith("rate_hz") else "rate_hz 0\n" for line in open(os.path.join(w("rec"), "recording.txt")))
    one_line_error(run([label, broken, "--out", w("bad")], expect=1), "rate 0", "rate_hz")
    shutil.copyfile(os.path.join(w("rec"), "recording.txt"), os.path.join(broken, "recording.txt"))
    poses = np.load(os.path.join(w("rec"), "poses.npy"))
    poses[3, 1] = np.nan
    np.save(os.path.join(broken, "poses.npy"), poses)
    one_line_error(run([label, broken, "--out", w("bad"), "--accumulate", "10"], expect=1), "NaN pose", "frame 3")
    os.remove(os.path.join(broken, "truth.npy"))
    one_line_error(run([label, broken, "--out", w("bad"), "--labels", "truth"], expect=1), "no truth", "truth.npy")
    # The map's options without the map, or with numbers it cannot use: a bad command line (exit 2).
    for args, needle in (
            (["--laser-map", "4"], "--accumulate"),
            (["--min-points", "3"], "--accumulate"),
            (["--accumulate", "10", "--labels", "truth", "--laser-map", "4"], "--labels truth"),
            (["--laser-map", "4", "--labels", "truth"], "--labels truth"),
            (["--accumulate", "10", "--laser-map", "0", "--min-return-frames", "3"], "--laser-map > 0"),
            (["--accumulate", "10", "--laser-map", "-1"], "--laser-map"),
            (["--accumulate", "10", "--min-return-frames", "0"], "--min-return-frames")):
        one_line_error(run([label, w("rec"), "--out", w("bad"), *args], expect=2), " ".join(args), needle)
    check(not os.path.exists(w("bad")), "a refused recording left an output folder")

    # The pipeline: finetune.sh labels (accumulated) and trains one epoch.
    env = dict(os.environ, FINETUNE_EPOCHS="1", FINETUNE_MINUTES="5")
    p = subprocess.run(["bash", os.path.join(ROOT, "tools", "train", "finetune.sh"), a.build, w("rec"), w("ft.safetensors")],
                       capture_output=True, text=True, env=env)
    check(p.returncode == 0, f"finetune.sh: exit {p.returncode}: {p.stderr.strip()}")
    labels = w("ft.labels")
    mask = np.load(os.path.join(labels, "train_mask.npy"))
    y = np.load(os.path.join(labels, "train_y.npy"))
    check(mask.shape == y.shape and mask.shape[1] == 126, f"labels: mask {mask.shape}, y {y.shape}")
    check(set(np.unique(mask)) == {0.0, 1.0}, f"the label mask holds {np.unique(mask)}, not both 0 and 1")
    check(bool(np.all(np.isnan(y[mask == 0]))) and not np.any(np.isnan(y[mask == 1])), "unlabelled beams are not NaN, or labelled ones are")
    summary = open(os.path.join(labels, "labels.txt")).read()
    for key in ("beams_labelled", "train ", "label_quality"):
        check(key in summary, f"labels.txt lacks '{key}': {summary!r}")
    p = run([evaluate, "--weights", w("ft.safetensors"), "--data", w("test"), "--split", "test_building"])
    check(p.stdout.startswith("split test_building samples 2400 rmsle "), f"hallucinate-eval on the fine-tuned model: {p.stdout[:80]!r}")
    if os.path.exists(w("ft.safetensors")):
        _, meta = load_file(w("ft.safetensors"))
        check(meta.get("label_mask", "").endswith("train_mask.npy"), f"the model does not say it trained with a label mask: {meta}")
        base = open(os.path.join(ROOT, "weights", "default.safetensors"), "rb").read()
        check(open(w("ft.safetensors"), "rb").read() != base, "the fine-tuned model is the base model")
    if failures:
        print(f"{len(failures)} failure(s)")
        sys.exit(1)
    print("fine-tuning pipeline: all checks passed")


if __name__ == "__main__":
    main()
