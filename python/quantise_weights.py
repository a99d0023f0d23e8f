#!/usr/bin/python3
"""Writes an fp16 or int8 weights file (include/hallucinate/layers/weight_storage.hpp) from a float one:
BatchNorm folded in float64, then the folded weights stored as fp16, or as int8 with one scale per
output channel (hallucinate_ref/quantise.py has the format). The result carries the model's metadata,
weight_storage, and the crc32 checksum; load it into Spec::with_weight_storage<Fp16 or Int8>.

    /usr/bin/python3 python/quantise_weights.py weights/default.safetensors --storage int8 -o default_int8.safetensors
"""
import argparse
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import load_file, model_from_metadata, save_file  # noqa: E402
from hallucinate_ref.quantise import STORAGES, quantise, quantised_metadata  # noqa: E402


def load_model(path):
    tensors, meta = load_file(path)
    if "weight_storage" in meta:
        raise SystemExit(f"quantise_weights: {path} is already a {meta['weight_storage']} file; give the float one")
    model = model_from_metadata(meta)
    model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in tensors.items()}, strict=True)
    if "bn_eps" in meta:
        for bn in model.bns:
            bn.eps = float(meta["bn_eps"])
    model.eval()
    return model, meta


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("weights", help="a float weights file (a PyTorch state_dict with the model's metadata)")
    p.add_argument("--storage", choices=STORAGES, required=True)
    p.add_argument("-o", "--out", required=True)
    a = p.parse_args()
    model, meta = load_model(a.weights)
    with torch.no_grad():
        tensors = quantise(model, a.storage)
    save_file(tensors, a.out, quantised_metadata(meta, a.storage))


if __name__ == "__main__":
    main()
