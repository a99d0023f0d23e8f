#!/usr/bin/python3
"""TorchScript-traces the reference model with given weights, for the libtorch benchmark.

    /usr/bin/python3 python/trace_model.py WEIGHTS.safetensors OUT.pt [--shape authors|paper]
        [--skip add|none] [--gamma 2]
"""
import argparse
import os
import sys
from fractions import Fraction

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import load_file, make_model  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("weights")
    p.add_argument("out")
    p.add_argument("--shape", default="authors", choices=["authors", "paper"])
    p.add_argument("--skip", default="add", choices=["add", "none"])
    p.add_argument("--gamma", default="2")
    args = p.parse_args()
    tensors, _ = load_file(args.weights)
    model = make_model(args.shape, skip=args.skip, gamma=Fraction(args.gamma))
    model.load_state_dict(tensors)
    model.eval()
    example = torch.rand(1, model.beams)
    with torch.no_grad():
        traced = torch.jit.trace(model, example)
        traced = torch.jit.freeze(traced)
    traced.save(args.out)


if __name__ == "__main__":
    main()
