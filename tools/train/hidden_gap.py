#!/usr/bin/python3
"""How much of a scene's hidden obstacles a model's output shows: over the beams whose ground truth is
more than 1 m nearer than the laser (table tops, glass), the median laser, truth and output ranges
and the median fraction of the laser-to-truth gap the output closes (0: the laser, 1: the truth).

    hidden_gap.py LASER_x.txt TRUTH_y.txt OUTPUT.txt     (authors' text format, one scan per line)
"""
import sys

import numpy as np


def main(laser, truth, output):
    x, y, h = (np.atleast_2d(np.loadtxt(p)) for p in (laser, truth, output))
    x = np.where(np.isfinite(x), x, 30.0)  # no return: the sanitiser's max range
    hidden = y < x - 1.0
    closed = (x[hidden] - h[hidden]) / (x[hidden] - y[hidden])
    print(f"hidden beams {hidden.sum()}: laser {np.median(x[hidden]):.2f} m, truth {np.median(y[hidden]):.2f} m, "
          f"output {np.median(h[hidden]):.2f} m (medians); gap closed {np.median(closed):.2f}")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
