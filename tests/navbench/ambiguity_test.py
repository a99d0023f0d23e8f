"""tools/navbench/ambiguity.py on hand-made doorways whose answers follow from their geometry: a leaf
that faces the robot and returns its beams is seen, the same leaf behind a scan that passes it is
not, returns from where a jamb or stile stands at a leaf's ends are not returns from the leaf, and the bound is the
arithmetic of the module's docstring on the counts."""
import io
import math
import os
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "../../tools/navbench"))
import ambiguity as am  # noqa: E402


def box(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


# Two rooms: the dividing wall's face at x = 3, the doorway y in [-0.5, 0.5] (1 m wide).
WALLS = [box(-1, -3.1, 6, -3), box(6, -3, 6.1, 3), box(-1, 3, 6, 3.1), box(-1.1, -3, -1, 3)]
JAMBS = [box(3, -3, 3.15, -0.5), box(3, 0.5, 3.15, 3)]
LEAF_FACING = box(2.0, -0.4, 2.04, 0.4)     # 0.04 m thick, 0.8 m long, across the view 1 m before the wall


def write(d, scenes, beams=126):
    """scenes: (family, parts, laser ranges); the robot at the origin looking along +x."""
    with open(os.path.join(d, "scenarios.txt"), "w") as f:
        f.write("# index family blocked held_out seed robot_x robot_y robot_yaw goal_x goal_y a b\n")
        for i, (family, _, _) in enumerate(scenes):
            blocked = int(family == "glass_door")
            f.write(f"{i} {family} {blocked} 0 1 0.0 0.0 0.0 5.0 0.0 0 0\n")
    with open(os.path.join(d, "footprints.txt"), "w") as f:
        f.write("# index polygon x1 y1 ...\n")
        for i, (_, parts, _) in enumerate(scenes):
            for p in parts:
                f.write(f"{i} polygon " + " ".join(f"{x} {y}" for x, y in p) + "\n")
    np.save(os.path.join(d, f"scans{beams}_x.npy"), np.array([s[2] for s in scenes], np.float32))


def angles(beams=126):
    return am.beam_offsets(beams)


def returns_from(poly, far=5.0):
    """What a noiseless laser at the origin reads with poly in front of a wall `far` ahead."""
    hit = am.ray_hits((0.0, 0.0), angles(), np.array(poly, float))
    return np.where(np.isfinite(hit), hit, far / np.cos(angles()))


class Ambiguity(unittest.TestCase):
    def classify(self, scenes):
        with tempfile.TemporaryDirectory() as d:
            write(d, scenes)
            rows, parts = am.read_scenarios(d)
            return am.classify(rows, parts, np.load(os.path.join(d, "scans126_x.npy")), 126, matched=True)

    def test_doorway_is_read_from_the_jambs(self):
        face, width, centre, leaves = am.doorway([np.array(p, float) for p in WALLS + JAMBS + [LEAF_FACING]])
        self.assertAlmostEqual(face, 3.0)
        self.assertAlmostEqual(width, 1.0)
        self.assertAlmostEqual(centre, 0.0)
        self.assertEqual(len(leaves), 1)

    def test_a_leaf_that_returns_beams_is_seen_and_one_the_scan_passes_is_not(self):
        seen = returns_from(LEAF_FACING)
        passed = 5.0 / np.cos(angles())
        cls = self.classify([("open_door", WALLS + JAMBS + [LEAF_FACING], seen),
                             ("open_door", WALLS + JAMBS + [LEAF_FACING], passed),
                             ("open_door", WALLS + JAMBS, passed)])
        self.assertEqual([c[2] for c in cls], [True, False, False])

    def test_returns_at_a_leafs_ends_are_not_the_leaf(self):
        # Beams that meet the leaf only within 0.06 m of its ends (where a jamb or a stile stands)
        # return there; the rest pass. Counted on the whole leaf they would make it seen.
        leaf = np.array(LEAF_FACING, float)
        whole = am.ray_hits((0.0, 0.0), angles(), leaf)
        inner = am.ray_hits((0.0, 0.0), angles(), am.without_ends(leaf))
        ends = np.isfinite(whole) & ~np.isfinite(inner)
        self.assertGreaterEqual(int(ends.sum()), 2)
        laser = np.where(ends, whole, 5.0 / np.cos(angles()))
        cls = self.classify([("open_door", WALLS + JAMBS + [LEAF_FACING], laser)])
        self.assertEqual([c[2] for c in cls], [False])

    def test_glass_is_seen_from_one_return(self):
        glass = box(3.0, -0.46, 3.02, 0.46)
        laser = 5.0 / np.cos(angles())
        unseen = laser.copy()
        laser[63] = 3.0 / math.cos(angles()[63])
        cls = self.classify([("glass_door", WALLS + JAMBS + [glass], laser),
                             ("glass_door", WALLS + JAMBS + [glass], unseen)])
        self.assertEqual([c[2] for c in cls], [True, False])

    def test_the_clear_width_is_the_widest_run_of_beams_past_the_wall(self):
        # The 1 m doorway 3 m ahead: beams past it leave it clear; ranges at the wall close it, and a
        # closed beam in its middle halves the widest run.
        row = {"index": 0, "robot": (0.0, 0.0, 0.0)}
        parts = {0: [np.array(p, float) for p in WALLS + JAMBS]}
        through, along, y = am.doorway_beams(row, parts, 126)
        far = np.where(through, along + 2.0, 1.0)
        self.assertAlmostEqual(am.clear_width(far, through, along, y), 1.0, delta=0.03)
        self.assertEqual(am.clear_width(np.where(through, along, 1.0), through, along, y), 0.0)
        middle = far.copy()
        middle[int(np.flatnonzero(through).mean())] = 1.0
        self.assertAlmostEqual(am.clear_width(middle, through, along, y), 0.5, delta=0.03)

    def test_the_bound_is_the_docstrings_arithmetic(self):
        # 2 blocked (both unseen glass doors), 3 free (unseen open doors), budget 2 %: q >= 1 - 0.02 * 2 / 2
        # = 0.98, false blocks >= 0.98 * 3 / 3 = 98 %.
        glass = box(3.0, -0.46, 3.02, 0.46)
        far = 5.0 / np.cos(angles())
        scenes = [("glass_door", WALLS + JAMBS + [glass], far)] * 2 + [("open_door", WALLS + JAMBS, far)] * 3
        with tempfile.TemporaryDirectory() as d:
            write(d, scenes)
            out = io.StringIO()
            sys.argv = ["ambiguity.py", d, "--budget", "2"]
            with redirect_stdout(out):
                am.main()
        line = [l for l in out.getvalue().splitlines() if l.startswith("| 126 beams | matched")][0]
        cells = [c.strip() for c in line.strip("|").split("|")]
        self.assertEqual(cells[2:8], ["2", "0", "2", "3", "0", "3"])
        self.assertEqual(cells[8], "0.98")
        self.assertEqual(cells[9], "98.0 %")


if __name__ == "__main__":
    unittest.main()
