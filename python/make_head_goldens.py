#!/usr/bin/python3
"""Writes the goldens of the distributional heads (include/hallucinate/head.hpp) from PyTorch
(hallucinate_ref/heads.py): for each configuration a weights file (random weights, non-trivial
BatchNorm statistics, the last layer's BatchNorm spread so that locations, scales and mixture weights
vary over the beams) and an io file with the inputs [B, N] (random, edge values, and ray-cast rooms
with walls, table and chair legs) and PyTorch's eval-mode per-beam belief and what is derived from it,
all scaled, each a [B, N] tensor:

    inputs, outputs (the median, what infer gives), location_k, scale_k, weight_k (k < K),
    quantile_j at the levels of metadata "levels", within_j (probability_within) at the scaled
    distances of metadata "distances", spread, density_j (the belief's density at quantile_j, float64:
    how well conditioned that quantile is).

    /usr/bin/python3 python/make_head_goldens.py --out build/golden
"""
import argparse
import copy
import math
import os
import sys
from fractions import Fraction

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import heads, load_file, make_model, save_file  # noqa: E402
from hallucinate_ref.model import SPECS, AutoEncoder  # noqa: E402
from make_goldens import calibrate, scans  # noqa: E402

LEVELS = (0.01, 0.05, 0.1, 0.5, 0.9)
DISTANCES = (0.05, 0.1, 0.2, 0.5)  # scaled: 1.5, 3, 6 and 15 m at 30 m

# name: (shape, skip, gamma, head, components, dtype)
CONFIGS = {
    "head_laplace_authors_add_g2": ("authors", "add", Fraction(2), "laplace", 1, torch.float32),
    "head_laplace_authors_none_g1_2": ("authors", "none", Fraction(1, 2), "laplace", 1, torch.float32),
    "head_mixture2_authors_add_g2": ("authors", "add", Fraction(2), "laplace_mixture", 2, torch.float32),
    "head_mixture3_paper_add_g1": ("paper", "add", Fraction(1), "laplace_mixture", 3, torch.float32),
    "head_mixture2_authors_add_g2_f64": ("authors", "add", Fraction(2), "laplace_mixture", 2, torch.float64),
}


def spread_last_layer(model, gen):
    """The last BatchNorm's affine per channel: locations about 0.5 +- 0.3 (a mixture's from near to
    far), raw scales about -4 +- 1.5 (softplus: from 1e-3 to 0.1 scaled), logits about 0 +- 1.5."""
    K, bn = model.components, model.bns[-1]
    with torch.no_grad():
        for k in range(K):
            bn.weight[k] = 0.3
            bn.bias[k] = 0.5 if K == 1 else 0.25 + 0.5 * k / (K - 1)
            bn.weight[K + k] = 1.5
            bn.bias[K + k] = -4.0 + 0.5 * torch.randn(1, generator=gen).item()
        for k in range(2 * K, bn.weight.numel()):
            bn.weight[k] = 1.5
            bn.bias[k] = 0.3 * torch.randn(1, generator=gen).item()


def ray_circle(c, s, cx, cy, r):
    """Distance along the unit ray (c, s) from the origin to a circle, or inf."""
    b = c * cx + s * cy
    disc = b * b - (cx * cx + cy * cy - r * r)
    if disc < 0:
        return math.inf
    t = b - math.sqrt(disc)
    return t if t > 0 else math.inf


def ray_segment(c, s, x0, y0, x1, y1):
    """Distance along the unit ray (c, s) from the origin to a segment, or inf."""
    ex, ey = x1 - x0, y1 - y0
    den = c * ey - s * ex
    if abs(den) < 1e-12:
        return math.inf
    t = (x0 * ey - y0 * ex) / den
    u = (x0 * s - y0 * c) / den
    return t if t > 0 and 0 <= u <= 1 else math.inf


def rooms(gen, count, beams, max_range=30.0):
    """Scaled laser scans of ray-cast rooms, the 0.5 degree beams centred ahead: a back wall and two
    side walls (sometimes a doorway open to beyond max range), table legs (4 small circles), chair
    legs, a cabinet (a box), 1 cm range noise."""
    def uniform(lo, hi):
        return lo + (hi - lo) * torch.rand(1, generator=gen, dtype=torch.float64).item()

    out = torch.empty(count, beams, dtype=torch.float64)
    for b in range(count):
        front, left, right = uniform(1.5, 14.0), uniform(0.8, 6.0), -uniform(0.8, 6.0)
        segments = [(front, right, front, left), (-1.0, left, front, left), (-1.0, right, front, right)]
        if b % 2:  # a doorway in the back wall: beams through it see nothing
            y0 = uniform(right + 0.1, left - 1.0)
            segments = [(front, right, front, y0), (front, y0 + 0.9, front, left)] + segments[1:]
        circles = []
        tx, ty = uniform(0.8, front - 0.4), uniform(right + 0.3, left - 0.3)
        w, d = uniform(0.6, 1.6), uniform(0.5, 1.0)
        for dx in (0.0, d):
            for dy in (0.0, w):
                circles.append((tx + dx, ty - w / 2 + dy, 0.025))
        cx, cy = uniform(0.6, front - 0.3), uniform(right + 0.2, left - 0.2)
        for dx in (0.0, 0.4):
            for dy in (0.0, 0.4):
                circles.append((cx + dx, cy + dy, 0.015))
        bx, by, bw = uniform(1.0, front), uniform(right, left), uniform(0.3, 0.8)
        segments += [(bx, by, bx + bw, by), (bx, by, bx, by + bw), (bx + bw, by, bx + bw, by + bw),
                     (bx, by + bw, bx + bw, by + bw)]
        for i in range(beams):
            angle = math.radians(0.5 * (i - (beams - 1) / 2))
            c, s = math.cos(angle), math.sin(angle)
            r = min([ray_segment(c, s, *g) for g in segments] + [ray_circle(c, s, *g) for g in circles])
            r = max_range if not math.isfinite(r) else r + 0.01 * torch.randn(1, generator=gen).item()
            out[b, i] = min(max(r, 0.0), max_range) / max_range
    return out


def inputs(gen, beams, dtype):
    """12 of make_goldens' scans (0, 1, edge values, noise, piecewise rooms) and 12 ray-cast rooms."""
    return torch.cat([scans(gen, 12, beams, torch.float64), rooms(gen, 12, beams)]).to(dtype)


def density(belief, r):
    """The belief's density at r [batch, N], in float64: a quantile's sensitivity is 1 / density."""
    f = None
    for k in range(belief.components):
        mu, s = belief.location[:, k].double(), belief.scale[:, k].double()
        t = belief.weight[:, k].double() * torch.exp(-(r.double() - mu).abs() / s) / (2 * s)
        f = t if f is None else f + t
    return f


def derived(belief):
    """The io tensors of one belief (see the module's docstring)."""
    io = {"outputs": heads.quantile(belief, 0.5), "spread": heads.spread(belief)}
    for k in range(belief.components):
        io[f"location_{k}"] = belief.location[:, k]
        io[f"scale_{k}"] = belief.scale[:, k]
        io[f"weight_{k}"] = belief.weight[:, k]
    for j, a in enumerate(LEVELS):
        q = heads.quantile(belief, a)
        io[f"quantile_{j}"] = q
        io[f"density_{j}"] = density(belief, q)
    for j, d in enumerate(DISTANCES):
        io[f"within_{j}"] = heads.probability_within(belief, d)
    return io


def io_metadata(name):
    return {"provenance": "python/make_head_goldens.py", "config": name,
            "levels": ",".join(map(repr, LEVELS)), "distances": ",".join(map(repr, DISTANCES))}


def make(name, shape, skip, gamma, head, components, dtype, seed):
    gen = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    model = make_model(shape, skip=skip, gamma=gamma, head=head, components=components).to(dtype)
    calibrate(model, gen, model.beams)
    spread_last_layer(model, gen)
    model.eval()
    return model, gen


def exact(model, x, belief_of=None):
    """The same weights and inputs in float64: how far float32 itself is from the function."""
    double = copy.deepcopy(model).double()
    belief = (belief_of or (lambda m, v: m.belief(v)))(double, x.double())
    io = {"outputs_exact": heads.quantile(belief, 0.5)}
    for j, a in enumerate(LEVELS):
        io[f"quantile_{j}_exact"] = heads.quantile(belief, a)
    for j, d in enumerate(DISTANCES):
        io[f"within_{j}_exact"] = heads.probability_within(belief, d)
    return io


def write(out, name, model, gen, metadata=True):
    x = inputs(gen, model.beams, model.bns[0].weight.dtype)
    with torch.no_grad():
        io = derived(model.belief(x))
        assert torch.equal(io["outputs"], model(x))
        io.update(exact(model, x))
    meta = model.metadata(provenance="python/make_head_goldens.py", config=name) if metadata else None
    save_file(model.state_dict(), os.path.join(out, name + ".safetensors"), meta)
    save_file(dict(inputs=x, **io), os.path.join(out, name + ".io.safetensors"), io_metadata(name))


RING_BEAMS = 720


def ring_belief(model, rings, lead=80):
    """The window model's weights on the 720-beam rings unrolled into one long window that starts
    `lead` beams before ring beam 0 (in phase with the ring's 16-beam lattice), its belief read off
    the ring's beams."""
    width = 126 + 16 * -(-(RING_BEAMS + 2 * lead - 126) // 16)
    long_window = AutoEncoder(**dict(SPECS["authors"], beams=width), skip=model.skip, gamma=model.gamma,
                              head=model.head, components=model.components).to(rings.dtype)
    long_window.load_state_dict(model.state_dict())
    long_window.eval()
    index = (torch.arange(width) - lead) % RING_BEAMS
    raw = long_window.raw(rings[:, index])[:, :, lead:lead + RING_BEAMS]
    return heads.decode(raw, model.head, model.gamma, model.components)


def write_ring(out, name, model, gen, count=6):
    """A ring golden for a head: the belief of ring_belief and what is derived from it."""
    x = torch.cat([scans(gen, count // 2, RING_BEAMS, torch.float64),
                   rooms(gen, count - count // 2, RING_BEAMS)]).to(torch.float32)
    with torch.no_grad():
        io = derived(ring_belief(model, x))
        io.update(exact(model, x, ring_belief))
    save_file(model.state_dict(), os.path.join(out, name + ".safetensors"),
              model.metadata(provenance="python/make_head_goldens.py", config=name))
    save_file(dict(inputs=x, **io), os.path.join(out, name + ".io.safetensors"), io_metadata(name))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    for seed, (name, config) in enumerate(CONFIGS.items(), start=300):
        model, gen = make(name, *config, seed)
        write(args.out, name, model, gen)
    # A bare state_dict (no metadata) of the Laplace model, for the loader's shape messages.
    model, gen = make("head_laplace_nometa", *CONFIGS["head_laplace_authors_add_g2"], 350)
    write(args.out, "head_laplace_nometa", model, gen, metadata=False)
    model, gen = make("ring_head_mixture2", *CONFIGS["head_mixture2_authors_add_g2"], 360)
    write_ring(args.out, "ring_head_mixture2", model, gen)
    # The 2-mixture's file with a risk calibration (include/hallucinate/risk_calibration.hpp), for
    # hallucinate-embed --network: knots of the kind tools/train/fit_risk_calibration.py writes.
    tensors, meta = load_file(os.path.join(args.out, "head_mixture2_authors_add_g2.safetensors"))
    meta["risk_calibration"] = "0.01:0.0035501,0.05:0.032268,0.1:0.072671,0.5:0.48355,0.9:0.9105"
    save_file(tensors, os.path.join(args.out, "head_mixture2_calibrated.safetensors"), meta)
    print(f"head goldens written to {args.out}")


if __name__ == "__main__":
    main()
