"""hallucinate.load and Model.infer / Model.hallucinate: PyTorch's numbers, the CLI's bits, batches,
zero copies, and a clear exception for every bad input."""
import os
import tempfile
import unittest

import numpy as np

import hallucinate
from support import (CONFIGS, MAX_RANGE, PARITY_TOLERANCE, cli_on_array, golden, golden_io, needs_build,
                     same_bits)


@needs_build
class Goldens(unittest.TestCase):
    def test_infer_is_pytorch_for_every_table1_config(self):
        for config in CONFIGS:
            with self.subTest(config=config):
                model = hallucinate.load(golden(config + ".safetensors"))
                x, y = golden_io(config)
                self.assertEqual(model.beams, x.shape[1])
                out = model.infer(x.astype(np.float32))
                self.assertLessEqual(np.max(np.abs(out.astype(np.float64) - y)), PARITY_TOLERANCE)

    def test_the_front_end_is_the_cli_bit_for_bit_raw_and_fused(self):
        # The CLI's npy geometry and options; a row of exactly N beams at 0.5 deg is one window.
        for config in CONFIGS:
            weights = golden(config + ".safetensors")
            model = hallucinate.load(weights)
            x, y = golden_io(config)
            metres = (x * MAX_RANGE).astype(np.float32)
            for fusion, mode in (("raw", "raw"), ("conservative", "fused")):
                with self.subTest(config=config, mode=mode):
                    h = hallucinate.Hallucinator.centred(model, model.beams, sanitising="authors_training",
                                                         fusion=fusion)
                    ours = h.process(metres)
                    theirs = cli_on_array(metres, "--weights", weights, "--mode", mode)
                    self.assertTrue(same_bits(ours, theirs), f"max diff {np.max(np.abs(ours - theirs))}")

    def test_hallucinate_is_pytorch_in_metres(self):
        for config in CONFIGS:
            with self.subTest(config=config):
                model = hallucinate.load(golden(config + ".safetensors"))
                x, y = golden_io(config)
                out = model.hallucinate((x * MAX_RANGE).astype(np.float32)) / MAX_RANGE
                self.assertLessEqual(np.max(np.abs(out - y)), PARITY_TOLERANCE)

    def test_the_spec_comes_from_the_metadata(self):
        m = hallucinate.load(golden("paper_none_g1_2.safetensors"))
        self.assertEqual((m.beams, m.skip, m.gamma, m.max_range), (128, "none", "1/2", 30.0))
        self.assertEqual(m.spec, "128 beams, skip none, gamma 1/2")
        self.assertIn("128 beams", repr(m))

    def test_a_bare_state_dict_needs_and_takes_the_flags(self):
        bare = golden("authors_add_g2_nometa.safetensors")
        with self.assertRaisesRegex(ValueError, "do not say how many beams"):
            hallucinate.load(bare)
        m = hallucinate.load(bare, beams=126, skip="add", gamma=2)
        x, y = golden_io("authors_add_g2_nometa")
        self.assertLessEqual(np.max(np.abs(m.infer(x.astype(np.float32)) - y)), PARITY_TOLERANCE)
        with self.assertRaisesRegex(ValueError, "skip = 'sideways'"):
            hallucinate.load(bare, beams=126, skip="sideways", gamma=2)
        with self.assertRaisesRegex(ValueError, "gamma '3'"):
            hallucinate.load(bare, beams=126, skip="add", gamma=3)
        with self.assertRaisesRegex(TypeError, "beams: expected an int"):
            hallucinate.load(bare, beams="126", skip="add", gamma=2)
        with self.assertRaisesRegex(ValueError, "no compiled network for 127 beams"):
            hallucinate.load(bare, beams=127, skip="add", gamma=2)


@needs_build
class Arrays(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))
        x, _ = golden_io("authors_add_g2")
        cls.scans = np.ascontiguousarray(x * MAX_RANGE, dtype=np.float32)

    def test_a_batch_equals_its_scans_one_by_one(self):
        batch = self.model.hallucinate(self.scans)
        for i, row in enumerate(self.scans):
            self.assertTrue(same_bits(batch[i], self.model.hallucinate(row)), f"scan {i}")
        scaled = self.scans / np.float32(MAX_RANGE)
        batch = self.model.infer(scaled)
        for i, row in enumerate(scaled):
            self.assertTrue(same_bits(batch[i], self.model.infer(row)), f"scan {i}")

    def test_out_is_written_in_place_and_returned(self):
        out = np.full_like(self.scans, -1.0)
        result = self.model.hallucinate(self.scans, out=out)
        self.assertIs(result, out)
        self.assertTrue(same_bits(out, self.model.hallucinate(self.scans)))
        # The input itself as out: the network copies each row in before it writes.
        inplace = self.scans.copy()
        self.assertIs(self.model.hallucinate(inplace, out=inplace), inplace)
        self.assertTrue(same_bits(inplace, out))

    def test_no_copy_of_the_input_is_made(self):
        # A view into a bigger buffer is read where it is: change the buffer, the answer changes.
        buffer = np.full((4, self.model.beams), 5.0, dtype=np.float32)
        view = buffer[1:3]
        before = self.model.hallucinate(view)
        buffer[1:3, 40:80] = 1.0
        self.assertFalse(same_bits(before, self.model.hallucinate(view)))
        out = np.empty((2, self.model.beams), np.float32)
        self.assertTrue(np.shares_memory(self.model.hallucinate(view, out=out), out))

    def test_special_values_give_ranges(self):
        x = np.array([np.nan, np.inf, -np.inf, -1.0, 1e30, 0.0, 1e-42, 3.0] * 16, dtype=np.float32)[:126]
        y = self.model.hallucinate(x)
        self.assertTrue(np.all(np.isfinite(y)))
        self.assertTrue(np.all((y >= 0) & (y <= MAX_RANGE)))

    def test_an_empty_batch_is_an_empty_answer(self):
        self.assertEqual(self.model.hallucinate(np.empty((0, 126), np.float32)).shape, (0, 126))

    def test_bad_arrays_raise_and_leave_out_untouched(self):
        n = self.model.beams
        good = self.scans[:2]
        bad = [
            (np.zeros(n), ValueError, "dtype is float64"),
            (np.zeros(n, dtype=">f4"), ValueError, "native byte order"),
            (np.zeros(n, np.float16), ValueError, "dtype is float16"),
            (np.zeros(n - 1, np.float32), ValueError, r"shape \(125,\): the last axis must have 126"),
            (np.zeros((2, n + 2), np.float32), ValueError, r"shape \(2, 128\)"),
            (np.zeros((2, 3, n), np.float32), ValueError, r"shape \(2, 3, 126\)"),
            (np.zeros((), np.float32), ValueError, r"shape \(\)"),
            (np.zeros((2, 2 * n), np.float32)[:, ::2], ValueError, "not C-contiguous"),
            (np.zeros((n, 2), np.float32).T, ValueError, "not C-contiguous"),
            (np.frombuffer(bytes(4 * n + 1), np.float32, n, 1), ValueError, "not aligned"),
            ([4.0] * n, TypeError, "expected a numpy.ndarray"),
            (None, TypeError, "expected a numpy.ndarray"),
        ]
        for x, error, message in bad:
            for method in (self.model.infer, self.model.hallucinate):
                with self.subTest(x=repr(x)[:40], method=method.__name__):
                    with self.assertRaisesRegex(error, message):
                        method(x)
        out = np.full((2, n), 7.0, np.float32)
        bad_out = [
            (np.zeros((3, n), np.float32), "differs from"),
            (np.zeros(n, np.float32), "differs from"),
            (np.zeros((2, n)), "dtype is float64"),
            (np.zeros((2, 2 * n), np.float32)[:, ::2], "not C-contiguous"),
        ]
        for o, message in bad_out:
            with self.subTest(out=message):
                with self.assertRaisesRegex(ValueError, message):
                    self.model.hallucinate(good, out=o)
        readonly = out.copy()
        readonly.flags.writeable = False
        with self.assertRaisesRegex(ValueError, "read-only"):
            self.model.hallucinate(good, out=readonly)
        both = np.zeros((3, n), np.float32)
        with self.assertRaisesRegex(ValueError, "overlaps"):
            self.model.hallucinate(both[:2], out=both[1:])
        # A bad input next to a good out: out keeps what it had.
        with self.assertRaises(ValueError):
            self.model.hallucinate(np.zeros((2, n)), out=out)
        self.assertTrue(np.all(out == 7.0))


    def test_random_arrays_either_work_or_raise_never_crash(self):
        # 2000 arrays of random dtype, rank, shape, strides, byte offset and `out`: each call returns
        # the reference answer or raises ValueError / TypeError, and the process lives on.
        rng = np.random.default_rng(2018)
        n = self.model.beams
        reference = self.model.hallucinate(self.scans)
        dtypes = [np.float32, np.float64, np.float16, np.int32, np.uint8, ">f4", np.complex64, object]
        worked = 0
        for trial in range(2000):
            rows = int(rng.integers(0, 4))
            last = n if rng.random() < 0.6 else int(rng.integers(0, 2 * n))
            shape = [(), (last,), (rows, last), (2, rows, last)][int(rng.integers(0, 4))]
            dtype = dtypes[int(rng.integers(0, len(dtypes)))] if rng.random() < 0.4 else np.float32
            x = np.zeros(shape, dtype=dtype)
            if x.ndim and rng.random() < 0.2:
                x = np.repeat(x, 2, axis=-1)[..., ::2]  # a strided view
            if x.dtype == np.float32 and x.ndim == 2 and x.shape[1] == n and x.flags.c_contiguous:
                x[:] = self.scans[:x.shape[0]]
            out = None
            if rng.random() < 0.3:
                out = np.zeros(shape if rng.random() < 0.7 else (rows + 1, n), np.float32)
            try:
                y = self.model.hallucinate(x, out=out)
            except (ValueError, TypeError):
                continue
            worked += 1
            self.assertEqual(x.dtype, np.float32)
            if x.ndim == 2:
                self.assertTrue(same_bits(y, reference[:x.shape[0]]), f"trial {trial}")
        self.assertGreater(worked, 100)


@needs_build
class Files(unittest.TestCase):
    def test_unreadable_files_are_os_errors_naming_the_path(self):
        with tempfile.TemporaryDirectory() as d:
            missing = os.path.join(d, "missing.safetensors")
            with self.assertRaises(FileNotFoundError) as e:
                hallucinate.load(missing)
            self.assertEqual(e.exception.filename, missing)
            with self.assertRaises(IsADirectoryError):
                hallucinate.load(d)
        with self.assertRaisesRegex(TypeError, "expected str, bytes or os.PathLike"):
            hallucinate.load(126)

    def test_a_path_object_loads(self):
        import pathlib
        self.assertEqual(hallucinate.load(pathlib.Path(golden("paper_add_g2.safetensors"))).beams, 128)

    def test_damaged_files_are_value_errors_saying_what_is_wrong(self):
        with open(golden("authors_add_g2.safetensors"), "rb") as f:
            good = f.read()
        cases = [
            (b"", "safetensors"),
            (good[:100], "truncated|past the end"),
            (good[:-7], "truncated|past the end|checksum|crc"),
            (good[:200] + bytes([good[200] ^ 0x55]) + good[201:], "checksum|crc|JSON|json|header"),
            (b"not weights at all, just text\n" * 10, "safetensors|header"),
        ]
        with tempfile.TemporaryDirectory() as d:
            for i, (data, message) in enumerate(cases):
                path = os.path.join(d, f"bad{i}.safetensors")
                with open(path, "wb") as f:
                    f.write(data)
                with self.subTest(case=i):
                    with self.assertRaisesRegex(ValueError, message) as e:
                        hallucinate.load(path)
                    self.assertIn(path, str(e.exception))
                    self.assertNotIn("\n", str(e.exception))


if __name__ == "__main__":
    unittest.main()
