"""hallucinate.sim and hallucinate.evaluate: a small split of the default recipe into arrays, and the
paper's RMSLE on it equal to what hallucinate-eval prints for the same files and weights."""
import os
import re
import subprocess
import tempfile
import unittest

import numpy as np

import hallucinate
from hallucinate import evaluate, sim
from support import SIM, SOURCE_DIR, golden, needs_build

EVAL = os.environ.get("HALLUCINATE_EVAL", "")


def small_recipe(path):
    """default.recipe's sensor, truth and mixes, with one split of 6 scenes x 16 scans."""
    with open(os.path.join(SOURCE_DIR, "tools", "sim", "recipes", "default.recipe")) as f:
        text = f.read()
    head = text[:text.index("[split ")]
    with open(path, "w") as f:
        f.write(head + "[split small]\nmix = indoor\nscenes = 6\nscans_per_scene = 16\n")


@needs_build
@unittest.skipUnless(SIM, "hallucinate-sim not built")
class Simulator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp()
        cls.recipe = os.path.join(cls.dir, "small.recipe")
        small_recipe(cls.recipe)
        cls.splits = sim.generate(cls.recipe)

    def test_a_split_comes_back_as_arrays(self):
        self.assertEqual(list(self.splits), ["small"])
        s = self.splits["small"]
        self.assertEqual((s.x.shape, s.y.shape, s.x.dtype), ((96, 126), (96, 126), np.float32))
        self.assertEqual(len(np.unique(s.scene)), 6)
        # The ground truth is the nearest obstacle at any height: never farther than a laser return.
        finite = np.isfinite(s.x) & np.isfinite(s.y)
        self.assertGreater(np.mean(s.y[finite] <= s.x[finite] + 0.1), 0.95)

    @unittest.skipUnless(EVAL, "hallucinate-eval not built")
    def test_rmsle_is_what_hallucinate_eval_prints(self):
        weights = os.path.join(SOURCE_DIR, "weights", "default.safetensors")
        if not os.path.exists(weights):
            weights = golden("authors_add_g2.safetensors")
        s = self.splits["small"]
        data = os.path.join(self.dir, "data")
        os.makedirs(data, exist_ok=True)
        np.save(os.path.join(data, "small_x.npy"), s.x)
        np.save(os.path.join(data, "small_y.npy"), s.y)
        p = subprocess.run([EVAL, "--weights", weights, "--data", data, "--split", "small"], capture_output=True,
                           text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        m = re.search(r"split small samples (\d+) rmsle ([0-9.]+) baseline_rmsle ([0-9.]+)", p.stdout)
        self.assertIsNotNone(m, p.stdout)
        score = evaluate.rmsle(hallucinate.load(weights), s.x, s.y)
        self.assertEqual(score.samples, int(m.group(1)))
        self.assertEqual(f"{score.rmsle:.6f}", m.group(2))
        self.assertEqual(f"{score.baseline:.6f}", m.group(3))
        self.assertNotEqual(m.group(2), m.group(3))

    def test_a_notebook_reproduces_the_model_cards_test_figure(self):
        # weights/MODEL_CARD.md: "| test (unseen scenes of the default mix) | 12800 | **R** | B |".
        card = os.path.join(SOURCE_DIR, "weights", "MODEL_CARD.md")
        weights = os.path.join(SOURCE_DIR, "weights", "default.safetensors")
        if not os.path.exists(weights):
            self.skipTest("no shipped model")
        with open(card) as f:
            m = re.search(r"^\| test \(unseen scenes of the default mix\) \| (\d+) \| \*\*([0-9.]+)\*\* \| ([0-9.]+) \|",
                          f.read(), re.M)
        self.assertIsNotNone(m, f"{card} has no test row in the expected form")
        test = sim.generate(os.path.join(SOURCE_DIR, "tools", "sim", "recipes", "default.recipe"), splits=["test"])
        score = evaluate.rmsle(hallucinate.load(weights), test["test"].x, test["test"].y)
        self.assertEqual(score.samples, int(m.group(1)))
        digits = len(m.group(2).split(".")[1])
        self.assertEqual(f"{score.rmsle:.{digits}f}", m.group(2))
        self.assertEqual(f"{score.baseline:.{digits}f}", m.group(3))

    def test_the_demo_scenes(self):
        scenes = sim.demos()
        self.assertGreaterEqual(len(scenes), 10)
        self.assertIn("glass_door", scenes)
        self.assertEqual(scenes["glass_door"].x.shape, (1, 126))

    def test_a_bad_recipe_is_a_value_error(self):
        bad = os.path.join(self.dir, "bad.recipe")
        with open(bad, "w") as f:
            f.write("[sensor]\nbeams = -3\n")
        with self.assertRaises(ValueError):
            sim.generate(bad)


if __name__ == "__main__":
    unittest.main()
