"""The module under load: two Python threads at once give the single-thread answers, the GIL is
released while the network computes, and 10^5 calls (good and bad) leak nothing."""
import gc
import math
import os
import sys
import threading
import tracemalloc
import unittest

import numpy as np

import hallucinate
from support import golden, needs_build, same_bits


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


S300 = dict(angle_min=-0.75 * math.pi, angle_increment=0.5 * math.pi / 180, count=541, range_min=0.05,
            range_max=29.5)


@needs_build
class Threads(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))
        cls.front_end = hallucinate.Hallucinator(cls.model, **S300)
        rng = np.random.default_rng(7)
        cls.windows = [rng.uniform(0.2, 20.0, size=(8, 126)).astype(np.float32) for _ in range(2)]
        cls.lasers = [rng.uniform(0.2, 20.0, size=(2, 541)).astype(np.float32) for _ in range(2)]

    def test_two_threads_sharing_one_model_give_the_single_thread_answers(self):
        expected = [(self.model.hallucinate(w), self.front_end.process(s)) for w, s in zip(self.windows, self.lasers)]
        failures = []
        start = threading.Barrier(2)

        def work(t):
            start.wait()
            out = np.empty_like(self.windows[t])
            for i in range(150):
                a = self.model.hallucinate(self.windows[t], out=out)
                b = self.front_end.process(self.lasers[t]) if i % 10 == 0 else expected[t][1]
                if not (same_bits(a, expected[t][0]) and same_bits(b, expected[t][1])):
                    failures.append((t, i))

        threads = [threading.Thread(target=work, args=(t,)) for t in range(2)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        self.assertEqual(failures, [])

    def test_the_gil_is_released_while_the_network_computes(self):
        # A long batch in one thread; this thread counts while it runs. With a long switch interval
        # the worker keeps the GIL from `started` on unless the call releases it, so a call that held
        # it would let this loop count nothing (checked with sorted() on 3e7 ints: 0).
        batch = np.tile(self.windows[0], (250, 1))  # 2000 scans
        started, done = threading.Event(), threading.Event()
        interval = sys.getswitchinterval()
        sys.setswitchinterval(0.5)
        self.addCleanup(sys.setswitchinterval, interval)

        def work():
            started.set()
            self.model.hallucinate(batch)
            done.set()

        worker = threading.Thread(target=work)
        ticks = 0
        worker.start()
        started.wait()
        while not done.is_set():
            ticks += 1
        worker.join()
        self.assertGreater(ticks, 10000)


@needs_build
class Memory(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = hallucinate.load(golden("authors_add_g2.safetensors"))
        cls.front_end = hallucinate.Hallucinator(cls.model, **S300)
        cls.window = np.full(126, 4.0, np.float32)
        cls.laser = np.full(541, 4.0, np.float32)

    def calls(self, n):
        """n calls: new arrays, out=, the front end, and every kind of rejected input."""
        out = np.empty_like(self.window)
        bad = (np.zeros(126), np.zeros(125, np.float32), np.zeros((2, 252), np.float32)[:, ::2], [1.0])
        for i in range(n):
            k = i % 10
            if k < 4:
                self.model.hallucinate(self.window)
            elif k < 6:
                self.model.infer(self.window, out=out)
            elif k == 6 and i % 50 == 6:
                self.front_end.process_with_report(self.laser)
            else:
                try:
                    self.model.hallucinate(bad[i % len(bad)])
                except (ValueError, TypeError):
                    pass

    def test_no_leak_over_100000_calls(self):
        self.calls(2000)  # warm-up: the allocator's arenas, numpy's caches
        before = rss_bytes()
        self.calls(100_000)
        grown = rss_bytes() - before
        # One lost output array per call would be 50 MB; 1 MiB is 10 bytes a call.
        self.assertLess(grown, 1 << 20, f"RSS grew by {grown} bytes")

    def test_no_python_object_is_kept(self):
        # Warm-up under tracing, and a collection before each snapshot: what is measured is what the
        # calls keep alive, not one-off caches nor cyclic garbage (an exception's traceback) that the
        # collector had not yet reached. Without these the growth ranged 1.3-22 KB over 8 runs and
        # failed a fresh-clone CI once; with them 1.8-6.5 KB over 12 runs, and 2.9 MB with four
        # results in ten kept (the check the test exists for).
        tracemalloc.start()
        self.calls(1000)
        gc.collect()
        first = tracemalloc.take_snapshot()
        self.calls(10_000)
        gc.collect()
        second = tracemalloc.take_snapshot()
        tracemalloc.stop()
        grown = sum(s.size_diff for s in second.compare_to(first, "filename"))
        self.assertLess(grown, 16 << 10, f"traced Python memory grew by {grown} bytes")


if __name__ == "__main__":
    unittest.main()
