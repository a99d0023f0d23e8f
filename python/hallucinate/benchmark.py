"""python3 -m hallucinate.benchmark [--weights W] [--rounds R]: the Python call's cost over C++.

For one scan and for a batch of 32, the time of `model.hallucinate(x, out=out)` called from Python
against the same loop run from C++ in the same process (Model._time_cpp), both on one thread,
interleaved round by round. Prints the best round of each (load from other processes only ever adds
time, so the minimum is the stable figure on a shared machine) and their ratio.
"""
import argparse
import sys
import time

import numpy as np

from . import load
from .weights import default_weights


def python_seconds(model, x, out, repeats):
    call = model.hallucinate
    start = time.perf_counter()
    for _ in range(repeats):
        call(x, out)
    return (time.perf_counter() - start) / repeats


def measure(model, batch, rounds, budget=0.02):
    """The best of `rounds` (Python, C++) seconds per call, each round about `budget` seconds."""
    rng = np.random.default_rng(0)
    x = rng.uniform(0.2, 20.0, size=(batch, model.beams)).astype(np.float32)
    out = np.empty_like(x)
    one = model._time_cpp(x, 3)
    repeats = max(1, int(budget / max(one, 1e-7)))
    py, cpp = [], []
    for _ in range(rounds):
        py.append(python_seconds(model, x, out, repeats))
        cpp.append(model._time_cpp(x, repeats))
    return min(py), min(cpp)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m hallucinate.benchmark", description=__doc__.split("\n\n")[0])
    p.add_argument("--weights", default=None)
    p.add_argument("--rounds", type=int, default=15)
    p.add_argument("--max-ratio", type=float, help="exit 1 if a batch of 32 takes more than this times C++")
    a = p.parse_args(argv)
    model = load(a.weights or default_weights())
    print(f"{model.spec}; best of {a.rounds} interleaved rounds, one thread")
    print(f"{'batch':>5}  {'Python us/call':>14}  {'C++ us/call':>11}  {'Python/C++':>10}  {'overhead us':>11}")
    ratio = {}
    for batch in (1, 32):
        py, cpp = measure(model, batch, a.rounds)
        ratio[batch] = py / cpp
        print(f"{batch:>5}  {py * 1e6:>14.1f}  {cpp * 1e6:>11.1f}  {py / cpp:>10.3f}  {(py - cpp) * 1e6:>11.2f}")
    if a.max_ratio is not None and ratio[32] > a.max_ratio:
        print(f"hallucinate.benchmark: a batch of 32 takes {ratio[32]:.3f}x C++, over {a.max_ratio}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
