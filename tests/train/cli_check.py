#!/usr/bin/python3
"""End-to-end check of hallucinate-train and hallucinate-eval on a tiny synthetic dataset.
Fails (non-zero exit, a line per failure) when: PyTorch cannot load the trained file strictly,
its metadata lacks a key, PyTorch's test RMSLE differs from hallucinate-eval's, the same seed gives
different bytes, a resumed run differs from an uninterrupted one, or bad input is not refused
cleanly (exit code, one-line message, no output file left)."""
import argparse
import os
import shutil
import subprocess
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
from hallucinate_ref import AutoEncoder, load_file, make_model  # noqa: E402
from train import evaluate, preprocess  # noqa: E402

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def scans(rng, count, beams=126):
    """Rooms as a laser sees them (metres): walls, open directions (inf / NaN), hidden obstacles."""
    x = np.empty((count, beams), np.float32)
    for b in range(count):
        cuts = np.sort(rng.integers(1, beams, 4))
        edges = np.concatenate([[0], cuts, [beams]])
        for lo, hi in zip(edges[:-1], edges[1:]):
            x[b, lo:hi] = rng.uniform(0.5, 12.0)
        x[b] += rng.normal(0, 0.02, beams)
    x[rng.random(x.shape) < 0.05] = np.inf
    x[rng.random(x.shape) < 0.02] = np.nan
    y = np.where(rng.random(x.shape) < 0.3, np.nan_to_num(x, nan=30, posinf=30) * rng.uniform(0.3, 1.0, x.shape), x)
    return x, y.astype(np.float32)


def run(args, expect=0):
    p = subprocess.run(args, capture_output=True, text=True)
    check(p.returncode == expect, f"{' '.join(map(str, args))}: exit {p.returncode}, expected {expect}; stderr: {p.stderr.strip()}")
    return p


def printed_rates(p):
    """The rates hallucinate-train printed, one per epoch line."""
    return [float(line.split(" lr ")[1].split()[0]) for line in p.stdout.splitlines() if line.startswith("epoch ")]


def pytorch_rates(make_scheduler, epochs, lr=0.01):
    """The rate of each epoch under a PyTorch scheduler stepped once per epoch, as the trainer does."""
    opt = torch.optim.Adam([torch.zeros(1, requires_grad=True)], lr=lr)
    scheduler = make_scheduler(opt)
    rates = []
    for _ in range(epochs):
        rates.append(opt.param_groups[0]["lr"])
        opt.step()
        scheduler.step()
    return rates


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--train", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    data = os.path.join(a.work, "data")
    os.makedirs(data)
    rng = np.random.default_rng(3)
    for split, n in (("train", 160), ("val", 64), ("test", 70)):
        x, y = scans(rng, n)
        np.save(os.path.join(data, f"{split}_x.npy"), x)
        np.save(os.path.join(data, f"{split}_y.npy"), y)
    out = lambda name: os.path.join(a.work, name)  # noqa: E731
    common = [a.train, "--data", data, "--seed", "4", "--quiet"]

    # 1. Train; PyTorch loads the file strictly and agrees with hallucinate-eval.
    run(common + ["--epochs", "3", "--out", out("a.safetensors")])
    tensors, meta = load_file(out("a.safetensors"))
    for key in ("beams", "channels", "kernel", "stride", "encoder_padding", "decoder_padding", "output_padding",
                "skip", "gamma", "max_range", "bn_eps", "dataset", "seed", "epochs", "val_rmsle"):
        check(key in meta, f"metadata key {key} missing")
    model = make_model("authors", skip=meta.get("skip", "add"), gamma=meta.get("gamma", "2"))
    try:
        model.load_state_dict(tensors, strict=True)
    except Exception as e:  # noqa: BLE001
        check(False, f"PyTorch load_state_dict: {e}")
    xt, yt = preprocess(np.load(os.path.join(data, "test_x.npy")), np.load(os.path.join(data, "test_y.npy")))
    torch_rmsle = evaluate(model, torch.from_numpy(xt).float(), torch.from_numpy(yt).float())
    p = run([a.eval, "--weights", out("a.safetensors"), "--data", data, "--split", "test", "--split", "val"])
    lines = p.stdout.strip().splitlines()
    check(len(lines) == 2 and lines[0].startswith("split test samples 70 "), f"eval output: {p.stdout!r}")
    if lines:
        fields = lines[0].split()
        cpp_rmsle, baseline = float(fields[fields.index("rmsle") + 1]), float(fields[fields.index("baseline_rmsle") + 1])
        check(abs(cpp_rmsle - torch_rmsle) <= 1e-5 * max(torch_rmsle, 1e-3),
              f"hallucinate-eval rmsle {cpp_rmsle} vs PyTorch {torch_rmsle}")
        d = np.log(xt + 1) - np.log(yt + 1)
        base = np.mean([np.sqrt(np.mean(d[i:i + 32] ** 2)) for i in range(0, len(d), 32)])
        check(abs(baseline - base) <= 1e-6, f"baseline {baseline} vs {base}")

    # 2. Same seed, same threads: the same bytes.
    run(common + ["--epochs", "3", "--out", out("b.safetensors")])
    check(open(out("a.safetensors"), "rb").read() == open(out("b.safetensors"), "rb").read(),
          "two runs with the same seed wrote different weights")

    # 3. Resume: 2 epochs, then on to 3, equals 3 epochs in one go (checkpoint tensors).
    run(common + ["--epochs", "2", "--out", out("c.safetensors")])
    run(common + ["--epochs", "3", "--out", out("c.safetensors"), "--resume"])
    t3, _ = load_file(out("a.safetensors.ckpt"))
    tr, mr = load_file(out("c.safetensors.ckpt"))
    check(set(t3) == set(tr) and all(torch.equal(t3[k], tr[k]) for k in t3), "resumed run differs from an uninterrupted one")
    check(mr.get("epoch") == "3", f"resumed checkpoint epoch {mr.get('epoch')}")

    # 4. Fine-tuning starts from a weights file: one epoch from a.safetensors moves away from it.
    run(common + ["--epochs", "1", "--init", out("a.safetensors"), "--out", out("d.safetensors")])
    td, _ = load_file(out("d.safetensors"))
    check(all(td[k].shape == tensors[k].shape for k in tensors), "fine-tuned file has other shapes")
    delta = max((td[k].double() - tensors[k].double()).abs().max().item() for k in tensors if k.endswith("weight"))
    check(0 < delta < 0.05, f"fine-tuning moved the weights by {delta} (expected a small, non-zero change)")

    # 5. A cosine schedule: each epoch's rate is PyTorch's CosineAnnealingLR (T_max = the epochs, stepped
    # once per epoch); its first epoch runs at --lr, so one epoch of it trains exactly as a constant rate;
    # more epochs train differently.
    sched = ["--lr", "0.01", "--lr-schedule", "cosine", "--lr-final", "0.0005"]
    p = run([a.train, "--data", data, "--seed", "4", "--epochs", "4", "--out", out("e.safetensors")] + sched)
    printed = printed_rates(p)
    torch_rates = pytorch_rates(lambda opt: torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=4, eta_min=0.0005), 4)
    check(len(printed) == 4 and all(abs(c - t) <= 1e-5 * t for c, t in zip(printed, torch_rates)),
          f"cosine rates {printed} vs PyTorch's {torch_rates}")
    _, me = load_file(out("e.safetensors"))
    check(me.get("lr_schedule") == "cosine" and me.get("lr_final") == "0.0005" and me.get("lr_epochs") == "4",
          f"cosine metadata {me.get('lr_schedule')} {me.get('lr_final')} {me.get('lr_epochs')}")
    # A hold: the first epochs at --lr, then the cosine over the rest (PyTorch's SequentialLR of a
    # ConstantLR at factor 1 and a CosineAnnealingLR with T_max = epochs - hold).
    p = run([a.train, "--data", data, "--seed", "4", "--epochs", "5", "--lr-hold", "2",
             "--out", out("eh.safetensors")] + sched)
    printed = printed_rates(p)
    torch_rates = pytorch_rates(lambda opt: torch.optim.lr_scheduler.SequentialLR(opt, [
        torch.optim.lr_scheduler.ConstantLR(opt, factor=1.0, total_iters=2),
        torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=3, eta_min=0.0005)], milestones=[2]), 5)
    check(len(printed) == 5 and all(abs(c - t) <= 1e-5 * t for c, t in zip(printed, torch_rates)),
          f"held cosine rates {printed} vs PyTorch's {torch_rates}")
    check(printed[:3] == [0.01, 0.01, 0.01] and printed[3] < 0.01, f"held cosine rates {printed}: hold 2 not kept")
    _, me = load_file(out("eh.safetensors"))
    check(me.get("lr_hold") == "2" and me.get("lr_epochs") == "5", f"held cosine metadata {me.get('lr_hold')}")
    run(common + ["--epochs", "1", "--lr", "0.01", "--out", out("f.safetensors")])
    run(common + ["--epochs", "1", "--out", out("g.safetensors")] + sched)
    run(common + ["--epochs", "3", "--lr", "0.01", "--out", out("h.safetensors")])
    run(common + ["--epochs", "3", "--out", out("i.safetensors")] + sched)
    tf, _ = load_file(out("f.safetensors"))
    tg, _ = load_file(out("g.safetensors"))
    th, _ = load_file(out("h.safetensors"))
    ti, _ = load_file(out("i.safetensors"))
    check(all(torch.equal(tf[k], tg[k]) for k in tf), "one cosine epoch trained other than one epoch at --lr")
    check(any(not torch.equal(th[k], ti[k]) for k in th), "three cosine epochs trained as three at a constant --lr")

    # 6. Bad input: one line on stderr, exit status, no output file.
    bad = out("bad_x.npy")
    with open(bad, "wb") as f:
        f.write(open(os.path.join(data, "train_x.npy"), "rb").read()[:300])
    cases = [
        ([a.train, "--train-x", bad, "--train-y", os.path.join(data, "train_y.npy"), "--out", out("bad1.safetensors")], 1, "bad1"),
        ([a.train, "--train-x", os.path.join(data, "train_x.npy"), "--train-y", os.path.join(data, "val_y.npy"),
          "--out", out("bad2.safetensors")], 1, "bad2"),
        ([a.train, "--train-x", out("none.npy"), "--train-y", out("none.npy"), "--out", out("bad3.safetensors")], 1, "bad3"),
        ([a.train, "--data", data, "--out", out("bad4.safetensors"), "--gamma", "3"], 2, "bad4"),
        ([a.train, "--data", data, "--out", out("bad5.safetensors"), "--bogus"], 2, "bad5"),
        ([a.train, "--data", data, "--out", out("bad6.safetensors"), "--lr-schedule", "step"], 2, "bad6"),
        ([a.train, "--data", data, "--out", out("bad7.safetensors"), "--lr-final", "0.0001"], 2, "bad7"),
        ([a.train, "--data", data, "--out", out("bad8.safetensors"), "--lr-schedule", "cosine", "--lr-final", "0.5"], 2, "bad8"),
        # a cosine run resumed over more epochs would follow another curve: refused
        ([a.train, "--data", data, "--seed", "4", "--out", out("i.safetensors"), "--epochs", "4", "--resume"] + sched, 1, None),
        # ... and so would one resumed with another hold
        ([a.train, "--data", data, "--seed", "4", "--out", out("eh.safetensors"), "--epochs", "5", "--lr-hold", "1",
          "--resume"] + sched, 1, None),
        ([a.train, "--data", data, "--out", out("bad9.safetensors"), "--lr-hold", "1"], 2, "bad9"),
        # a hold that leaves the cosine one epoch would never lower the rate
        ([a.train, "--data", data, "--out", out("bad10.safetensors"), "--epochs", "3", "--lr-hold", "2"] + sched, 2, "bad10"),
        ([a.train, "--data", data, "--out", out("bad11.safetensors"), "--lr-hold", "-1"] + sched, 2, "bad11"),
        ([a.eval, "--weights", bad, "--data", data], 1, None),
        ([a.eval, "--weights", out("a.safetensors"), "--x", bad, "--y", bad], 1, None),
    ]
    for args, code, name in cases:
        p = run(args, expect=code)
        check(p.stderr.count("\n") == 1 and "error:" in p.stderr, f"{args[1:]}: stderr not one error line: {p.stderr!r}")
        if name:
            check(not os.path.exists(out(name + ".safetensors")), f"{name}: output file left behind")
            check(not os.path.exists(out(name + ".safetensors.tmp")), f"{name}: temporary file left behind")
    p = run([a.train, "--data", data, "--seed", "4", "--out", out("eh.safetensors"), "--epochs", "5", "--lr-hold", "1",
             "--resume"] + sched, expect=1)
    check("--lr-hold 2" in p.stderr, f"a resume with another hold was refused for another reason: {p.stderr!r}")
    if failures:
        print(f"{len(failures)} failure(s)")
        sys.exit(1)
    print("hallucinate-train / hallucinate-eval end-to-end checks passed")


if __name__ == "__main__":
    main()
