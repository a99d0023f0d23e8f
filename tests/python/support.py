"""What the Python tests share: the build's paths (from ctest's environment), the goldens, the CLI."""
import json
import os
import struct
import subprocess
import tempfile
import unittest

import numpy as np

GOLDEN_DIR = os.environ.get("HALLUCINATE_GOLDEN_DIR", "")
CLI = os.environ.get("HALLUCINATE_CLI", "")
SIM = os.environ.get("HALLUCINATE_SIM", "")
SOURCE_DIR = os.environ.get("HALLUCINATE_SOURCE_DIR", "")
SHARED_DIR = os.environ.get("HALLUCINATE_SHARED_DIR", "")
REAL_LOGS = os.path.join(SHARED_DIR, "data", "real-scans")

# The 16 Table I goldens python/make_goldens.py writes: PyTorch outputs for random weights.
CONFIGS = [f"{shape}_{skip}_g{g}" for shape in ("authors", "paper") for skip in ("add", "none")
           for g in ("1_2", "1", "2", "4")]
MAX_RANGE = 30.0  # the goldens' metadata
PARITY_TOLERANCE = 1e-5  # the core's float parity with PyTorch (tests/core/parity_test.cpp)


def golden(name):
    return os.path.join(GOLDEN_DIR, name)


def read_tensors(path):
    """A safetensors file's F32/F64 tensors as numpy arrays (numpy only, no torch)."""
    with open(path, "rb") as f:
        data = f.read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n])
    header.pop("__metadata__", None)
    out = {}
    for name, info in header.items():
        dtype = {"F32": "<f4", "F64": "<f8"}.get(info["dtype"])
        if dtype is None:
            continue
        begin, end = info["data_offsets"]
        out[name] = np.frombuffer(data[8 + n + begin:8 + n + end], dtype=dtype).reshape(info["shape"])
    return out


def golden_io(config):
    t = read_tensors(golden(config + ".io.safetensors"))
    return t["inputs"], t["outputs"]


def save_npy(path, array):
    np.save(path, np.ascontiguousarray(array, dtype=np.float32))


def run_cli(*args):
    """The CLI's exit status, stdout and stderr."""
    p = subprocess.run([CLI, *args], capture_output=True)
    return p.returncode, p.stdout, p.stderr.decode()


def cli_on_array(ranges, *flags):
    """The CLI on a float32 [scans, beams] array through npy files: its output array, bit for bit."""
    with tempfile.TemporaryDirectory() as d:
        src, dst = os.path.join(d, "in.npy"), os.path.join(d, "out.npy")
        save_npy(src, ranges)
        status, _, err = run_cli(*flags, "-o", dst, src)
        if status != 0:
            raise AssertionError(f"hallucinate {' '.join(flags)} failed ({status}): {err}")
        return np.load(dst)


def same_bits(a, b):
    """Equal as float32 bit patterns (NaN payloads included), and of the same shape."""
    a, b = np.asarray(a, np.float32), np.asarray(b, np.float32)
    return a.shape == b.shape and np.array_equal(a.view(np.uint32), b.view(np.uint32))


def needs_build(test):
    missing = [n for n, v in (("HALLUCINATE_GOLDEN_DIR", GOLDEN_DIR), ("HALLUCINATE_CLI", CLI)) if not v]
    return unittest.skipIf(missing, f"run through ctest: {', '.join(missing)} not set")(test)
