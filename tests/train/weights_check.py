#!/usr/bin/python3
"""A shipped weights file loads into the PyTorch reference its metadata describes (strict; any head)
and PyTorch's test RMSLE on a synthetic set (of the median, for a belief) agrees with
hallucinate-eval's (the C++ loader and network) to 1e-5."""
import os
import subprocess
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
from hallucinate_ref import load_file, model_from_metadata  # noqa: E402
from train import evaluate, preprocess  # noqa: E402

weights, evaluator, work = sys.argv[1:4]
tensors, meta = load_file(weights)
model = model_from_metadata(meta)
model.load_state_dict(tensors, strict=True)
os.makedirs(work, exist_ok=True)
rng = np.random.default_rng(1)
x = rng.uniform(0.3, 12.0, (200, 126)).astype(np.float32)
x[rng.random(x.shape) < 0.1] = np.inf
y = (np.nan_to_num(x, posinf=30.0) * rng.uniform(0.4, 1.0, x.shape)).astype(np.float32)
np.save(os.path.join(work, "w_x.npy"), x)
np.save(os.path.join(work, "w_y.npy"), y)
xs, ys = preprocess(x, y)
torch_rmsle = evaluate(model, torch.from_numpy(xs).float(), torch.from_numpy(ys).float())
out = subprocess.run([evaluator, "--weights", weights, "--x", os.path.join(work, "w_x.npy"), "--y", os.path.join(work, "w_y.npy")],
                     capture_output=True, text=True, check=True).stdout.split()
cpp = float(out[out.index("rmsle") + 1])
print(f"PyTorch {torch_rmsle:.7f} hallucinate-eval {cpp:.7f}")
sys.exit(0 if abs(cpp - torch_rmsle) <= 1e-5 * torch_rmsle else 1)
