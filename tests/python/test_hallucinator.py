"""hallucinate.Hallucinator, the LaserScan front end: the CLI's bits on the simulator's demo scenes
and on the real CARMEN logs, batches, and a ValueError for every geometry or option it cannot serve."""
import gzip
import math
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

import hallucinate
from hallucinate import scans
from support import (CLI, REAL_LOGS, SIM, SOURCE_DIR, cli_on_array, golden, golden_io, needs_build, run_cli,
                     same_bits)


def shipped_weights():
    """The shipped model when there is one (real scans deserve trained weights), else a golden."""
    shipped = os.path.join(SOURCE_DIR, "weights", "default.safetensors")
    return shipped if os.path.exists(shipped) else golden("authors_add_g2.safetensors")


@needs_build
class DemoScenes(unittest.TestCase):
    @unittest.skipUnless(SIM, "hallucinate-sim not built")
    def test_every_demo_scene_is_the_cli_bit_for_bit(self):
        weights = shipped_weights()
        model = hallucinate.load(weights)
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([SIM, "demos", "--out", d], check=True, capture_output=True)
            names = sorted(f[:-6] for f in os.listdir(d) if f.endswith("_x.txt"))
            self.assertGreaterEqual(len(names), 10)
            for name in names:
                x = scans.read_text(os.path.join(d, name + "_x.txt"))
                for fusion, mode in (("conservative", "fused"), ("raw", "raw")):
                    with self.subTest(scene=name, mode=mode):
                        h = hallucinate.Hallucinator.centred(model, x.shape[1], sanitising="authors_training",
                                                             fusion=fusion)
                        theirs = cli_on_array(x, "--weights", weights, "--mode", mode)
                        self.assertTrue(same_bits(h.process(x), theirs))
                # The text path too: the CLI reads the scene file itself and prints shortest floats.
                status, text, err = run_cli("--weights", weights, os.path.join(d, name + "_x.txt"))
                self.assertEqual(status, 0, err)
                printed = np.array([float(v) for v in text.split()], np.float32).reshape(x.shape)
                fused = hallucinate.Hallucinator.centred(model, x.shape[1], sanitising="authors_training").process(x)
                self.assertTrue(same_bits(fused, printed), name)


@needs_build
class RealLogs(unittest.TestCase):
    def test_every_real_log_is_the_cli_in_carmen_format(self):
        logs = sorted(f for f in os.listdir(REAL_LOGS) if f.endswith(".log.gz")) if os.path.isdir(REAL_LOGS) else []
        if not logs:
            self.skipTest(f"no real CARMEN logs in {REAL_LOGS}")
        weights = shipped_weights()
        model = hallucinate.load(weights)
        with tempfile.TemporaryDirectory() as d:
            for log in logs:
                with self.subTest(log=log):
                    plain = os.path.join(d, log[:-3])  # aces.log: the name names its sentinels for the CLI
                    with gzip.open(os.path.join(REAL_LOGS, log), "rb") as src, open(plain, "wb") as dst:
                        shutil.copyfileobj(src, dst)
                    records = scans.read_carmen(plain)
                    self.assertGreater(len(records.ranges), 100)
                    ours, report = scans.carmen_hallucinator(model, records).process_with_report(records.ranges)
                    out = os.path.join(d, "out.log")
                    status, _, err = run_cli("--weights", weights, "-o", out, plain)
                    self.assertEqual(status, 0, err)
                    theirs = scans.read_carmen(out)
                    self.assertEqual(theirs.lines, records.lines)
                    self.assertTrue(same_bits(ours, theirs.ranges))
                    self.assertEqual(report.valid + report.too_far + report.too_close + report.invalid +
                                     report.sentinel, records.ranges.size)
                    if scans.log_sentinels(log):
                        self.assertGreater(report.sentinel + report.too_far, 0)


@needs_build
class FrontEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))
        # An S300: 541 beams, 0.5 deg, 270 deg.
        cls.s300 = dict(angle_min=-0.75 * math.pi, angle_increment=0.5 * math.pi / 180, count=541,
                        range_min=0.05, range_max=29.5)
        rng = np.random.default_rng(19)
        cls.scans = rng.uniform(0.3, 12.0, size=(5, 541)).astype(np.float32)
        cls.scans[:, 100:140] = np.inf
        cls.scans[:, 200:205] = np.nan
        cls.scans[:, 300] = -np.inf
        cls.scans[:, 301] = 0.01

    def test_a_batch_equals_its_scans_one_by_one(self):
        h = hallucinate.Hallucinator(self.model, **self.s300)
        batch = h.process(self.scans)
        for i, row in enumerate(self.scans):
            self.assertTrue(same_bits(batch[i], h.process(row)), f"scan {i}")

    def test_fused_output_is_never_farther_than_a_valid_reading(self):
        h = hallucinate.Hallucinator(self.model, **self.s300)
        out, report = h.process_with_report(self.scans)
        valid = np.isfinite(self.scans) & (self.scans >= 0.05) & (self.scans < 29.5)
        self.assertTrue(np.all(out[valid] <= self.scans[valid]))
        self.assertEqual(report.invalid, 5 * 5)
        self.assertEqual(report.too_close, 2 * 5)
        self.assertEqual(report.too_far, 40 * 5)
        # -inf is already the closest statement: it comes out as it went in.
        self.assertTrue(np.all(out[:, 300] == -np.inf))

    def test_out_in_place(self):
        h = hallucinate.Hallucinator(self.model, **self.s300)
        expected = h.process(self.scans)
        buffer = self.scans.copy()
        self.assertIs(h.process(buffer, out=buffer), buffer)
        self.assertTrue(same_bits(buffer, expected))

    def test_the_options_change_the_answer_as_documented(self):
        base = hallucinate.Hallucinator(self.model, **self.s300).process(self.scans)
        finite = hallucinate.Hallucinator(self.model, invalid_beams="finite", **self.s300).process(self.scans)
        self.assertTrue(np.all(np.isfinite(finite)))
        self.assertFalse(np.all(np.isfinite(base)))
        raw = hallucinate.Hallucinator(self.model, fusion="raw", **self.s300).process(self.scans)
        self.assertTrue(np.all((raw >= 0) & (raw <= 30.0)))
        # A sentinel named: that reading becomes "no return" instead of a valid range.
        with_code = self.scans.copy()
        with_code[:, 400:420] = 8.191
        plain = hallucinate.Hallucinator(self.model, **self.s300).process_with_report(with_code)[1]
        named = hallucinate.Hallucinator(self.model, no_return_at=[8.191], **self.s300).process_with_report(with_code)[1]
        near_code = np.abs(with_code.astype(np.float64) - np.float32(8.191)) <= np.float32(5e-4)  # the tolerance
        self.assertGreaterEqual(near_code.sum(), 20 * 5)
        self.assertEqual(named.sentinel - plain.sentinel, near_code.sum())

    def test_a_ring_from_one_360_degree_laser(self):
        h = hallucinate.Hallucinator(self.model, angle_min=-math.pi, angle_increment=0.5 * math.pi / 180, count=720,
                                     range_min=0.05, range_max=29.5, ring=True)
        out = h.process(np.full(720, 3.0, np.float32))
        self.assertEqual(out.shape, (720,))
        self.assertTrue(np.all(out <= 3.0))

    def test_from_scan_reads_a_laserscans_fields(self):
        class Msg:
            angle_min, angle_max, angle_increment = -0.75 * math.pi, 0.75 * math.pi, 0.5 * math.pi / 180
            range_min, range_max, ranges = 0.05, 29.5, [1.0] * 541
        h = hallucinate.Hallucinator.from_scan(self.model, Msg())
        self.assertEqual(h.count, 541)
        self.assertTrue(same_bits(h.process(self.scans), hallucinate.Hallucinator(self.model, **self.s300).process(self.scans)))

    def test_geometries_it_cannot_serve_raise_value_errors(self):
        g = dict(self.s300)
        cases = [
            (dict(g, count=100), "fewer than one window"),
            (dict(g, count=0), ""),
            (dict(g, count=5000), "capacity|MaxBeams|more than"),
            (dict(g, angle_increment=0.0), "increment"),
            (dict(g, angle_increment=1.0), "increment|45"),
            (dict(g, angle_min=float("nan")), "finite|angle"),
            (dict(g, range_min=5.0, range_max=1.0), "range_min"),
            (dict(g, angle_max=3.0), "angle_max"),
            (dict(g, overlap=500), "overlap"),
            (dict(g, no_return_at=[float("inf")]), "sentinel"),
            (dict(g, no_return_at=list(range(1, 10))), "sentinels"),
            (dict(g, sanitising="rep118"), "sanitising = 'rep118'"),
            (dict(g, fusion="max"), "fusion = 'max'"),
            (dict(g, nan="zero"), "nan = 'zero'"),
            (dict(g, invalid_beams="drop"), "invalid_beams = 'drop'"),
        ]
        for kwargs, message in cases:
            with self.subTest(kwargs={k: v for k, v in kwargs.items() if g.get(k) != v}):
                with self.assertRaisesRegex(ValueError, message) as e:
                    hallucinate.Hallucinator(self.model, **kwargs)
                self.assertNotIn("\n", str(e.exception))

    def test_options_of_the_wrong_type_raise(self):
        with self.assertRaises(ValueError):
            hallucinate.Hallucinator(self.model, no_return_at=["far"], **self.s300)
        with self.assertRaises(TypeError):
            hallucinate.Hallucinator(self.model, no_return_at=[None], **self.s300)
        with self.assertRaises(TypeError):
            hallucinate.Hallucinator(self.model, angle_max=[1.0], **{k: v for k, v in self.s300.items()})
        with self.assertRaises(TypeError):
            hallucinate.Hallucinator("not a model", **self.s300)

    def test_scans_of_the_wrong_shape_raise(self):
        h = hallucinate.Hallucinator(self.model, **self.s300)
        with self.assertRaisesRegex(ValueError, "541 beams"):
            h.process(np.zeros(540, np.float32))
        with self.assertRaisesRegex(ValueError, "dtype is float64"):
            h.process(np.zeros(541))


if __name__ == "__main__":
    unittest.main()
