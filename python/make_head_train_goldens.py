#!/usr/bin/python3
"""Writes the training-parity goldens of the losses beyond RMSLE (include/hallucinate/train/losses.hpp),
from PyTorch in train mode, in the layout of make_train_goldens.py (start state_dict, 10 batches, loss
and every gradient on the first batch, running statistics after it, state_dict after 10 Adam steps),
for float64 and float32:

    laplace_add_g2       Laplace head (2 channels), negative log-likelihood
    mixture2_add_g2      mixture of 2 Laplace (6 channels), negative log-likelihood
    pinball_add_g2_q0.2  point head, pinball loss at level 0.2
    pinball_none_g1_2_q0.9  point head, no skip, gamma 1/2, pinball at level 0.9
    masked_rmsle_add_g2     point head, RMSLE, with a label mask
    masked_mixture2_add_g2  mixture of 2 Laplace, NLL, with a label mask
    masked_pinball_add_g2_q0.2  point head, pinball at 0.2, with a label mask
    truncated_laplace_add_g2    Laplace head, the NLL of the belief conditioned on [0, 1] (truncated_nll)
    truncated_mixture2_add_g2   mixture of 2 Laplace, truncated_nll

A label mask (include/hallucinate/train/dataset.hpp) marks beams without ground truth (a depth camera
never saw them); their target is NaN in the batches file, they add nothing to the loss, and the loss is
the mean over the labelled beams. Each scan of a masked batch is labelled on one run of beams, as a
camera's field of view labels a scan; one scan in eight has no labelled beam at all.

The heads are written out here from include/hallucinate/head.hpp's formulas (last layer's channels: K
locations clamp(v, 0, 1)^gamma, K scales min_scale + softplus(v), K weight logits -> softmax), on the
reference AutoEncoder's encoder and decoder with its last layer widened to the head's channels.

    /usr/bin/python3 python/make_head_train_goldens.py --out build/golden/train_heads
"""
import argparse
import os
import sys
from fractions import Fraction

import torch
import torch.nn as nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import make_model, save_file  # noqa: E402
from make_train_goldens import BATCH, DTYPES, STEPS, scenes, start  # noqa: E402

MIN_SCALE = 1.0 / 4096.0  # head.hpp's min_scale

# name, skip, gamma, head components (0: point head), pinball level (None: nll; "rmsle"; "truncated":
# truncated_nll), masked. New configs go last: each takes the next seed.
CONFIGS = [("laplace_add_g2", "add", Fraction(2), 1, None, False),
           ("mixture2_add_g2", "add", Fraction(2), 2, None, False),
           ("pinball_add_g2_q0.2", "add", Fraction(2), 0, 0.2, False),
           ("pinball_none_g1_2_q0.9", "none", Fraction(1, 2), 0, 0.9, False),
           ("masked_rmsle_add_g2", "add", Fraction(2), 0, "rmsle", True),
           ("masked_mixture2_add_g2", "add", Fraction(2), 2, None, True),
           ("masked_pinball_add_g2_q0.2", "add", Fraction(2), 0, 0.2, True),
           ("truncated_laplace_add_g2", "add", Fraction(2), 1, "truncated", False),
           ("truncated_mixture2_add_g2", "add", Fraction(2), 2, "truncated", False),
           # Fine-tuning as finetune.sh does it: masked labels, every BatchNorm in eval mode
           # (hallucinate-train --frozen-statistics).
           ("frozen_masked_mixture2_add_g2", "add", Fraction(2), 2, None, True)]


def channels_of(components):
    return 1 if components == 0 else (2 if components == 1 else 3 * components)


def build(skip, gamma, components):
    model = make_model("authors", skip=skip, gamma=gamma)
    c = channels_of(components)
    if c != 1:  # the last ConvTranspose1d and its BatchNorm give the head's channels
        last = model.convs[-1]
        model.convs[-1] = nn.ConvTranspose1d(last.in_channels, c, last.kernel_size, last.stride, last.padding,
                                             last.output_padding)
        model.bns[-1] = nn.BatchNorm1d(c)
    return model


def raw(model, x):
    """The last BatchNorm's output [batch, C, N]: the reference's layers, without the last ReLU."""
    depth = len(model.channels)
    h = x.unsqueeze(1)
    encoded = []
    for i in range(depth):
        h = torch.relu(model.bns[i](model.convs[i](h)))
        encoded.append(h)
    for j in range(depth):
        h = model.bns[depth + j](model.convs[depth + j](h))
        if j < depth - 1:
            h = torch.relu(h)
            if model.skip == "add":
                h = h + encoded[depth - 2 - j]
    return h


def power(c, gamma):
    return c ** (float(gamma) if gamma.denominator != 1 else int(gamma))


def location(v, gamma):
    # clamp(v, 0, 1)^gamma, written as the point head's ReLU then clamp(max = 1): the same value, and
    # the same gradient mask (0 < v <= 1) as the point head's backward.
    return power(torch.clamp(torch.relu(v), max=1.0), gamma)


def softplus(s):
    return torch.clamp(s, min=0.0) + torch.log1p(torch.exp(-torch.abs(s)))


def masked_mean(per_beam, labelled):
    """The mean over the labelled beams (the plain mean when every beam is labelled)."""
    if bool(labelled.all()):
        return per_beam.mean()
    return torch.where(labelled, per_beam, torch.zeros_like(per_beam)).sum() / labelled.sum()


def loss_of(model, x, y, gamma, components, q):
    labelled = ~torch.isnan(y)
    y = torch.where(labelled, y, torch.zeros_like(y))  # no NaN reaches the graph
    v = raw(model, x)
    if components == 0:
        yhat = location(v[:, 0], gamma)
        if q == "rmsle":
            d = torch.log(yhat + 1) - torch.log(y + 1)
            return torch.sqrt(masked_mean(d * d, labelled))
        d = y - yhat
        return masked_mean(torch.where(d >= 0, q * d, (q - 1) * d), labelled)
    k = components
    mu = location(v[:, :k], gamma)
    b = MIN_SCALE + softplus(v[:, k:2 * k])
    yk = y.unsqueeze(1)
    # truncated_nll: + log Z, Z = sum_k w_k m_k, m_k the component's mass in [0, 1]
    mass = -0.5 * (torch.expm1(-mu / b) + torch.expm1(-(1 - mu) / b))
    if k == 1:
        nll = (torch.log(2 * b) + torch.abs(yk - mu) / b).sum(dim=1)
        if q == "truncated":
            nll = nll + torch.log(mass).sum(dim=1)
        return masked_mean(nll, labelled)
    logw = torch.log_softmax(v[:, 2 * k:3 * k], dim=1)
    a = logw - torch.log(2 * b) - torch.abs(yk - mu) / b
    nll = -torch.logsumexp(a, dim=1)
    if q == "truncated":
        nll = nll + torch.log((torch.exp(logw) * mass).sum(dim=1))
    return masked_mean(nll, labelled)


def mask_labels(gen, y):
    """Each scan labelled on one run of beams (a camera's view); one scan in eight on none."""
    count, beams = y.shape
    y = y.clone()
    for s in range(count):
        if s % 8 == 7:
            y[s] = float("nan")
            continue
        width = int(torch.randint(beams // 4, beams // 2 + 1, (1,), generator=gen))
        first = int(torch.randint(0, beams - width + 1, (1,), generator=gen))
        y[s, :first] = float("nan")
        y[s, first + width:] = float("nan")
    return y


def start_head(model, gen, components, scale_bias=-3.0):
    """make_train_goldens.start, then the last BatchNorm per channel: locations 0.5 +- 0.3 (ReLU and
    clamp both cut some beams), scales around softplus(scale_bias) (-3: 0.05, a few metres; the
    truncated configs' -1: 0.3, wide enough that a good share of a component's mass lies outside
    [0, 1]), logits +-1."""
    start(model, gen)
    if components == 0:
        return
    k = components
    with torch.no_grad():
        bn = model.bns[-1]
        bn.weight[:k], bn.bias[:k] = 0.3, 0.5
        bn.weight[k:2 * k], bn.bias[k:2 * k] = 0.5, scale_bias
        if k > 1:
            bn.weight[2 * k:], bn.bias[2 * k:] = 1.0, 0.0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    seed = 40
    for name0, skip, gamma, components, q, masked in CONFIGS:
        seed += 1
        gen = torch.Generator().manual_seed(seed)
        torch.manual_seed(seed)
        base = build(skip, gamma, components).double()
        start_head(base, gen, components, -1.0 if q == "truncated" else -3.0)
        xs, ys = zip(*(scenes(gen, BATCH, base.beams) for _ in range(STEPS)))
        if masked:
            ys = tuple(mask_labels(gen, y) for y in ys)
        for dname, dtype in DTYPES.items():
            name = f"{name0}_{dname}"
            model = build(skip, gamma, components).to(dtype)
            model.load_state_dict(base.state_dict())
            model.train()
            if name0.startswith("frozen_"):
                for bn in model.bns:
                    bn.eval()
            x, y = torch.stack(xs).to(dtype), torch.stack(ys).to(dtype)
            save_file(model.state_dict(), os.path.join(args.out, name + ".start.safetensors"),
                      {"provenance": "python/make_head_train_goldens.py", "config": name})
            save_file({"x": x, "y": y}, os.path.join(args.out, name + ".batches.safetensors"))
            start_state = {kk: vv.clone() for kk, vv in model.state_dict().items()}

            model.zero_grad()
            loss = loss_of(model, x[0], y[0], gamma, components, q)
            loss.backward()
            grads = {"loss": loss.detach().reshape(1)}
            for kk, vv in model.named_parameters():
                grads["grad." + kk] = vv.grad
            for kk, vv in model.state_dict().items():
                if "running" in kk:
                    grads["after." + kk] = vv
            save_file(grads, os.path.join(args.out, name + ".grads.safetensors"))

            model.load_state_dict(start_state)
            opt = torch.optim.Adam(model.parameters(), lr=1e-3)
            losses = []
            for s in range(STEPS):
                opt.zero_grad()
                loss = loss_of(model, x[s], y[s], gamma, components, q)
                loss.backward()
                opt.step()
                losses.append(loss.item())
            out = dict(model.state_dict())
            out["losses"] = torch.tensor(losses, dtype=torch.float64)
            save_file(out, os.path.join(args.out, name + ".adam.safetensors"))
            print(f"{name}: loss {grads['loss'].item():.6f}")
    print(f"head training goldens written to {args.out}")


if __name__ == "__main__":
    main()
