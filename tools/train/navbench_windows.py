#!/usr/bin/python3
"""Training pairs from navigation-benchmark-like scenes: the seen-style (or, with --train-styles varied,
varied-style) scenarios that `hallucinate-navbench --scenarios DIR --scenarios-only --seed S` wrote (a
seed other than the benchmark's 2026, so no benchmark scene is trained on), as 126-beam windows: the
126-beam scan itself and seven windows cut from the 541-beam scan. Held-out styles are dropped: they
stay unseen.

    /usr/bin/python3 tools/train/navbench_windows.py SCENARIOS_DIR OUT_DIR   # OUT_DIR/train_{x,y}.npy
"""
import os
import sys

import numpy as np

WINDOW, STEP = 126, 69  # seven windows over 541 beams


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    src, out = sys.argv[1:]
    rows = [line.split() for line in open(os.path.join(src, "scenarios.txt")) if not line.startswith("#")]
    seen = np.array([int(r[3]) == 0 for r in rows])
    xs, ys = [], []
    for beams in (126, 541):
        x = np.load(os.path.join(src, f"scans{beams}_x.npy"))[seen]
        y = np.load(os.path.join(src, f"scans{beams}_y.npy"))[seen]
        for start in range(0, beams - WINDOW + 1, STEP if beams > WINDOW else WINDOW):
            xs.append(x[:, start:start + WINDOW])
            ys.append(y[:, start:start + WINDOW])
    os.makedirs(out, exist_ok=True)
    np.save(os.path.join(out, "train_x.npy"), np.concatenate(xs).astype(np.float32))
    np.save(os.path.join(out, "train_y.npy"), np.concatenate(ys).astype(np.float32))
    print(f"navbench_windows: {int(seen.sum())} not-held-out scenarios -> {sum(len(a) for a in xs)} pairs in {out}")


if __name__ == "__main__":
    main()
