#!/usr/bin/python3
"""Trains the reference AutoEncoder with the paper's recipe (the same one as hallucinate-train):
RMSLE on scaled values, Adam (lr 1e-3, PyTorch defaults), shuffled batches of 32, each sample flipped
with p = 0.5, Gaussian input noise with sigma in METRES (default 0.02 m, the paper's reading; the
authors' code adds 0.02 after scaling, i.e. 0.6 m: pass --noise 0.6 for that), ground truth
min(x, y). Preprocessing is the run-time front end's: NaN and +inf -> max range, / max range,
clamp to [0, 1]. Writes a state_dict .safetensors with the authors' keys and full metadata.

    /usr/bin/python3 python/train.py --data DIR --out model.safetensors [--epochs 2000]
    /usr/bin/python3 python/train.py --data DIR --time-epochs 2     # seconds per epoch, nothing written
"""
import argparse
import math
import os
import sys
import time
from fractions import Fraction

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import make_model, save_file  # noqa: E402


def rmsle(yhat, y):
    """The authors' loss on scaled values: sqrt(mean((ln(yhat + 1) - ln(y + 1))^2)) over the batch."""
    return torch.sqrt(torch.mean((torch.log(yhat + 1) - torch.log(y + 1)) ** 2))


def preprocess(x, y, max_range=30.0):
    """Metres (NaN / inf as a sensor gives them) -> scaled [0, 1] input and target y = min(x, y)."""
    def scale(a):
        a = np.array(a, dtype=np.float64)
        a[np.isnan(a) | (a == np.inf)] = max_range
        return np.clip(a / max_range, 0.0, 1.0)
    xs, ys = scale(x), scale(y)
    return xs, np.minimum(xs, ys)


def load_pair(data, split, max_range):
    x = np.load(os.path.join(data, f"{split}_x.npy"))
    y = np.load(os.path.join(data, f"{split}_y.npy"))
    if x.ndim != 2 or x.shape != y.shape:
        sys.exit(f"error: {split}_x.npy {x.shape} and {split}_y.npy {y.shape} are not two [count, beams] arrays")
    xs, ys = preprocess(x, y, max_range)
    return torch.from_numpy(xs).float(), torch.from_numpy(ys).float()


def evaluate(model, x, y, batch=32):
    """Mean of per-batch RMSLE (batch 32), as the paper's test figure; eval mode (running statistics)."""
    model.eval()
    losses = []
    with torch.no_grad():
        for i in range(0, len(x), batch):
            losses.append(rmsle(model(x[i:i + batch]), y[i:i + batch]).item())
    model.train()
    return float(np.mean(losses))


def epoch(model, opt, x, y, gen, batch, noise_scaled, flip=True):
    n = len(x)
    order = torch.randperm(n, generator=gen)
    total, count = 0.0, 0
    for i in range(0, n, batch):
        idx = order[i:i + batch]
        xb, yb = x[idx], y[idx]
        if flip:
            f = torch.rand(len(idx), generator=gen) < 0.5
            xb = torch.where(f[:, None], xb.flip(1), xb)
            yb = torch.where(f[:, None], yb.flip(1), yb)
        if noise_scaled > 0:
            xb = (xb + noise_scaled * torch.randn(xb.shape, generator=gen)).clamp(0.0, 1.0)
        opt.zero_grad()
        loss = rmsle(model(xb), yb)
        loss.backward()
        opt.step()
        total += loss.item()
        count += 1
    return total / count


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", required=True, help="folder with train_x.npy, train_y.npy, val_x.npy, val_y.npy")
    p.add_argument("--out", help="weights file to write (.safetensors)")
    p.add_argument("--epochs", type=int, default=2000)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--skip", choices=["add", "none"], default="add")
    p.add_argument("--gamma", default="2")
    p.add_argument("--noise", type=float, default=0.02, help="input noise sigma in metres (0: none)")
    p.add_argument("--max-range", type=float, default=30.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--time-epochs", type=int, default=0, help="only time this many epochs and print s/epoch")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    x, y = load_pair(args.data, "train", args.max_range)
    beams = x.shape[1]
    shape = {126: "authors", 128: "paper"}.get(beams)
    if shape is None:
        sys.exit(f"error: {beams} beams; the reference model has 126 (authors) or 128 (paper)")
    model = make_model(shape, skip=args.skip, gamma=Fraction(args.gamma))
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    noise = args.noise / args.max_range
    if args.time_epochs:
        epoch(model, opt, x[:args.batch * 20], y[:args.batch * 20], gen, args.batch, noise)  # warm-up
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(args.time_epochs):
            epoch(model, opt, x, y, gen, args.batch, noise)
        dt = (time.perf_counter() - t0) / args.time_epochs
        dc = (time.process_time() - c0) / args.time_epochs
        print(f"pytorch_seconds_per_epoch {dt:.3f} cpu_seconds_per_epoch {dc:.3f} samples {len(x)} threads {args.threads}")
        return
    if not args.out:
        sys.exit("error: --out is required unless --time-epochs is given")
    vx, vy = load_pair(args.data, "val", args.max_range)
    best, best_state = math.inf, None
    for e in range(1, args.epochs + 1):
        t0 = time.perf_counter()
        train_loss = epoch(model, opt, x, y, gen, args.batch, noise)
        val = evaluate(model, vx, vy)
        if val < best:
            best, best_state = val, {k: v.clone() for k, v in model.state_dict().items()}
        print(f"epoch {e} loss {train_loss:.6f} val_rmsle {val:.6f} time {time.perf_counter() - t0:.2f}s", flush=True)
    model.load_state_dict(best_state)
    meta = model.metadata(trainer="python/train.py", seed=args.seed, epochs=args.epochs, noise_m=args.noise,
                          val_rmsle=f"{best:.6f}", dataset=os.path.abspath(args.data))
    tmp = args.out + ".tmp"
    save_file(model.state_dict(), tmp, meta)
    os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
