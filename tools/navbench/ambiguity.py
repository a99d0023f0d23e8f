"""How far the navigation benchmark's doorways can be told apart from one scan: a closed all-glass door
(family glass_door, blocked) and an open doorway whose leaf the laser does not see (open_door, free;
no leaf, or a leaf swung into the far room, which the laser meets edge-on) give the same scan, up to
noise and the rare return from glass. Any model that reads one scan must then refuse both or pass
both, with some probability q; this prints, per scan geometry, how many scenarios of each are
ambiguous and the false-block rate any such model must pay to keep collisions within a budget.

    build/tools/navbench/hallucinate-navbench --no-default-models --scenarios DIR      # writes DIR
    /usr/bin/python3 tools/navbench/ambiguity.py DIR [--budget 2] [--weights W [--risk A] [--python BUILD/python]]

A door leaf is a part of the scene's true obstacles no more than 0.05 m thick and at least 0.5 m long
(walls and jambs are 0.1 m thick or more). A leaf counts as seen when at least two beams return from
it (within 0.05 m of where the beam meets it, 0.06 m or more from its ends, where jambs and stiles
stand); glass counts as seen when one beam returns from it.
Two counts: "matched" keeps only the doorways whose width (0.9-1.2 m), robot distance from the wall
(1.5 m or more) and robot offset from the doorway's centre line (0.1 m at most) both families draw,
so that none of these tells them apart either (the goal's offset, which both draw within 0.15-0.2 m,
moves the robot's heading by less than its own 0.08 rad jitter): a bound for any model. "all" keeps
every doorway: the bound for a model that does not learn that a doorway narrower than 0.9 m, or a
robot nearer than 1.5 m, means glass (scenarios.hpp draws them so, no building does).

The bound: with G ambiguous glass doors among B blocked scenarios and O ambiguous open doors among
F free ones, a model refusing a fraction q of them collides with (1 - q) G glass doors and falsely
blocks q O open doors; collisions <= c B need q >= 1 - c B / G, hence false blocks >= q O / F, before
any other family's.
"""
import argparse
import math
import os
import sys

import numpy as np

BEAM_STEP = math.radians(0.5)
GEOMETRIES = (126, 541)


def beam_offsets(beams):
    """Each beam's angle from the robot's heading: the benchmark's scans are centred, 0.5 degree apart."""
    return (np.arange(beams) - 0.5 * (beams - 1)) * BEAM_STEP


def read_scenarios(d):
    rows = []
    with open(os.path.join(d, "scenarios.txt")) as f:
        for line in f:
            if line.startswith("#"):
                continue
            p = line.split()
            rows.append({"index": int(p[0]), "family": p[1], "blocked": p[2] == "1", "held_out": p[3] == "1",
                         "robot": (float(p[5]), float(p[6]), float(p[7]))})
    parts = {}
    with open(os.path.join(d, "footprints.txt")) as f:
        for line in f:
            if line.startswith("#"):
                continue
            p = line.split()
            if p[1] == "polygon":
                parts.setdefault(int(p[0]), []).append(np.array(p[2:], float).reshape(-1, 2))
    return rows, parts


def extent(poly):
    """(length, thickness) of a rectangle's four corners."""
    e = np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1)
    return max(e), min(e)


def without_ends(poly, margin=0.06):
    """The rectangle shortened by `margin` at both ends of its length: a beam that returns from the
    jamb or stile beside a leaf's end is not a return from the leaf."""
    c = poly.mean(axis=0)
    edges = np.roll(poly, -1, axis=0) - poly
    u = edges[np.argmax(np.linalg.norm(edges, axis=1))]
    u = u / np.linalg.norm(u)
    along = (poly - c) @ u
    return poly - np.outer(np.sign(along) * margin, u)


def ray_hits(origin, angles, poly):
    """The distance along each ray to the polygon's boundary (inf where it misses)."""
    ox, oy = origin
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    best = np.full(len(angles), np.inf)
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        e = b - a
        den = d[:, 0] * e[1] - d[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((a[0] - ox) * e[1] - (a[1] - oy) * e[0]) / den
            s = ((a[0] - ox) * d[:, 1] - (a[1] - oy) * d[:, 0]) / den
        ok = (np.abs(den) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        best = np.where(ok & (t < best), t, best)
    return best


def doorway(parts):
    """The dividing wall's face towards the robot (x), the doorway's width and centre (y) and its
    leaves, from the scene's parts: the two jambs are the parts after the four outer walls
    (scenarios.hpp, two_rooms)."""
    jambs = parts[4:6]
    face = float(min(j[:, 0].min() for j in jambs))
    lo = min(jambs[0][:, 1].max(), jambs[1][:, 1].max())
    hi = max(jambs[0][:, 1].min(), jambs[1][:, 1].min())
    leaves = [p for p in parts[6:] if extent(p)[1] <= 0.05 and extent(p)[0] >= 0.5]
    return face, hi - lo, 0.5 * (lo + hi), leaves


def classify(rows, parts, scans, beams, matched):
    """Per candidate scenario: family, index, whether the laser saw what tells it apart. matched: only
    the doorways whose width, distance and offset both families draw."""
    out = []
    offsets = beam_offsets(beams)
    for r in rows:
        if r["family"] not in ("glass_door", "open_door") or r["held_out"]:
            continue
        rx, ry, yaw = r["robot"]
        face, width, centre, leaves = doorway(parts[r["index"]])
        if matched and not (0.9 - 1e-6 <= width <= 1.2 + 1e-6 and face - rx >= 1.5 and abs(ry - centre) <= 0.1):
            continue  # a width, distance or offset only one family draws
        angles = yaw + offsets
        laser = scans[r["index"]]
        seen = 0
        for leaf in leaves:
            hit = ray_hits((rx, ry), angles, without_ends(leaf))
            seen += int(np.sum(np.isfinite(hit) & (np.abs(laser - hit) <= 0.05)))
        told_apart = seen >= (1 if r["family"] == "glass_door" else 2)
        out.append((r["family"], r["index"], told_apart))
    return out


def doorway_beams(row, parts, beams):
    """The beams that cross the wall's face inside the doorway, how far along each the face lies and
    where along the wall (y) each crosses it."""
    rx, ry, yaw = row["robot"]
    face, width, centre, _ = doorway(parts[row["index"]])
    angles = yaw + beam_offsets(beams)
    c = np.cos(angles)
    with np.errstate(divide="ignore"):
        along = np.where(c > 0, (face - rx) / c, np.inf)
    y = ry + np.where(np.isfinite(along), along, 0.0) * np.sin(angles)
    through = np.isfinite(along) & (np.abs(y - centre) < 0.5 * width)
    return through, along, y


def clear_width(fused, through, along, y):
    """The widest run of neighbouring doorway beams whose range passes the wall's face by 0.3 m or
    more, as a width along the wall (one beam's spacing added)."""
    clear = list(through & (fused >= along + 0.3)) + [False]
    best, start = 0.0, None
    for i, c in enumerate(clear):
        if c and start is None:
            start = i
        elif not c and start is not None:
            best = max(best, abs(y[i - 1] - y[start]) + along[start] * BEAM_STEP)
            start = None
    return best


def model_refusals(rows, parts, scans, beams, cls, model_path, risk, python_dir):
    """{(family, told apart): (scenarios, refused)}: a doorway counts as refused when the widest run of
    its beams whose fused range r_a passes the wall's face by 0.3 m is narrower than 0.7 m (twice the
    planner's clearance of 0.35 m from anything occupied: rules.hpp)."""
    sys.path.insert(0, python_dir)
    import hallucinate  # the Python module of a build: BUILD/python

    model = hallucinate.load(model_path)
    h = hallucinate.Hallucinator.centred(model, beams, **({} if risk is None else {"risk": risk}))
    by_index = {r["index"]: r for r in rows}
    counts = {}
    for family, index, told_apart in cls:
        through, along, y = doorway_beams(by_index[index], parts, beams)
        fused = np.asarray(h.process(scans[index].astype(np.float32)))
        refused = clear_width(fused, through, along, y) < 0.7
        n, k = counts.get((family, told_apart), (0, 0))
        counts[(family, told_apart)] = (n + 1, k + int(refused))
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", help="a directory written by hallucinate-navbench --scenarios")
    ap.add_argument("--budget", type=float, default=2.0, help="the collision budget, %% of blocked scenarios")
    ap.add_argument("--weights", help="also: how often this model refuses each kind of doorway (all doorways)")
    ap.add_argument("--risk", type=float, help="its risk level a (default: the file's)")
    ap.add_argument("--python", default="build/python", help="a build's Python module directory (BUILD/python)")
    a = ap.parse_args()
    rows, parts = read_scenarios(a.scenarios)
    seen_rows = [r for r in rows if not r["held_out"]]
    blocked = sum(r["blocked"] for r in seen_rows)
    free = len(seen_rows) - blocked
    print(f"seen styles: {blocked} blocked, {free} free scenarios; collision budget {a.budget:g} %")
    print("| scan | doorways | glass doors | glass seen | ambiguous glass G | open doors | leaf seen | ambiguous open O "
          "| refuse at least q | false blocks at least |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    refusals = {}
    for beams in GEOMETRIES:
        path = os.path.join(a.scenarios, f"scans{beams}_x.npy")
        if not os.path.exists(path):
            continue
        scans = np.load(path)
        for matched in (True, False):
            cls = classify(rows, parts, scans, beams, matched)
            glass = [c for c in cls if c[0] == "glass_door"]
            opened = [c for c in cls if c[0] == "open_door"]
            G = sum(not c[2] for c in glass)
            O = sum(not c[2] for c in opened)
            q = max(0.0, 1.0 - a.budget / 100.0 * blocked / G) if G else 0.0
            fb = 100.0 * q * O / free
            print(f"| {beams} beams | {'matched' if matched else 'all'} | {len(glass)} | {len(glass) - G} | {G} "
                  f"| {len(opened)} | {len(opened) - O} | {O} | {q:.2f} | {fb:.1f} % |")
            if a.weights and not matched:
                refusals[beams] = model_refusals(rows, parts, scans, beams, cls, a.weights, a.risk, a.python)
    if refusals:
        print(f"\n{a.weights}{'' if a.risk is None else f' at a = {a.risk:g}'}: doorways refused (the widest run of "
              "beams whose r_a passes the wall by 0.3 m is narrower than 0.7 m), all doorways")
        print("| scan | glass, seen | glass, unseen | open, leaf unseen | open, leaf seen |")
        print("| --- | ---: | ---: | ---: | ---: |")
        for beams, c in refusals.items():
            cell = lambda key: "%d of %d" % (c.get(key, (0, 0))[1], c.get(key, (0, 0))[0])  # noqa: E731
            print(f"| {beams} beams | {cell(('glass_door', True))} | {cell(('glass_door', False))} "
                  f"| {cell(('open_door', False))} | {cell(('open_door', True))} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
