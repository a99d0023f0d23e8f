#!/usr/bin/env python3
"""Real geometry as a test (docs/navigation.md): laser scans and the paper's ground truth cast
through two real 3D laser scans of one furnished office (../shared/data/real-3d), and every model
on them beside the raw laser.

From each levelled point cloud (z = height above the floor): a 0.05 m grid; a cell stops the 2D
laser when it holds points within 0.07 m of the laser height (0.21 m), or points both between 0.04 m
and the laser height and between it and 0.6 m (a wall or a leg between two scan lines), and stops the ground truth
when it holds points in the robot's height band [0.05 m, 1.5 m] (the paper's eq. 1). Robot poses are
drawn on floor the scanner saw, 0.9-3 m from it and 0.35 m clear of obstacles; each casts 126 beams
at 0.5 degree from its pose. The scanner saw one viewpoint from 1.27 m up: a beam counts only if every
cell it crosses before the truth's hit was observed (a point within 0.15 m) and every cell before the
laser's hit was observed down at the laser's height (the floor, or a surface that stops the laser,
within 0.15 m), so the space under and behind desks, where the scanner saw only the top, is left out. The scanner's own platform
(points within 0.75 m of its axis and above 0.3 m) is dropped. Beams that reach 8 m without a hit read
"no return" (the scans are too sparse beyond).

The scans are written to npy, run through the CLI (`hallucinate --mode fused`, the library's
default fusion), and scored on the counted beams: RMSLE on scaled ranges, near miss and near phantom
as the navigation benchmark defines them.

    /usr/bin/python3 tools/navbench/real_geometry.py --cli build/tools/cli/hallucinate \
        [--weights NAME=FILE ...] [--risk A,B,...] [--far D:B,...] [--real-3d ../shared/data/real-3d]
        [--poses 200]

--risk A,B,...: every model at each risk level a (`hallucinate --risk A`, through the file's risk
calibration), one row each; without it, at the file's default level. --far D:B,...: the same with
each far level (`hallucinate --far D:B`: beyond D metres the level B; off: none), every pair with
--risk. A point model takes neither: the CLI's refusal is printed as one line.
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

CELL = 0.05
LASER_HEIGHT, LASER_BAND = 0.21, 0.07
EPS, ROBOT_HEIGHT, ROBOT_RADIUS = 0.05, 1.5, 0.3
BEAMS, INCREMENT = 126, np.deg2rad(0.5)
REACH, STEP = 8.0, 0.02
MAX_RANGE = 30.0
SEEN_RADIUS = 0.15


def grids(points):
    """Per-cell flags of one levelled cloud: laser-opaque, truth-opaque, observed; and the origin cell."""
    r = np.hypot(points[:, 0], points[:, 1])
    keep = ~((r < 0.75) & (points[:, 2] > 0.3)) & (r < REACH + 1.0)
    p = points[keep]
    lo = np.floor(p[:, :2].min(0) / CELL).astype(int) - 4
    ij = np.floor(p[:, :2] / CELL).astype(int) - lo
    shape = tuple(ij.max(0) + 5)
    z = p[:, 2]

    def mark(mask):
        g = np.zeros(shape, bool)
        g[ij[mask, 0], ij[mask, 1]] = True
        return g

    # The scan lines are sparse: a wall or a leg may have no point within the band itself, but it has
    # points on both sides of the laser's height in one cell.
    laser = mark(np.abs(z - LASER_HEIGHT) <= LASER_BAND) | (
        mark((z >= 0.04) & (z <= LASER_HEIGHT)) & mark((z >= LASER_HEIGHT) & (z <= 0.6)))
    truth = mark((z >= EPS) & (z <= ROBOT_HEIGHT))
    floor = mark(z < 0.04)
    k = int(round(SEEN_RADIUS / CELL))

    def dilate(g):
        out = np.zeros_like(g)
        for di in range(-k, k + 1):
            for dj in range(-k, k + 1):
                if di * di + dj * dj <= k * k:
                    out |= np.roll(np.roll(g, di, 0), dj, 1)
        return out

    # Seen at all (a point near), and seen down at the laser's height: the floor or a surface the laser
    # stops at. Under a desk the scanner saw only the top: there the laser's range is unknown.
    observed = dilate(mark(np.ones(len(z), bool)))
    observed_low = dilate(floor | laser)
    return laser, truth, floor, (observed, observed_low), lo


def clear_of(truth, i, j, radius):
    k = int(np.ceil(radius / CELL))
    sub = truth[max(i - k, 0):i + k + 1, max(j - k, 0):j + k + 1]
    return not sub.any()


def cast(laser, truth, observed, lo, pose):
    """x, y, counted for one pose: marching each beam in STEP metres."""
    px, py, yaw = pose
    t = np.arange(STEP, REACH, STEP)
    angles = yaw + (np.arange(BEAMS) - 0.5 * (BEAMS - 1)) * INCREMENT
    xs = px + np.cos(angles)[:, None] * t[None, :]
    ys = py + np.sin(angles)[:, None] * t[None, :]
    i = np.floor(xs / CELL).astype(int) - lo[0]
    j = np.floor(ys / CELL).astype(int) - lo[1]
    inside = (i >= 0) & (j >= 0) & (i < laser.shape[0]) & (j < laser.shape[1])
    i, j = np.clip(i, 0, laser.shape[0] - 1), np.clip(j, 0, laser.shape[1] - 1)
    hit_l = laser[i, j] & inside
    hit_t = truth[i, j] & inside
    seen, seen_low = observed[0][i, j] & inside, observed[1][i, j] & inside
    n = len(t)

    def first(h):
        return np.where(h.any(1), h.argmax(1), n)

    fl, ft = first(hit_l), first(hit_t)
    x = np.where(fl < n, t[np.minimum(fl, n - 1)], np.inf)
    y_true = np.where(ft < n, t[np.minimum(ft, n - 1)], MAX_RANGE)
    y = np.where(np.isfinite(x), np.minimum(x, y_true), y_true)
    # The truth's range needs the cells before its hit seen; the laser's, the cells before its own hit
    # seen down at its height.
    steps = np.arange(n)[None, :]
    counted = np.all(seen | (steps >= ft[:, None]), axis=1) & np.all(seen_low | (steps >= fl[:, None]), axis=1)
    return np.round(x, 2).astype(np.float32), np.round(y, 2).astype(np.float32), counted


def scans_of(points, poses, rng):
    laser, truth, floor, observed, lo = grids(points)
    xs, ys, ms = [], [], []
    tries = 0
    while len(xs) < poses and tries < 100000:
        tries += 1
        r, a = rng.uniform(0.9, 3.0), rng.uniform(-np.pi, np.pi)
        px, py = r * np.cos(a), r * np.sin(a)
        i, j = int(np.floor(px / CELL)) - lo[0], int(np.floor(py / CELL)) - lo[1]
        if not floor[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2].any() or not clear_of(truth, i, j, ROBOT_RADIUS + CELL):
            continue
        x, y, m = cast(laser, truth, observed, lo, (px, py, rng.uniform(-np.pi, np.pi)))
        if m.mean() < 0.5:
            continue  # a pose looking mostly into what the scanner never saw
        xs.append(x), ys.append(y), ms.append(m)
    return np.array(xs), np.array(ys), np.array(ms)


def score(x, y, out, counted):
    def eff(v):
        return np.where(np.isfinite(v), np.minimum(v, MAX_RANGE), MAX_RANGE)

    x, y, o = eff(x), eff(y), eff(out)
    c = counted
    e = np.log1p(o / MAX_RANGE) - np.log1p(y / MAX_RANGE)
    rmsle = float(np.sqrt(np.mean(e[c] ** 2)))
    hidden = c & (y < 1.5) & (x - y > 0.2)
    right = c & (y < 3.0) & (x - y <= 0.05)
    miss = float(np.mean((o - y)[hidden] > 0.2)) if hidden.any() else float("nan")
    phantom = float(np.mean((x - o)[right] > 0.3)) if right.any() else float("nan")
    return rmsle, miss, phantom, int(hidden.sum()), int(right.sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", required=True, help="the hallucinate program")
    ap.add_argument("--weights", action="append", default=[], help="NAME=FILE (default: the shipped model)")
    ap.add_argument("--real-3d", default=os.path.join(os.path.dirname(__file__), "../../../shared/data/real-3d"))
    ap.add_argument("--poses", type=int, default=200)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--risk", default="", help="A,B,...: each model at these risk levels (default: its own)")
    ap.add_argument("--far", default="", help="D:B,...: each model with these far levels (hallucinate --far; "
                                              "off: none); with --risk, every pair")
    a = ap.parse_args()
    try:
        levels = [float(v) for v in a.risk.split(",")] if a.risk else []
    except ValueError:
        ap.error(f"--risk: not a list of numbers: {a.risk}")
    if not all(0 < v < 1 for v in levels):
        ap.error(f"--risk: every level must lie in (0, 1): {a.risk}")
    fars = [v for v in a.far.split(",")] if a.far else []  # the CLI checks each: its line if bad
    files = [os.path.join(a.real_3d, f"pcl_room_scan{k}_leveled_xyz.npy") for k in (1, 2)]
    if not all(os.path.exists(f) for f in files):
        print(f"real_geometry: no real 3D scans in {a.real_3d}; skipped")
        return 0
    models = [w.split("=", 1) for w in a.weights] or [["shipped model", ""]]
    print("| scan | beams counted | row | RMSLE | near miss (hidden beams) | near phantom (right beams) |")
    print("| --- | ---: | --- | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory() as tmp:
        for k, f in enumerate(files, 1):
            rng = np.random.default_rng(a.seed + k)
            x, y, m = scans_of(np.load(f), a.poses, rng)
            xin = os.path.join(tmp, "x.npy")
            np.save(xin, x)
            rows = [("raw laser", x)]
            for name, w in models:
                for level, far in [(lv, fr) for lv in levels or [None] for fr in fars or [None]]:
                    out = os.path.join(tmp, "out.npy")
                    cmd = [a.cli, "--mode", "fused", xin, "-o", out] + (["--weights", w] if w else [])
                    cmd += ["--risk", f"{level:g}"] if level is not None else []
                    cmd += ["--far", far] if far is not None else []
                    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                    if p.returncode != 0:  # e.g. --risk on a point model: the CLI's own line
                        lines = p.stderr.strip().splitlines()
                        sys.exit(f"real_geometry: {name}: {lines[-1] if lines else f'exit {p.returncode}'}")
                    label = name + (f" a={level:g}" if level is not None else "") + (f" far={far}" if far else "")
                    rows.append((label, np.load(out)))
            for name, o in rows:
                r, miss, ph, nh, nr = score(x, y, o, m)
                print(f"| {k} | {int(m.sum())} of {m.size} | {name} | {r:.4f} | {miss:.2f} ({nh}) | {ph:.2f} ({nr}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
