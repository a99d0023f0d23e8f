#!/usr/bin/python3
"""The README's demo figures from Python, as a notebook would make them: the simulator's demo scenes,
the shipped model through the front end (configured as the CLI configures itself), a range-vs-beam
plot per scene (laser green, hallucinated red, truth blue dashed) and tools/train/hidden_gap.py's
line per scene (how much of the hidden obstacles' gap the output closes).

    PYTHONPATH=build/test/python /usr/bin/python3 examples/python_figures.py [OUT_DIR] [WEIGHTS]
"""
import os
import runpy
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hallucinate
from hallucinate import sim
from hallucinate.weights import default_weights

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
hidden_gap = runpy.run_path(os.path.join(root, "tools", "train", "hidden_gap.py"))["main"]

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "out", "python-figures")
model = hallucinate.load(sys.argv[2] if len(sys.argv) > 2 else default_weights())
os.makedirs(out, exist_ok=True)
for name, scene in sim.demos().items():
    h = hallucinate.Hallucinator.centred(model, scene.x.shape[1], sanitising="authors_training")
    fused = h.process(scene.x)
    paths = {k: os.path.join(out, f"{name}_{k}.txt") for k in ("x", "y", "hallucinated")}
    for k, a in (("x", scene.x), ("y", scene.y), ("hallucinated", fused)):  # shortest floats, as the CLI
        with open(paths[k], "w") as f:
            f.writelines(" ".join(np.format_float_positional(v, unique=True, trim="-") for v in row) + "\n"
                         for row in a)
    print(f"{name}: ", end="")
    hidden_gap(paths["x"], paths["y"], paths["hallucinated"])
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(scene.x[0], "g", label="laser")
    ax.plot(fused[0], "r", label="hallucinated")
    ax.plot(scene.y[0], "b--", label="truth")
    ax.set(xlabel="beam", ylabel="range [m]", title=name)
    ax.legend()
    fig.savefig(os.path.join(out, name + ".png"), dpi=80, bbox_inches="tight")
    plt.close(fig)
