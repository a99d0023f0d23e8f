"""The simulator's scans as numpy arrays: runs `hallucinate-sim` (tools/sim/) into a temporary folder.

    splits = hallucinate.sim.generate("tools/sim/recipes/default.recipe", splits=["test"])
    x, y = splits["test"].x, splits["test"].y       # float32 [count, N]: laser and ground truth [m]
    scenes = hallucinate.sim.demos()                 # {name: Split} of the README's demo scenes

The program is $HALLUCINATE_SIM, else `hallucinate-sim` on PATH; OSError if neither exists,
ValueError with the program's message if it rejects the recipe.
"""
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from typing import Dict, Iterable, Optional

import numpy as np

from .scans import read_text

__all__ = ["Split", "generate", "demos", "simulator"]


@dataclass
class Split:
    x: np.ndarray                      # float32 [count, N]: what the laser measured [m]
    y: np.ndarray                      # float32 [count, N]: the true robot-to-obstacle distance [m]
    pose: Optional[np.ndarray] = None  # the robot's pose per scan (generate only; docs/dataset.md)
    scene: Optional[np.ndarray] = None  # the scene index per scan (generate only)


def simulator() -> str:
    path = os.environ.get("HALLUCINATE_SIM") or shutil.which("hallucinate-sim")
    if not path or not os.path.exists(path):
        raise FileNotFoundError("hallucinate-sim not found: set HALLUCINATE_SIM or put it on PATH")
    return path


def _run(args):
    p = subprocess.run([simulator(), *args], capture_output=True, text=True)
    if p.returncode != 0:
        lines = [l for l in p.stderr.splitlines() if l.strip()]
        raise ValueError(lines[-1] if lines else f"hallucinate-sim exited with {p.returncode}")


def generate(recipe: str, splits: Iterable[str] = (), beams: Optional[int] = None,
             seed: Optional[int] = None) -> Dict[str, Split]:
    """{split name: Split} for the recipe's splits (all of them, or those named)."""
    with tempfile.TemporaryDirectory() as d:
        args = ["generate", "--recipe", str(recipe), "--out", d, "--quiet"]
        args += [a for s in splits for a in ("--split", s)]
        if beams is not None:
            args += ["--beams", str(beams)]
        if seed is not None:
            args += ["--seed", str(seed)]
        _run(args)
        out = {}
        for f in sorted(os.listdir(d)):
            if f.endswith("_x.npy"):
                name = f[:-len("_x.npy")]
                extra = {k: np.load(os.path.join(d, f"{name}_{k}.npy")) for k in ("pose", "scene")
                         if os.path.exists(os.path.join(d, f"{name}_{k}.npy"))}
                out[name] = Split(np.load(os.path.join(d, f)), np.load(os.path.join(d, f"{name}_y.npy")), **extra)
        return out


def demos(names: Iterable[str] = (), beams: Optional[int] = None, seed: Optional[int] = None) -> Dict[str, Split]:
    """{scene name: Split} of the simulator's demo scenes (one scan each), as scripts/demo.sh draws them."""
    with tempfile.TemporaryDirectory() as d:
        args = ["demos", "--out", d] + [a for n in names for a in ("--name", n)]
        if beams is not None:
            args += ["--beams", str(beams)]
        if seed is not None:
            args += ["--seed", str(seed)]
        _run(args)
        return {f[:-6]: Split(read_text(os.path.join(d, f)), read_text(os.path.join(d, f[:-6] + "_y.txt")))
                for f in sorted(os.listdir(d)) if f.endswith("_x.txt")}
