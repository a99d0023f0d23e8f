#!/usr/bin/python3
"""Writes the goldens of the smaller weights (include/hallucinate/layers/weight_storage.hpp): the
paper's configuration (weights/paper_config0.safetensors, DefaultSpec) and the shipped model
(weights/default.safetensors, DeepMixtureSpec) quantised by hallucinate_ref/quantise.py to fp16 and
int8 (and the float file beside them, NAME_float.safetensors), and for each an io file: the inputs [B, N] (make_goldens.scans, rounded to float32 as the C++
reads them) and PyTorch's float64 outputs of the dequantised model, the model whose weights are the
stored numbers (q * scale for int8):

    point head: outputs [B, N]; mixture head: location_k, scale_k, weight_k [B, N] (k < K)

    /usr/bin/python3 python/make_quant_goldens.py --out build/golden
"""
import argparse
import os
import shutil
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import heads, save_file  # noqa: E402
from hallucinate_ref.quantise import STORAGES, dequantised_raw, quantise, quantised_metadata  # noqa: E402
from make_goldens import scans  # noqa: E402
from quantise_weights import load_model  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = {"paper_config0": "weights/paper_config0.safetensors", "default": "weights/default.safetensors"}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    gen = torch.Generator().manual_seed(18)
    for name, path in MODELS.items():
        model, meta = load_model(os.path.join(ROOT, path))
        shutil.copyfile(os.path.join(ROOT, path), os.path.join(a.out, f"{name}_float.safetensors"))
        x = scans(gen, 48, model.beams).float().double()
        for storage in STORAGES:
            with torch.no_grad():
                tensors = quantise(model, storage)
                raw = dequantised_raw(model, tensors, storage, x)
            config = f"quant_{name}_{storage}"
            save_file(tensors, os.path.join(a.out, config + ".safetensors"), quantised_metadata(meta, storage))
            io = {"inputs": x}
            if model.head == "point":
                io["outputs"] = heads.gamma_power(torch.clamp(torch.relu(raw), max=1.0), model.gamma).squeeze(1)
            else:
                b = heads.decode(raw, model.head, model.gamma, model.components)
                for k in range(b.components):
                    io[f"location_{k}"] = b.location[:, k]
                    io[f"scale_{k}"] = b.scale[:, k]
                    io[f"weight_{k}"] = b.weight[:, k]
            save_file(io, os.path.join(a.out, config + ".io.safetensors"))
    print("quantised goldens written to", a.out)


if __name__ == "__main__":
    main()
