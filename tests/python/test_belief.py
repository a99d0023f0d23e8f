"""A distributional model from Python (head.hpp): the risk level, the spread and P(within) are the
CLI's bits, a lower risk never gives a farther range, and a point model refuses them with ValueError.
The weights are the PyTorch golden of a mixture of 2 Laplace (python/make_head_goldens.py)."""
import os
import tempfile
import unittest

import numpy as np

import hallucinate
from support import cli_on_array, golden, needs_build, same_bits, save_npy, run_cli

MIXTURE = "head_mixture2_authors_add_g2.safetensors"


def scans(count, beams, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.3, 12.0, size=(count, beams)).astype(np.float32)


@needs_build
class Belief(unittest.TestCase):
    def setUp(self):
        self.weights = golden(MIXTURE)
        if not os.path.exists(self.weights):
            self.skipTest(f"{MIXTURE} not generated")
        self.model = hallucinate.load(self.weights)

    def test_the_model_says_its_head(self):
        self.assertEqual(self.model.head, "laplace_mixture")
        self.assertEqual(self.model.components, 2)
        self.assertIn("mixture of 2", self.model.spec)

    def test_risk_and_spread_are_the_cli_bit_for_bit(self):
        x = scans(5, 541, 1)
        for risk in (0.05, 0.3, 0.5):
            with self.subTest(risk=risk):
                h = hallucinate.Hallucinator.centred(self.model, 541, sanitising="authors_training", risk=risk)
                fused, spread, _, _ = h.process_with_belief(x)
                self.assertTrue(same_bits(fused, h.process(x)))
                self.assertTrue(same_bits(fused, cli_on_array(x, "--weights", self.weights, "--risk", str(risk))))
                with tempfile.TemporaryDirectory() as d:
                    src, out, sp = (os.path.join(d, n) for n in ("in.npy", "out.npy", "spread.npy"))
                    save_npy(src, x)
                    status, _, err = run_cli("--weights", self.weights, "--risk", str(risk), "--spread", sp, "-o", out, src)
                    self.assertEqual(status, 0, err)
                    self.assertTrue(same_bits(spread, np.load(sp)))

    def test_a_lower_risk_is_never_farther_and_within_is_a_probability(self):
        x = scans(3, 541, 2)
        previous = None
        for risk in (0.01, 0.1, 0.5, 0.9):
            h = hallucinate.Hallucinator.centred(self.model, 541, sanitising="authors_training", fusion="raw",
                                                 risk=risk, within_distance=1.5)
            out, spread, within, _ = h.process_with_belief(x)
            self.assertTrue(np.all(spread >= 0))
            self.assertTrue(np.all((within >= 0) & (within <= 1)))
            if previous is not None:
                self.assertTrue(np.all(previous <= out))
                self.assertGreater(np.count_nonzero(previous < out), x.size // 2)
            previous = out

    def test_a_files_default_risk_is_used_unless_a_risk_is_given(self):
        from hallucinate_ref import load_file, save_file
        tensors, meta = load_file(self.weights)
        x = scans(2, 541, 5)
        with tempfile.TemporaryDirectory() as d:
            chosen = os.path.join(d, "chosen.safetensors")
            save_file(tensors, chosen, metadata={**meta, "default_risk": "0.2"})
            self.assertTrue(same_bits(cli_on_array(x, "--weights", chosen),
                                      cli_on_array(x, "--weights", self.weights, "--risk", "0.2")))
            self.assertTrue(same_bits(cli_on_array(x, "--weights", chosen, "--risk", "0.5"),
                                      cli_on_array(x, "--weights", self.weights)))
            model = hallucinate.load(chosen)
            self.assertAlmostEqual(model.default_risk, 0.2, places=6)
            h = hallucinate.Hallucinator.centred(model, 541, sanitising="authors_training")
            self.assertTrue(same_bits(h.process(x), cli_on_array(x, "--weights", chosen)))
            for bad in ("0", "1.5", "often"):
                broken = os.path.join(d, "broken.safetensors")
                save_file(tensors, broken, metadata={**meta, "default_risk": bad})
                src = os.path.join(d, "in.npy")
                save_npy(src, x)
                status, _, err = run_cli("--weights", broken, src)
                self.assertNotEqual(status, 0)
                self.assertIn("default_risk", err)

    def test_bad_risk_and_point_models_raise_value_error(self):
        for risk in (0.0, 1.0, -1.0, float("nan")):
            with self.subTest(risk=risk), self.assertRaisesRegex(ValueError, "risk"):
                hallucinate.Hallucinator.centred(self.model, 541, risk=risk)
        point = hallucinate.load(golden("authors_add_g2.safetensors"))
        with self.assertRaisesRegex(ValueError, "distributional head"):
            hallucinate.Hallucinator.centred(point, 541, risk=0.1)
        with self.assertRaisesRegex(ValueError, "distributional head"):
            hallucinate.Hallucinator.centred(point, 541).process_with_belief(scans(1, 541, 3))
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "in.npy")
            save_npy(src, scans(1, 541, 4))
            status, _, err = run_cli("--weights", golden("authors_add_g2.safetensors"), "--risk", "0.1", src)
        self.assertNotEqual(status, 0)
        self.assertIn("needs a distributional head", err)



@needs_build
class FarRisk(unittest.TestCase):
    """A second, farther level beyond a distance (far): r_risk where it lies nearer than D, else
    r at B; the file's default_far unless a risk is given; the CLI's --far gives the same bits."""

    def setUp(self):
        self.weights = golden(MIXTURE)
        if not os.path.exists(self.weights):
            self.skipTest(f"{MIXTURE} not generated")
        self.model = hallucinate.load(self.weights)

    def one_window(self, **options):  # 126 beams: one window, no blending between windows
        return hallucinate.Hallucinator.centred(self.model, 126, sanitising="authors_training", fusion="raw", **options)

    def test_near_beams_keep_r_risk_far_ones_take_r_far(self):
        x = scans(4, 126, 7)
        near = self.one_window(risk=0.2).process(x)
        far = self.one_window(risk=0.6).process(x)
        d = float(np.median(near))
        both = self.one_window(risk=0.2, far=(d, 0.6))
        self.assertEqual(both.far, (np.float32(d), np.float32(0.6)))
        out = both.process(x)
        expected = np.where(near < d, near, far)
        self.assertTrue(same_bits(out, expected))
        self.assertGreater(np.count_nonzero(out != near), x.size // 4)  # the far level moved beams
        self.assertTrue(same_bits(self.one_window(risk=0.2, far=f"{d!r}:0.6").process(x), out))
        self.assertIsNone(self.one_window(risk=0.2, far="off").far)
        self.assertTrue(same_bits(self.one_window(risk=0.2, far="off").process(x), near))
        self.assertTrue(same_bits(cli_on_array(x, "--weights", self.weights, "--mode", "raw", "--risk", "0.2",
                                               "--far", f"{d!r}:0.6"), out))

    def test_a_files_default_far_is_used_unless_a_risk_is_given(self):
        from hallucinate_ref import load_file, save_file
        tensors, meta = load_file(self.weights)
        x = scans(2, 541, 8)
        with tempfile.TemporaryDirectory() as d:
            chosen = os.path.join(d, "chosen.safetensors")
            save_file(tensors, chosen, metadata={**meta, "default_risk": "0.2", "default_far": "3:0.5"})
            model = hallucinate.load(chosen)
            self.assertEqual(model.default_far, (3.0, 0.5))
            self.assertIsNone(self.model.default_far)
            both = cli_on_array(x, "--weights", self.weights, "--risk", "0.2", "--far", "3:0.5")
            self.assertFalse(same_bits(both, cli_on_array(x, "--weights", self.weights, "--risk", "0.2")))
            self.assertTrue(same_bits(cli_on_array(x, "--weights", chosen), both))
            self.assertTrue(same_bits(hallucinate.Hallucinator.centred(model, 541, sanitising="authors_training").process(x),
                                      both))
            # An asked risk is one level everywhere (Python too); --far off keeps the file's risk alone.
            asked = hallucinate.Hallucinator.centred(model, 541, sanitising="authors_training", risk=0.2)
            self.assertIsNone(asked.far)
            self.assertTrue(same_bits(asked.process(x), cli_on_array(x, "--weights", self.weights, "--risk", "0.2")))
            self.assertTrue(same_bits(cli_on_array(x, "--weights", chosen, "--risk", "0.2"),
                                      cli_on_array(x, "--weights", self.weights, "--risk", "0.2")))
            self.assertTrue(same_bits(cli_on_array(x, "--weights", chosen, "--far", "off"),
                                      cli_on_array(x, "--weights", self.weights, "--risk", "0.2")))
            src = os.path.join(d, "in.npy")
            save_npy(src, x)
            for bad in ("3", "0:0.5", "3:1.5", "3:0.1", "far"):  # 0.1: below default_risk 0.2
                with self.subTest(default_far=bad):
                    broken = os.path.join(d, "broken.safetensors")
                    save_file(tensors, broken, metadata={**meta, "default_risk": "0.2", "default_far": bad})
                    status, _, err = run_cli("--weights", broken, src)
                    self.assertEqual(status, 1, err)
                    self.assertIn("default_far", err)
                    self.assertEqual(err.count("\n"), 1, err)

    def test_bad_far_levels_are_one_line_errors(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "in.npy")
            save_npy(src, scans(1, 541, 9))
            for flags in (("--far", "3"), ("--far", "-1:0.5"), ("--far", "3:0"), ("--far", "3:x"),
                          ("--risk", "0.4", "--far", "3:0.3")):
                with self.subTest(flags=flags):
                    status, _, err = run_cli("--weights", self.weights, *flags, src)
                    self.assertNotEqual(status, 0)
                    self.assertIn("--far", err.splitlines()[0])  # a bad command line: the reason, then the usage
            status, _, err = run_cli("--weights", golden("authors_add_g2.safetensors"), "--far", "3:0.5", src)
            self.assertNotEqual(status, 0)
            self.assertIn("--far needs a distributional head", err)
        for far in ((3.0, 0.1), (0.0, 0.5), (float("nan"), 0.5), "3", (3.0,), 3.0, ("3", "0.5"), (True, 0.5)):
            with self.subTest(far=far), self.assertRaises((ValueError, TypeError)):
                self.one_window(risk=0.2, far=far)
        point = hallucinate.load(golden("authors_add_g2.safetensors"))
        for far in ((3.0, 0.5), "off"):  # as the CLI: a point model takes no far level, not even off
            with self.subTest(far=far), self.assertRaisesRegex(ValueError, "distributional head"):
                hallucinate.Hallucinator.centred(point, 541, far=far)


CALIBRATED = "head_mixture2_calibrated.safetensors"  # the same weights with metadata risk_calibration


@needs_build
class CalibratedRisk(unittest.TestCase):
    """A file with a risk calibration (include/hallucinate/risk_calibration.hpp): an asked level is
    the belief's level the knots map it to, in Python, the CLI and with it turned off."""

    def setUp(self):
        self.plain, self.calibrated = golden(MIXTURE), golden(CALIBRATED)
        if not os.path.exists(self.calibrated):
            self.skipTest(f"{CALIBRATED} not generated")
        from hallucinate_ref import load_file
        _, meta = load_file(self.calibrated)
        # The knots as the file states them, parsed here, not by the library.
        self.knots = [tuple(float(v) for v in pair.split(":")) for pair in meta["risk_calibration"].split(",")]

    def test_the_model_gives_its_knots_and_a_file_without_has_none(self):
        got = hallucinate.load(self.calibrated).risk_calibration
        self.assertEqual(len(got), len(self.knots))
        for (a, m), (ga, gm) in zip(self.knots, got):  # as the float network holds them
            self.assertEqual((float(np.float32(a)), float(np.float32(m))), (ga, gm))
        self.assertEqual(hallucinate.load(self.plain).risk_calibration, [])

    def test_an_asked_knot_is_the_belief_level_it_maps_to_and_off_is_the_level_itself(self):
        x = scans(3, 541, 8)
        calibrated, plain = hallucinate.load(self.calibrated), hallucinate.load(self.plain)
        centred = hallucinate.Hallucinator.centred
        for asked, level in self.knots[1:3]:
            with self.subTest(asked=asked):
                h = centred(calibrated, 541, sanitising="authors_training", risk=asked)
                self.assertTrue(h.calibrated_risk)
                mapped = centred(plain, 541, sanitising="authors_training", risk=level).process(x)
                self.assertTrue(same_bits(h.process(x), mapped))
                self.assertFalse(same_bits(mapped, centred(plain, 541, sanitising="authors_training", risk=asked).process(x)))
                off = centred(calibrated, 541, sanitising="authors_training", risk=asked, calibrated_risk=False)
                self.assertFalse(off.calibrated_risk)
                self.assertTrue(same_bits(off.process(x),
                                          centred(plain, 541, sanitising="authors_training", risk=asked).process(x)))
                # The CLI reads --risk the same way, and --uncalibrated-risk turns it off.
                self.assertTrue(same_bits(cli_on_array(x, "--weights", self.calibrated, "--risk", str(asked)), mapped))
                self.assertTrue(same_bits(cli_on_array(x, "--weights", self.calibrated, "--risk", str(asked),
                                                       "--uncalibrated-risk"),
                                          cli_on_array(x, "--weights", self.plain, "--risk", str(asked))))

    def test_within_is_the_belief_probability_through_the_inverse_map(self):
        # One window (126 beams at 0.5 deg): each window's probabilities are mapped before windows
        # are blended, so only a single window's are the map of the plain file's.
        x = scans(4, 126, 9)
        d = 2.0
        _, _, within, _ = hallucinate.Hallucinator.centred(
            hallucinate.load(self.calibrated), 126, sanitising="authors_training", within_distance=d).process_with_belief(x)
        _, _, own, _ = hallucinate.Hallucinator.centred(
            hallucinate.load(self.plain), 126, sanitising="authors_training", within_distance=d).process_with_belief(x)
        belief = [0.0] + [m for _, m in self.knots] + [1.0]
        asked = [0.0] + [a for a, _ in self.knots] + [1.0]
        expected = np.interp(own.astype(np.float64), belief, asked)
        self.assertTrue(np.allclose(within, expected, rtol=0, atol=2e-6))
        self.assertGreater(np.count_nonzero(np.abs(within - own) > 1e-3), own.size // 10)

    def test_the_cli_says_which_level_it_read_and_refuses_the_flag_on_a_point_model(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "in.npy")
            save_npy(src, scans(1, 541, 4))
            status, _, err = run_cli("--weights", self.calibrated, "--risk", "0.05", "--verbose", "-o", os.path.join(d, "o.npy"), src)
            self.assertEqual(status, 0, err)
            self.assertIn(f"risk 0.05 (belief level {self.knots[1][1]:.4g}: the file's risk_calibration)", err)
            status, _, err = run_cli("--weights", golden("authors_add_g2.safetensors"), "--uncalibrated-risk", src)
            self.assertNotEqual(status, 0)
            self.assertIn("--uncalibrated-risk needs a distributional head", err)


if __name__ == "__main__":
    unittest.main()
