#!/usr/bin/python3
"""Adds (or refreshes) the crc32 integrity checksum of an existing .safetensors file, keeping every
tensor byte and every other header entry as it is: the data section is copied verbatim, the header is
re-serialised compactly with the "crc32" metadata entry set (appended if absent), and the result is
checked before it replaces the file (tensors bit-identical, metadata identical but for crc32, the
checksum verifies). The checksum is hallucinate_ref.safetensors_io's (the C++ loader's): zlib.crc32 of
the whole file with the 8 value characters read as '0'.

    /usr/bin/python3 python/add_checksum.py weights/default.safetensors [-o OUT]
"""
import argparse
import json
import os
import struct
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hallucinate_ref import load_file  # noqa: E402
from hallucinate_ref.safetensors_io import CHECKSUM_KEY, seal, verify  # noqa: E402


def no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    if len(keys) != len(set(keys)):
        raise SystemExit("add_checksum: the header has a duplicated key; refusing to rewrite it")
    return dict(pairs)


def with_checksum(data):
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n], object_pairs_hook=no_duplicates)
    meta = header.get("__metadata__")
    if meta is None:  # a bare file: the metadata goes first, as save_file writes it
        header = {"__metadata__": {}, **header}
        meta = header["__metadata__"]
    meta[CHECKSUM_KEY] = "00000000"  # keeps its place if already there, else appended
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    return seal(struct.pack("<Q", len(text)) + text + data[8 + n:])


def bits(t):
    t = t.reshape(-1).contiguous()
    return t.view(torch.uint8) if t.dtype != torch.bool else t.to(torch.uint8)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("file")
    p.add_argument("-o", "--out", help="write here instead of replacing FILE")
    a = p.parse_args()
    with open(a.file, "rb") as f:
        old = f.read()
    new = with_checksum(old)
    # The checks: the same data section byte for byte, the same tensors bit for bit, the same
    # metadata but for crc32, and a checksum that verifies.
    (n_old,) = struct.unpack("<Q", old[:8])
    (n_new,) = struct.unpack("<Q", new[:8])
    assert old[8 + n_old:] == new[8 + n_new:], "data section changed"
    out = a.out or a.file
    tmp = out + ".tmp"
    with open(tmp, "wb") as f:
        f.write(new)
    try:
        t_old, m_old = load_file(a.file, verify_checksum=False)
        t_new, m_new = load_file(tmp)  # verifies the checksum
        verify(new)
        assert t_old.keys() == t_new.keys(), "tensor names changed"
        for k in t_old:
            assert t_old[k].dtype == t_new[k].dtype and t_old[k].shape == t_new[k].shape, k
            assert torch.equal(bits(t_old[k]), bits(t_new[k])), k + " changed"
        m_old.pop(CHECKSUM_KEY, None)
        crc = m_new.pop(CHECKSUM_KEY)
        assert m_old == m_new, "metadata changed"
    except BaseException:
        os.remove(tmp)
        raise
    os.replace(tmp, out)
    print(f"{out}: crc32 {crc}, {len(t_new)} tensors bit-identical, {len(m_new)} other metadata entries unchanged, "
          f"{len(new)} bytes (was {len(old)})")


if __name__ == "__main__":
    main()
