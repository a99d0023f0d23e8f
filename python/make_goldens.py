#!/usr/bin/python3
"""Writes the parity goldens the C++ tests compare against: for each configuration a weights file
(random weights, non-trivial BatchNorm statistics, the authors' key names, metadata) and an io file
(inputs [B, N] including 0, 1 and values near both, and PyTorch's eval-mode outputs [B, N], scaled).

    /usr/bin/python3 python/make_goldens.py --out build/golden
"""
import argparse
import copy
import os
import sys
import zlib
from fractions import Fraction

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import make_model, save_file  # noqa: E402
from hallucinate_ref.model import SPECS, AutoEncoder  # noqa: E402

GAMMAS = {"g1_2": Fraction(1, 2), "g1": Fraction(1), "g2": Fraction(2), "g4": Fraction(4)}


def calibrate(model, gen, beams):
    """BatchNorm statistics that keep activations alive: batch statistics of a calibration batch,
    then perturbed; the last layer maps to about 0.5 +- 0.3 so the clamp is hit on both sides."""
    with torch.no_grad():
        for bn in model.bns:
            bn.weight.uniform_(0.5, 1.5, generator=gen)
            bn.bias.normal_(0.0, 0.2, generator=gen)
            bn.momentum = None  # cumulative average: one pass gives the batch statistics
        model.train()
        model(scans(gen, 256, beams, model.bns[0].weight.dtype))
        model.eval()
        for bn in model.bns:
            bn.running_var.mul_(torch.empty_like(bn.running_var).uniform_(0.7, 1.4, generator=gen))
            bn.running_mean.add_(0.1 * torch.randn(bn.running_mean.shape, generator=gen) * bn.running_var.sqrt())
            bn.momentum = 0.1
        model.bns[-1].weight.fill_(0.3)
        model.bns[-1].bias.fill_(0.5)


def scans(gen, count, beams, dtype=torch.float32):
    """Scaled scans: uniform noise, piecewise-constant rooms, and the edge values 0, 1 and near both."""
    x = torch.rand(count, beams, generator=gen, dtype=torch.float64)
    for b in range(count):
        kind = b % 6
        if kind == 1:  # piecewise constant: walls at a few distances
            cuts = sorted(torch.randint(1, beams, (4,), generator=gen).tolist())
            edges = [0] + cuts + [beams]
            for lo, hi in zip(edges, edges[1:]):
                x[b, lo:hi] = torch.rand(1, generator=gen, dtype=torch.float64).item()
        elif kind == 2:  # mostly no return (1), some near obstacles
            x[b] = torch.where(torch.rand(beams, generator=gen) < 0.7, torch.ones(beams, dtype=torch.float64), x[b] * 0.1)
        elif kind == 3:  # exact edge values and their neighbours
            pool = torch.tensor([0.0, 1.0, 1e-7, 1e-4, 1.0 - 1e-7, 0.9999, 0.5], dtype=torch.float64)
            x[b] = pool[torch.randint(0, len(pool), (beams,), generator=gen)]
        elif kind == 4:  # close to the robot
            x[b] = x[b] * 0.05
    x[0] = 0.0
    x[min(1, count - 1)] = 1.0
    return x.to(dtype)


def write(out, name, model, gen, dtype=torch.float32, count=24, weights_dtype=None, metadata=True, checksum=True):
    model = model.to(dtype)
    state = model.state_dict()
    if weights_dtype is not None:  # store weights in another dtype; the golden uses the rounded values
        state = {k: (v.to(weights_dtype) if v.is_floating_point() else v) for k, v in state.items()}
        model.load_state_dict({k: (v.to(dtype) if v.is_floating_point() else v) for k, v in state.items()})
    x = scans(gen, count, model.beams, dtype)
    with torch.no_grad():
        y = model(x)
    meta = model.metadata(provenance="python/make_goldens.py", config=name) if metadata else None
    save_file(state, os.path.join(out, name + ".safetensors"), meta, checksum=checksum)
    save_file({"inputs": x, "outputs": y}, os.path.join(out, name + ".io.safetensors"))


CRC_LENGTHS = (0, 1, 3, 7, 8, 9, 15, 16, 17, 255, 256, 1000, 4099)


def write_crc_vectors(out):
    """crc32_vectors.safetensors: 4099 random bytes (tensor "data", U8) and, as metadata crc_<n>, zlib's
    CRC-32 of the first n bytes, 8 lowercase hex digits: the oracle for io::crc32."""
    gen = torch.Generator().manual_seed(32)
    data = torch.randint(0, 256, (max(CRC_LENGTHS),), generator=gen, dtype=torch.uint8)
    raw = data.numpy().tobytes()
    meta = {f"crc_{n}": f"{zlib.crc32(raw[:n]):08x}" for n in CRC_LENGTHS}
    save_file({"data": data}, os.path.join(out, "crc32_vectors.safetensors"), meta)


RING_BEAMS = 720  # 360 degrees at 0.5 degrees


def unrolled_ring(model, rings, lead):
    """What the ring network must give: the same weights on one long window of the ring unrolled,
    starting `lead` beams before ring beam 0 (a multiple of 16, so the window is in phase with the
    ring), read off where the window sees at least the receptive field on both sides."""
    n = rings.shape[1]
    width = 126 + 16 * -(-(n + 2 * lead - 126) // 16)  # the authors' shape takes 126 + 16 k beams
    shape = dict(SPECS["authors"], beams=width)
    long_window = AutoEncoder(**shape, skip=model.skip, gamma=model.gamma).to(rings.dtype)
    long_window.load_state_dict(model.state_dict())
    long_window.eval()
    index = (torch.arange(width) - lead) % n
    with torch.no_grad():
        y = long_window(rings[:, index])
    return y[:, lead:lead + n]


def write_ring(out, name, model, gen, count=12):
    """A ring golden: the window model's weights, [count, 720] ring scans, PyTorch's float32 outputs
    (the oracle, as for every golden) and the float64 outputs of the same weights ("exact"). Two
    float64 unrollings with different leads must agree, which checks the 60-beam receptive field."""
    model.eval()
    x = scans(gen, count, RING_BEAMS)
    y = unrolled_ring(model, x, 80)
    exact = copy.deepcopy(model).double()  # the float32 weights, exactly
    e = unrolled_ring(exact, x.double(), 80)
    other = unrolled_ring(exact, x.double(), 160)
    assert torch.allclose(e, other, rtol=0, atol=1e-12), (e - other).abs().max()
    save_file(model.state_dict(), os.path.join(out, name + ".safetensors"),
              model.metadata(provenance="python/make_goldens.py", config=name))
    save_file({"inputs": x, "outputs": y, "exact": e}, os.path.join(out, name + ".io.safetensors"))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    seed = 0
    for shape in ("authors", "paper"):
        for skip in ("none", "add"):
            for gname, g in GAMMAS.items():
                gen = torch.Generator().manual_seed(seed)
                torch.manual_seed(seed)
                seed += 1
                model = make_model(shape, skip=skip, gamma=g)
                calibrate(model, gen, model.beams)
                write(args.out, f"{shape}_{skip}_{gname}", model, gen)
    # Double precision, compared at 1e-10.
    gen = torch.Generator().manual_seed(100)
    torch.manual_seed(100)
    model = make_model("paper", skip="add", gamma=Fraction(2)).double()
    calibrate(model, gen, model.beams)
    write(args.out, "paper_add_g2_f64", model, gen, dtype=torch.float64)
    # Loader variants of one model: no metadata (a bare save_file(state_dict)), full metadata without
    # the crc32 checksum, F64 and F16 weights.
    for name, kw in (("authors_add_g2_nometa", dict(metadata=False)),
                     ("authors_add_g2_nocrc", dict(checksum=False)),
                     ("authors_add_g2_wf64", dict(weights_dtype=torch.float64)),
                     ("authors_add_g2_wf16", dict(weights_dtype=torch.float16))):
        gen = torch.Generator().manual_seed(200)
        torch.manual_seed(200)
        model = make_model("authors", skip="add", gamma=Fraction(2))
        calibrate(model, gen, model.beams)
        write(args.out, name, model, gen, **kw)
    # Rings of 720 beams (ring.hpp) for the window shape's weights.
    for skip in ("none", "add"):
        for gname in ("g1_2", "g2"):
            gen = torch.Generator().manual_seed(seed)
            torch.manual_seed(seed)
            seed += 1
            model = make_model("authors", skip=skip, gamma=GAMMAS[gname])
            calibrate(model, gen, model.beams)
            write_ring(args.out, f"ring_authors_{skip}_{gname}", model, gen)
    write_crc_vectors(args.out)
    print(f"goldens written to {args.out}")


if __name__ == "__main__":
    main()
