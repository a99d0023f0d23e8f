"""tools/navbench/real_geometry.py on a synthetic cloud whose answers follow from its geometry: a wall
4 m ahead seen from top to bottom, a table top 2 m ahead whose legs stand outside the beams, and a
region the scanner never saw down to the floor."""
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "../../tools/navbench"))
import real_geometry as rg  # noqa: E402


def surface(xs, ys, zs):
    g = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1).reshape(-1, 3)
    return g.astype(np.float32)


class RealGeometry(unittest.TestCase):
    def setUp(self):
        step = 0.02
        floor = surface(np.arange(-1.0, 4.0, step), np.arange(-2.0, 2.0, step), [0.0])
        wall = surface([4.0], np.arange(-2.0, 2.0, step), np.arange(0.05, 2.0, 0.3))  # no line in the laser band
        top = surface(np.arange(2.0, 2.8, step), np.arange(0.2, 1.2, step), [0.72])  # a table top, legs elsewhere
        self.cloud = np.concatenate([floor, wall, top])
        self.pose = (1.0, 0.7, 0.0)  # looking along +x, under the top

    def test_wall_and_table(self):
        laser, truth, floor, observed, lo = rg.grids(self.cloud)
        x, y, counted = rg.cast(laser, truth, observed, lo, self.pose)
        mid = rg.BEAMS // 2
        # Straight ahead: the laser reaches the wall 3 m away (between its scan lines), the truth stops
        # at the table's edge 1 m away; the floor under the top was seen, so the beam counts.
        self.assertAlmostEqual(float(x[mid]), 3.0, delta=0.06)
        self.assertAlmostEqual(float(y[mid]), 1.0, delta=0.06)
        self.assertTrue(counted[mid])

    def test_unseen_floor_is_left_out(self):
        # Remove the floor beyond x = 2.5 under the table: the laser's path there was never seen low.
        keep = ~((self.cloud[:, 2] < 0.04) & (self.cloud[:, 0] > 2.5) & (self.cloud[:, 1] > 0.1) & (self.cloud[:, 1] < 1.3))
        laser, truth, floor, observed, lo = rg.grids(self.cloud[keep])
        x, y, counted = rg.cast(laser, truth, observed, lo, self.pose)
        self.assertFalse(counted[rg.BEAMS // 2])

    def test_score_counts_only_counted_beams(self):
        x = np.array([[3.0, 5.0]], np.float32)
        y = np.array([[1.0, 5.0]], np.float32)
        out = np.array([[1.0, 4.0]], np.float32)  # hits the hidden one, invents 1 m on the other
        r, miss, phantom, hidden, right = rg.score(x, y, out, np.array([[True, True]]))
        self.assertEqual((hidden, right), (1, 0))  # the 5 m beam is beyond the phantom range
        self.assertEqual(miss, 0.0)
        r2, *_ = rg.score(x, y, out, np.array([[True, False]]))
        self.assertEqual(r2, 0.0)

    def test_risk_levels_reach_the_cli(self):
        # The whole script on this cloud (as both scans) with a stand-in CLI that logs its arguments:
        # one row per model and level, each run with its --risk; a level outside (0, 1) is refused.
        with tempfile.TemporaryDirectory() as d:
            for k in (1, 2):
                np.save(os.path.join(d, f"pcl_room_scan{k}_leveled_xyz.npy"), self.cloud)
            log = os.path.join(d, "calls.txt")
            cli = os.path.join(d, "cli.py")
            with open(cli, "w") as f:
                f.write(f"#!{sys.executable}\nimport sys\nimport numpy as np\n"
                        f"open({log!r}, 'a').write(' '.join(sys.argv[1:]) + '\\n')\n"
                        "a = sys.argv[1:]\nnp.save(a[a.index('-o') + 1], np.load(a[2]))\n")
            os.chmod(cli, 0o755)
            script = os.path.join(os.path.dirname(__file__), "../../tools/navbench/real_geometry.py")
            run = lambda *extra: subprocess.run([sys.executable, script, "--cli", cli, "--real-3d", d, "--poses", "3",  # noqa: E731
                                                 "--weights", "m=W.safetensors", *extra], capture_output=True, text=True)
            p = run("--risk", "0.25,0.5")
            self.assertEqual(p.returncode, 0, p.stderr)
            rows = [line.split("|")[3].strip() for line in p.stdout.splitlines() if line.startswith("| 1 |")]
            self.assertEqual(rows, ["raw laser", "m a=0.25", "m a=0.5"])
            calls = open(log).read().splitlines()
            self.assertEqual(len(calls), 4)
            self.assertTrue(all("--weights W.safetensors" in c for c in calls))
            self.assertEqual([c.split("--risk ")[1] for c in calls], ["0.25", "0.5", "0.25", "0.5"])
            os.remove(log)
            p = run()
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertNotIn("--risk", open(log).read())
            # --far crosses with --risk: one run and one row per pair, each with its --far.
            os.remove(log)
            p = run("--risk", "0.2", "--far", "off,3:0.5")
            self.assertEqual(p.returncode, 0, p.stderr)
            rows = [line.split("|")[3].strip() for line in p.stdout.splitlines() if line.startswith("| 1 |")]
            self.assertEqual(rows, ["raw laser", "m a=0.2 far=off", "m a=0.2 far=3:0.5"])
            calls = open(log).read().splitlines()
            self.assertEqual([c.split("--far ")[1].split()[0] for c in calls], ["off", "3:0.5", "off", "3:0.5"])
            self.assertTrue(all("--risk 0.2" in c for c in calls))
            # A model the CLI refuses (here: any --weights named 'point'): its one line, no traceback.
            with open(cli, "a") as f:
                f.write("if 'point' in ' '.join(a): sys.exit('hallucinate: --risk needs a distributional head')\n")
            p = run("--risk", "0.5", "--weights", "p=point.safetensors")
            self.assertNotEqual(p.returncode, 0)
            self.assertEqual(p.stderr.strip().splitlines(), ["real_geometry: p: hallucinate: --risk needs a distributional head"])
            for bad in ("1.5", "0", "x"):
                p = run("--risk", bad)
                self.assertNotEqual(p.returncode, 0)
                self.assertIn("--risk", p.stderr.strip().splitlines()[-1])


if __name__ == "__main__":
    unittest.main()
