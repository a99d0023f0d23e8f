#!/usr/bin/python3
"""Writes the training-parity goldens the C++ trainer is checked against, from PyTorch in train mode:
for skip {none, add} x gamma {1/2, 2} and float64/float32, a starting state_dict, batches of scaled
scans and targets (y <= x), the RMSLE loss and every parameter's gradient on the first batch, the
running statistics after that forward pass, and the state_dict after 10 Adam steps (one batch each).
Each configuration also as NAME_frozen: trained with every BatchNorm in eval mode (normalising by the
running statistics, which stay as they are: hallucinate-train --frozen-statistics).

    /usr/bin/python3 python/make_train_goldens.py --out build/golden/train
"""
import argparse
import os
import sys
from fractions import Fraction

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import make_model, save_file  # noqa: E402
from train import rmsle  # noqa: E402  (the recipe's loss, shared with the training script)

CONFIGS = [("none", "g1_2", Fraction(1, 2)), ("none", "g2", Fraction(2)),
           ("add", "g1_2", Fraction(1, 2)), ("add", "g2", Fraction(2))]
DTYPES = {"f64": torch.float64, "f32": torch.float32}
BATCH, STEPS = 32, 10


def scenes(gen, count, beams):
    """Scaled scans that look like rooms: walls at a few distances, open directions at max range,
    near clutter; the target is the scan with some beams shortened by unseen obstacles."""
    x = torch.empty(count, beams, dtype=torch.float64)
    for b in range(count):
        cuts = sorted(torch.randint(1, beams, (5,), generator=gen).tolist())
        edges = [0] + cuts + [beams]
        for lo, hi in zip(edges, edges[1:]):
            level = torch.rand(1, generator=gen, dtype=torch.float64).item()
            x[b, lo:hi] = 1.0 if level > 0.85 else 0.02 + 0.5 * level
        x[b] += 0.01 * torch.randn(beams, generator=gen, dtype=torch.float64)
    x = x.clamp(0.0, 1.0)
    hidden = torch.rand(count, beams, generator=gen, dtype=torch.float64)
    y = torch.where(torch.rand(count, beams, generator=gen) < 0.3, x * hidden, x)
    return x, torch.minimum(x, y)


def start(model, gen):
    """Default PyTorch initialisation, then BatchNorm scale/shift and running statistics moved off
    their defaults so every gradient and every update is exercised; the last BatchNorm maps to
    0.5 +- 0.3 so ReLU and clamp(max=1) both cut some beams."""
    with torch.no_grad():
        for bn in model.bns:
            bn.weight.uniform_(0.5, 1.5, generator=gen)
            bn.bias.normal_(0.0, 0.2, generator=gen)
            bn.running_mean.normal_(0.0, 0.1, generator=gen)
            bn.running_var.uniform_(0.5, 2.0, generator=gen)
        model.bns[-1].weight.fill_(0.3)
        model.bns[-1].bias.fill_(0.5)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    seed = 10
    for skip, gname, gamma in CONFIGS:
        seed += 1
        gen = torch.Generator().manual_seed(seed)
        torch.manual_seed(seed)
        base = make_model("authors", skip=skip, gamma=gamma).double()
        start(base, gen)
        xs, ys = zip(*(scenes(gen, BATCH, base.beams) for _ in range(STEPS)))
        # float32 starts from the same numbers as float64 (rounded), so the two can be compared.
        for (dname, dtype), frozen in [(d, f) for f in (False, True) for d in DTYPES.items()]:
            name = f"authors_{skip}_{gname}_{dname}" + ("_frozen" if frozen else "")
            model = make_model("authors", skip=skip, gamma=gamma).to(dtype)
            model.load_state_dict(base.state_dict())
            model.train()
            if frozen:
                for bn in model.bns:
                    bn.eval()
            x, y = torch.stack(xs).to(dtype), torch.stack(ys).to(dtype)
            meta = model.metadata(provenance="python/make_train_goldens.py", config=name)
            save_file(model.state_dict(), os.path.join(args.out, name + ".start.safetensors"), meta)
            save_file({"x": x, "y": y}, os.path.join(args.out, name + ".batches.safetensors"))
            start_state = {k: v.clone() for k, v in model.state_dict().items()}

            # Gradients on batch 0 (the forward also moves the running statistics once).
            model.zero_grad()
            loss = rmsle(model(x[0]), y[0])
            loss.backward()
            grads = {"loss": loss.detach().reshape(1)}
            for k, v in model.named_parameters():
                grads["grad." + k] = v.grad
            for k, v in model.state_dict().items():
                if "running" in k:
                    grads["after." + k] = v
            save_file(grads, os.path.join(args.out, name + ".grads.safetensors"))

            # 10 Adam steps from the same start, one batch each.
            model.load_state_dict(start_state)
            opt = torch.optim.Adam(model.parameters(), lr=1e-3)
            losses = []
            for s in range(STEPS):
                opt.zero_grad()
                loss = rmsle(model(x[s]), y[s])
                loss.backward()
                opt.step()
                losses.append(loss.item())
            out = dict(model.state_dict())
            out["losses"] = torch.tensor(losses, dtype=torch.float64)
            save_file(out, os.path.join(args.out, name + ".adam.safetensors"))
    print(f"training goldens written to {args.out}")


if __name__ == "__main__":
    main()
