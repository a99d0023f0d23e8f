"""examples/python_figures.py, the demo figures from Python: one picture per demo scene, and per scene
the same tools/train/hidden_gap.py line as the CLI's output gives (the docs/tables.md pipeline)."""
import contextlib
import io
import os
import runpy
import subprocess
import sys
import tempfile
import unittest

from support import SIM, SOURCE_DIR, needs_build, run_cli

WEIGHTS = os.path.join(SOURCE_DIR, "weights", "default.safetensors")
hidden_gap = runpy.run_path(os.path.join(SOURCE_DIR, "tools", "train", "hidden_gap.py"))["main"] if SOURCE_DIR else None


@needs_build
@unittest.skipUnless(SIM, "hallucinate-sim not built")
class Figures(unittest.TestCase):
    def test_the_example_draws_every_scene_and_measures_as_the_cli(self):
        if not os.path.exists(WEIGHTS):
            self.skipTest("no shipped model")
        with tempfile.TemporaryDirectory() as d:
            figures, scenes = os.path.join(d, "figures"), os.path.join(d, "scenes")
            p = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "python_figures.py"), figures,
                                WEIGHTS], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            ours = dict(line.split(": ", 1) for line in p.stdout.splitlines())
            subprocess.run([SIM, "demos", "--out", scenes], check=True, capture_output=True)
            names = sorted(f[:-6] for f in os.listdir(scenes) if f.endswith("_x.txt"))
            self.assertEqual(sorted(ours), names)
            for name in names:
                with self.subTest(scene=name):
                    self.assertTrue(os.path.getsize(os.path.join(figures, name + ".png")) > 1000)
                    x, y = (os.path.join(scenes, f"{name}_{k}.txt") for k in "xy")
                    out = os.path.join(d, name + "_cli.txt")
                    status, _, err = run_cli("--weights", WEIGHTS, "-o", out, x)
                    self.assertEqual(status, 0, err)
                    printed = io.StringIO()
                    with contextlib.redirect_stdout(printed):
                        hidden_gap(x, y, out)
                    self.assertEqual(ours[name], printed.getvalue().strip())


if __name__ == "__main__":
    unittest.main()
