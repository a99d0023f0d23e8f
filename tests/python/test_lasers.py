"""hallucinate.Hallucinator(model, lasers=[...]): several lasers merged into one ring from Python.

The reference is python_multi_laser_reference (multi_laser_reference.cpp): the same lasers and options
through scan::Hallucinator itself, from C++, without cli::Model or the module. Its fused scans, merged
grid and (distributional heads) spreads and probabilities must equal the module's bit for bit, and
what its configure() refuses the module must refuse with the same message. One laser given as
lasers=[...] must equal the geometry keywords bit for bit."""
import math
import os
import subprocess
import tempfile
import threading
import unittest

import numpy as np

import hallucinate
from support import SOURCE_DIR, golden, needs_build, same_bits

REFERENCE = os.environ.get("HALLUCINATE_MULTI_LASER_REFERENCE", "")
DEG = math.pi / 180.0
# An S300: 541 beams at 0.5 deg over 270 deg; three of them at yaw 0 and +-120 deg (Care-O-bot 4).
S300 = dict(angle_min=-0.75 * math.pi, angle_increment=0.5 * DEG, count=541, range_min=0.05, range_max=29.5,
            angle_max=0.75 * math.pi)
COB = [dict(S300, yaw=0.0), dict(S300, yaw=120 * DEG), dict(S300, yaw=-120 * DEG)]
# Two lasers of other resolutions, front and back: 0.25 deg over 270 deg, 1 deg over 180 deg.
FINE = dict(angle_min=-135 * DEG, angle_increment=0.25 * DEG, count=1081, range_min=0.02, range_max=25.0,
            angle_max=135 * DEG, yaw=0.0)
COARSE = dict(angle_min=-90 * DEG, angle_increment=1.0 * DEG, count=181, range_min=0.1, range_max=8.0,
              angle_max=90 * DEG, yaw=math.pi)
OPTION_NAMES = {"within_distance": "within"}  # the reference's key for a module keyword


def scans_for(lasers, count, seed):
    """Random ranges with every kind of reading: no return, NaN, -inf, too close, beyond range_max."""
    rng = np.random.default_rng(seed)
    out = []
    for laser in lasers:
        x = rng.uniform(0.3, 12.0, size=(count, laser["count"])).astype(np.float32)
        n = laser["count"]
        x[:, n // 5:n // 5 + 30] = np.inf
        x[:, n // 3:n // 3 + 4] = np.nan
        x[:, n // 2] = -np.inf
        x[:, n // 2 + 1] = 0.01
        x[:, 2 * n // 3:2 * n // 3 + 10] = laser["range_max"] + 1.0
        out.append(x)
    return out


def number(v):
    return "1" if v is True else "0" if v is False else repr(float(v)) if isinstance(v, float) else str(v)


def reference(spec, weights, lasers, ranges, **options):
    """The C++ front end's outputs for these lasers (dicts with angle_max and yaw) and [scans, count]
    arrays: {'fused': [...], 'grid_in', 'grid_out', 'spread': [...], 'within': [...]}, or the message
    and exit status 2 of a refused configure() as {'refused': message}."""
    scans = ranges[0].shape[0]
    with tempfile.TemporaryDirectory() as d:
        prefix = os.path.join(d, "out")
        args = [REFERENCE, spec, weights, prefix, str(scans)]
        args += [f"{OPTION_NAMES.get(k, k)}={number(v)}" for k, v in options.items()]
        for l, (laser, x) in enumerate(zip(lasers, ranges)):
            path = os.path.join(d, f"in{l}.f32")
            np.ascontiguousarray(x, np.float32).tofile(path)
            fields = [laser[k] for k in ("angle_min", "angle_increment", "count", "range_min", "range_max",
                                         "angle_max", "yaw")]
            args.append("laser=" + ",".join(number(v) for v in fields) + "," + path)
        p = subprocess.run(args, capture_output=True, text=True)
        if p.returncode == 2:
            return {"refused": p.stderr.strip()}
        if p.returncode != 0:
            raise AssertionError(f"reference failed ({p.returncode}): {p.stderr}")

        def read(name, beams):
            return np.fromfile(f"{prefix}.{name}.f32", np.float32).reshape(scans, beams)
        grid = os.path.getsize(prefix + ".grid_in.f32") // (4 * scans)
        result = {"fused": [read(str(l), x.shape[1]) for l, x in enumerate(ranges)],
                  "grid_in": read("grid_in", grid), "grid_out": read("grid_out", grid)}
        if os.path.exists(prefix + ".spread.0.f32"):
            result["spread"] = [read(f"spread.{l}", x.shape[1]) for l, x in enumerate(ranges)]
            result["within"] = [read(f"within.{l}", x.shape[1]) for l, x in enumerate(ranges)]
        return result


def needs_reference(test):
    return unittest.skipIf(not REFERENCE, "run through ctest: HALLUCINATE_MULTI_LASER_REFERENCE not set")(test)


@needs_build
@needs_reference
class AgainstTheCppFrontEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.weights = golden("authors_add_g2.safetensors")  # DefaultSpec
        cls.model = hallucinate.load(cls.weights)

    def check(self, spec, model, weights, lasers, ranges, **options):
        theirs = reference(spec, weights, lasers, ranges, **options)
        h = hallucinate.Hallucinator(model, lasers=lasers, **options)
        fused, grid_in, grid_out, report = h.process_with_grid(ranges)
        self.assertEqual(len(fused), len(lasers))
        for l, (ours, expected) in enumerate(zip(fused, theirs["fused"])):
            self.assertTrue(same_bits(ours, expected), f"laser {l}: {np.count_nonzero(ours != expected)} beams differ")
        self.assertTrue(same_bits(grid_in, theirs["grid_in"]))
        self.assertTrue(same_bits(grid_out, theirs["grid_out"]))
        self.assertEqual(h.grid_beams, theirs["grid_in"].shape[1])
        self.assertEqual(report.valid + report.too_far + report.too_close + report.invalid + report.sentinel,
                         sum(x.size for x in ranges))
        self.assertTrue(all(same_bits(a, b) for a, b in zip(h.process(ranges), fused)))
        return h, theirs

    def test_three_s300_in_a_ring_are_the_cpp_front_end_bit_for_bit(self):
        ranges = scans_for(COB, 4, seed=1)
        h, _ = self.check("point", self.model, self.weights, COB, ranges, ring=True)
        self.assertEqual((h.grid_beams, h.ring), (720, True))
        self.assertAlmostEqual(h.grid_start, -math.pi)
        # The options go through too: raw output, another ring start and overlap, finite invalid beams.
        self.check("point", self.model, self.weights, COB, ranges, ring=True, fusion="raw", ring_start=-2.0,
                   overlap=31)
        self.check("point", self.model, self.weights, COB, ranges, ring=True, invalid_beams="finite",
                   sanitising="authors_training", unseen="too_close")

    def test_lasers_of_other_resolutions_and_a_gap_are_the_cpp_front_end(self):
        # 270 deg forward at 0.25 deg and 180 deg backward at 1 deg overlap by 90 deg and leave none
        # uncovered; turned by 90 deg the coarse laser leaves a gap the ring calls unseen.
        ranges = scans_for([FINE, COARSE], 3, seed=2)
        self.check("point", self.model, self.weights, [FINE, COARSE], ranges, ring=True)
        turned = dict(COARSE, yaw=0.5 * math.pi)
        h, theirs = self.check("point", self.model, self.weights, [FINE, turned], ranges, ring=True)
        # Between the coarse laser's last beam (at 180 deg, 1 deg wide: to -179.5 deg) and the fine laser's first
        # (-135.125 deg) no laser sees: ring beams 2 to 89 (ring_start -pi) are told no return, 1.
        self.assertTrue(np.all(theirs["grid_in"][:, 2:90] == 1.0))
        self.assertFalse(np.all(theirs["grid_in"][:, 100:189] == 1.0))

    def test_angle_max_defaults_to_the_last_beams_angle(self):
        lasers = [{k: v for k, v in laser.items() if k != "angle_max"} for laser in COB]
        ranges = scans_for(COB, 2, seed=3)
        theirs = reference("point", self.weights, [
            dict(laser, angle_max=float(np.float32(np.float64(np.float32(laser["angle_min"])) +
                                                   (laser["count"] - 1) * np.float64(np.float32(laser["angle_increment"])))))
            for laser in lasers], ranges, ring=True)
        ours = hallucinate.Hallucinator(self.model, lasers=lasers).process(ranges)  # ring: the default here
        self.assertTrue(all(same_bits(a, b) for a, b in zip(ours, theirs["fused"])))

    def test_a_mixture_gives_each_lasers_spread_and_probability(self):
        weights = golden("head_mixture2_authors_add_g2.safetensors")
        if not os.path.exists(weights):
            self.skipTest("head goldens not generated")
        model = hallucinate.load(weights)
        ranges = scans_for(COB, 3, seed=4)
        for risk in (0.05, 0.5):
            with self.subTest(risk=risk):
                options = dict(ring=True, risk=risk, within_distance=1.5)
                theirs = reference("mixture", weights, COB, ranges, **options)
                h = hallucinate.Hallucinator(model, lasers=COB, **options)
                fused, spread, within, _ = h.process_with_belief(ranges)
                for l in range(3):
                    self.assertTrue(same_bits(fused[l], theirs["fused"][l]), f"laser {l}")
                    self.assertTrue(same_bits(spread[l], theirs["spread"][l]), f"laser {l}")
                    self.assertTrue(same_bits(within[l], theirs["within"][l]), f"laser {l}")
                    self.assertTrue(np.all((within[l] >= 0) & (within[l] <= 1)))
        # A far level on the ring: the same bits as the front end told far_risk and far_from.
        theirs = reference("mixture", weights, COB, ranges, ring=True, risk=0.3, far_from=2.0, far_risk=0.6)
        fused = hallucinate.Hallucinator(model, lasers=COB, ring=True, risk=0.3, far=(2.0, 0.6)).process(ranges)
        plain = hallucinate.Hallucinator(model, lasers=COB, ring=True, risk=0.3).process(ranges)
        for l in range(3):
            self.assertTrue(same_bits(fused[l], theirs["fused"][l]), f"laser {l}")
        self.assertFalse(all(same_bits(fused[l], plain[l]) for l in range(3)))  # the far level moved beams

    def test_the_shipped_model_at_its_default_risk(self):
        weights = os.path.join(SOURCE_DIR, "weights", "default.safetensors")
        if not os.path.exists(weights):
            self.skipTest("no shipped weights")
        model = hallucinate.load(weights)
        ranges = scans_for(COB, 2, seed=5)
        # The Hallucinator takes the model's default risk levels; the reference is told them.
        far = dict(far_from=model.default_far[0], far_risk=model.default_far[1]) if model.default_far else {}
        theirs = reference("deep_mixture", weights, COB, ranges, ring=True, risk=model.default_risk, **far)
        fused, spread, _, _ = hallucinate.Hallucinator(model, lasers=COB).process_with_belief(ranges)
        self.assertNotEqual(model.default_risk, 0.5)
        for l in range(3):
            self.assertTrue(same_bits(fused[l], theirs["fused"][l]), f"laser {l}")
            self.assertTrue(same_bits(spread[l], theirs["spread"][l]), f"laser {l}")

    def test_what_configure_refuses_raises_its_message(self):
        far = dict(S300, count=1000, angle_increment=0.25 * DEG, yaw=0.0)
        far["angle_max"] = far["angle_min"] + 999 * far["angle_increment"]
        cases = [
            ("two lasers without a ring", COB[:2], dict(ring=False), "need options.ring"),
            ("four lasers", COB + [COB[0]], dict(), "4 lasers given: this Hallucinator takes 1 to 3"),
            ("no laser", [], dict(), "0 lasers given"),
            ("a NaN yaw", [COB[0], dict(COB[1], yaw=float("nan"))], dict(), "laser 1: angles must be finite"),
            ("degrees as radians", [COB[0], dict(COB[1], angle_increment=1.0)], dict(), "laser 1: angle_increment"),
            ("angle_max off", [COB[0], COB[1], dict(COB[2], angle_max=1.0)], dict(), "laser 2: angle_max"),
            ("range_min above range_max", [COB[0], dict(COB[1], range_min=40.0)], dict(), "laser 1: range_min"),
            ("over the capacity", [far, far, far], dict(), "capacity MaxBeams = 2048"),
            ("a bad overlap", COB, dict(overlap=200), "overlap"),
        ]
        for what, lasers, options, message in cases:
            with self.subTest(what):
                ranges = [np.zeros((1, laser["count"]), np.float32) for laser in lasers] or [np.zeros((1, 1), np.float32)]
                theirs = reference("point", self.weights, lasers, ranges, **{"ring": True, **options})
                self.assertIn("refused", theirs)
                self.assertIn(message, theirs["refused"])
                with self.assertRaises(ValueError) as e:
                    hallucinate.Hallucinator(self.model, lasers=lasers, **options)
                self.assertEqual(str(e.exception), theirs["refused"])


@needs_build
class OneLaserBothWays(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))
        cls.ranges = scans_for([S300], 3, seed=6)[0]

    def test_a_sector_through_lasers_is_the_geometry_keywords(self):
        single = hallucinate.Hallucinator(self.model, **S300)
        several = hallucinate.Hallucinator(self.model, lasers=[dict(S300)], ring=False)
        self.assertEqual(several.grid_beams, single.grid_beams)
        ours, grid_in, grid_out, report = several.process_with_grid([self.ranges])
        theirs, grid_in_1, grid_out_1, report_1 = single.process_with_grid(self.ranges)
        self.assertEqual(len(ours), 1)
        self.assertTrue(same_bits(ours[0], theirs))
        self.assertTrue(same_bits(grid_in, grid_in_1) and same_bits(grid_out, grid_out_1))
        self.assertEqual(repr(report), repr(report_1))
        # A hallucinate.Laser does as a dict does.
        laser = hallucinate.Laser(**S300)
        self.assertTrue(same_bits(hallucinate.Hallucinator(self.model, lasers=[laser], ring=False)
                                  .process([self.ranges])[0], theirs))

    def test_a_360_degree_laser_through_lasers_is_the_geometry_keywords(self):
        full = dict(angle_min=-math.pi, angle_increment=0.5 * DEG, count=720, range_min=0.05, range_max=29.5)
        x = scans_for([full], 2, seed=7)[0]
        for fusion in ("conservative", "raw"):
            single = hallucinate.Hallucinator(self.model, ring=True, fusion=fusion, **full)
            several = hallucinate.Hallucinator(self.model, lasers=[full], fusion=fusion)  # a ring by default
            self.assertTrue(same_bits(several.process([x])[0], single.process(x)), fusion)

    def test_a_mixtures_belief_through_lasers_is_the_geometry_keywords(self):
        weights = golden("head_mixture2_authors_add_g2.safetensors")
        if not os.path.exists(weights):
            self.skipTest("head goldens not generated")
        model = hallucinate.load(weights)
        single = hallucinate.Hallucinator(model, risk=0.1, within_distance=2.0, **S300)
        several = hallucinate.Hallucinator(model, lasers=[S300], ring=False, risk=0.1, within_distance=2.0)
        a = single.process_with_belief(self.ranges)
        b = several.process_with_belief([self.ranges])
        for i in range(3):
            self.assertTrue(same_bits(a[i], b[i][0]), i)


@needs_build
class Arrays(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))
        cls.h = hallucinate.Hallucinator(cls.model, lasers=COB)
        cls.ranges = scans_for(COB, 4, seed=8)

    def test_a_batch_equals_its_scans_one_by_one_and_one_dimensional_arrays(self):
        batch = self.h.process(self.ranges)
        for i in range(4):
            one = self.h.process([x[i] for x in self.ranges])
            self.assertEqual(one[0].shape, (541,))
            for l in range(3):
                self.assertTrue(same_bits(batch[l][i], one[l]), f"scan {i}, laser {l}")

    def test_out_in_place_and_into_buffers(self):
        expected = self.h.process(self.ranges)
        buffers = [x.copy() for x in self.ranges]
        result = self.h.process(buffers, out=buffers)
        self.assertTrue(all(r is b for r, b in zip(result, buffers)))
        self.assertTrue(all(same_bits(b, e) for b, e in zip(buffers, expected)))
        outs = [np.empty_like(x) for x in self.ranges]
        self.h.process(tuple(self.ranges), out=outs)
        self.assertTrue(all(same_bits(o, e) for o, e in zip(outs, expected)))

    def test_the_fused_output_is_never_farther_than_a_valid_reading(self):
        fused, report = self.h.process_with_report(self.ranges)
        for x, y in zip(self.ranges, fused):
            valid = np.isfinite(x) & (x >= 0.05) & (x < 29.5)
            self.assertTrue(np.all(y[valid] <= x[valid]))
            self.assertTrue(np.all(y[~np.isfinite(x) & ~np.isnan(x) & (x < 0)] == -np.inf))
        self.assertEqual(report.invalid, 3 * 4 * 4)

    def test_the_lasers_say_what_they_were_given(self):
        self.assertEqual(len(self.h.lasers), 3)
        self.assertAlmostEqual(self.h.lasers[1].yaw, 120 * DEG)
        self.assertEqual(self.h.lasers[2].count, 541)
        self.assertEqual(self.h.count, 541)
        self.assertIn("3 lasers (541, 541, 541 beams) merged into a ring of 720 beams", repr(self.h))
        single = hallucinate.Hallucinator(self.model, **S300)
        self.assertEqual(len(single.lasers), 1)
        self.assertEqual((single.lasers[0].count, single.lasers[0].yaw), (541, 0.0))
        self.assertFalse(single.ring)

    def test_bad_arrays_raise_naming_the_laser(self):
        good = self.ranges
        cases = [
            (good[:2], ValueError, r"^ranges: 2 arrays given; this Hallucinator has 3 lasers$"),
            (good + [good[0]], ValueError, "4 arrays given"),
            (np.stack(good), TypeError, "expected a list of 3 float32 arrays, one per laser, got ndarray"),
            (good[0], TypeError, "one per laser"),
            ([good[0], good[1][:, :540], good[2]], ValueError, r"ranges\[1\]: shape \(4, 540\)"),
            ([good[0], good[1], good[2][:3]], ValueError, r"ranges\[2\]: shape \(3, 541\) but ranges\[0\] \(4, 541\)"),
            ([good[0], good[1][0], good[2]], ValueError, r"ranges\[1\]: shape \(541,\) but ranges\[0\] \(4, 541\)"),
            ([good[0], good[1].astype(np.float64), good[2]], ValueError, r"ranges\[1\]: dtype is float64"),
            ([good[0], good[1][:, ::-1], good[2]], ValueError, r"ranges\[1\]: array is not C-contiguous"),
            ([good[0], None, good[2]], TypeError, r"ranges\[1\]: expected a numpy.ndarray"),
            (None, TypeError, "got NoneType"),
        ]
        for ranges, error, message in cases:
            with self.subTest(message):
                with self.assertRaisesRegex(error, message) as e:
                    self.h.process(ranges)
                self.assertNotIn("\n", str(e.exception))

    def test_outputs_that_alias_another_lasers_arrays_raise_and_write_nothing(self):
        x = [a.copy() for a in self.ranges]
        before = [a.copy() for a in x]
        shared = np.empty_like(x[0])
        cases = [
            ([x[1], x[1], x[2]], ValueError, r"out\[0\]: overlaps ranges\[1\], another laser's input"),
            ([shared, shared, np.empty_like(x[2])], ValueError, r"out\[0\]: overlaps out\[1\]"),
            (x[:2], ValueError, r"out: 2 arrays given"),
            ([x[0], x[1], x[2][:2]], ValueError, r"out\[2\]: shape \(2, 541\) differs from ranges\[2\]'s \(4, 541\)"),
            ([x[0], x[1], None], TypeError, r"out\[2\]: expected a numpy.ndarray of float32, got NoneType"),
            (x[0], TypeError, r"out: expected a list of 3 float32 arrays"),
        ]
        for out, error, message in cases:
            with self.subTest(message):
                with self.assertRaisesRegex(error, message):
                    self.h.process(x, out=out)
                self.assertTrue(all(same_bits(a, b) for a, b in zip(x, before)))
        read_only = x[2].copy()
        read_only.flags.writeable = False
        with self.assertRaisesRegex(ValueError, r"out\[2\]: array is read-only"):
            self.h.process(x, out=[np.empty_like(x[0]), np.empty_like(x[1]), read_only])

    def test_two_threads_at_once_give_the_same_results(self):
        expected = self.h.process(self.ranges)
        results, errors = [], []

        def work():
            try:
                for _ in range(20):
                    results.append(self.h.process(self.ranges))
            except Exception as e:  # reported below
                errors.append(e)
        threads = [threading.Thread(target=work) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(errors, [])
        self.assertEqual(len(results), 40)
        self.assertTrue(all(same_bits(r[l], expected[l]) for r in results for l in range(3)))


@needs_build
class BadLasers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))

    def test_fields_missing_unknown_or_of_the_wrong_type_raise(self):
        no_count = {k: v for k, v in S300.items() if k != "count"}
        cases = [
            ([no_count], TypeError, r"^lasers\[0\]: missing count \(a LaserScan's fields\)$"),
            ([S300, dict(S300, angle_mni=0.0)], TypeError, r"lasers\[1\]: unknown field 'angle_mni'"),
            ([dict(S300, count=541.0)], TypeError, r"lasers\[0\]: count: expected an int, got float"),
            ([dict(S300, count=2 ** 40)], ValueError, r"lasers\[0\]: count = 1099511627776: out of range"),
            ([dict(S300, yaw="left")], TypeError, r"lasers\[0\]: yaw: expected a number, got str"),
            ([S300, [1, 2, 3]], TypeError, r"lasers\[1\]: expected a dict of a LaserScan's fields"),
            (S300, TypeError, "lasers: expected a list of lasers"),
            ("front", TypeError, "lasers: expected a list of lasers"),
            ([dict(S300, x=0.2)], ValueError, r"lasers\[0\]: mounted at x = 0.2, y = 0.0 m: .*not supported"),
            ([S300, hallucinate.Laser(**S300, y=-0.1)], ValueError, r"lasers\[1\]: mounted at x = 0.0, y = -0.1 m"),
        ]
        for lasers, error, message in cases:
            with self.subTest(message):
                with self.assertRaisesRegex(error, message) as e:
                    hallucinate.Hallucinator(self.model, lasers=lasers)
                self.assertNotIn("\n", str(e.exception))
        # numpy numbers are numbers, and x = y = 0 is served.
        h = hallucinate.Hallucinator(self.model, lasers=[dict(S300, count=np.int64(541), yaw=np.float32(0.5), x=0)])
        self.assertEqual(h.lasers[0].count, 541)

    def test_geometry_keywords_and_lasers_together_or_neither(self):
        with self.assertRaisesRegex(TypeError, "not both"):
            hallucinate.Hallucinator(self.model, lasers=COB, count=541)
        with self.assertRaisesRegex(TypeError, r"^Hallucinator: missing angle_min, angle_increment, count, "
                                               r"range_min, range_max \(a LaserScan's fields\), or lasers=\[...\]$"):
            hallucinate.Hallucinator(self.model)
        with self.assertRaisesRegex(TypeError, "missing range_max"):
            hallucinate.Hallucinator(self.model, **{k: v for k, v in S300.items() if k != "range_max"})

    def test_a_point_model_refuses_a_risk_for_several_lasers_too(self):
        with self.assertRaisesRegex(ValueError, "distributional head"):
            hallucinate.Hallucinator(self.model, lasers=COB, risk=0.1)
        with self.assertRaisesRegex(ValueError, "distributional head"):
            hallucinate.Hallucinator(self.model, lasers=COB).process_with_belief(scans_for(COB, 1, seed=9))


if __name__ == "__main__":
    unittest.main()
