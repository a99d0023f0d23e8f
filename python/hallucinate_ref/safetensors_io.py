"""A minimal safetensors writer and reader (Debian 12 ships no python3-safetensors). The bytes are the
format's: u64 little-endian header length, JSON header (padded with spaces to 8 bytes), raw data.
save_file(tensors) with no metadata writes what safetensors.torch.save_file(state_dict) writes.

Integrity checksum: with metadata (and unless checksum=False) save_file adds the entry "crc32", 8
lowercase hex digits, the zlib.crc32 of the WHOLE file with those 8 characters read as '0' (written as
"00000000", then patched in place). The C++ loader verifies it when present (io/metadata.hpp), and so
does load_file here."""
import json
import struct
import zlib

import numpy as np
import torch

_DTYPES = {torch.float32: "F32", torch.float64: "F64", torch.float16: "F16", torch.bfloat16: "BF16",
           torch.int64: "I64", torch.int32: "I32", torch.int16: "I16", torch.int8: "I8", torch.uint8: "U8",
           torch.bool: "BOOL"}
_NUMPY = {"F32": np.float32, "F64": np.float64, "F16": np.float16, "I64": np.int64, "I32": np.int32,
          "I16": np.int16, "I8": np.int8, "U8": np.uint8, "BOOL": np.bool_}


CHECKSUM_KEY = "crc32"
_PLACEHOLDER = b'"crc32":"00000000"'


def file_crc32(data, at):
    """The CRC-32 of the file bytes with the 8 bytes at `at` read as '0'."""
    crc = zlib.crc32(data[:at])
    crc = zlib.crc32(b"00000000", crc)
    return zlib.crc32(data[at + 8:], crc) & 0xFFFFFFFF


def _checksum_value_offset(data):
    """(offset of the 8 value characters, value text) of the single crc32 entry, or (None, None)."""
    (n,) = struct.unpack("<Q", data[:8])
    meta = json.loads(data[8:8 + n]).get("__metadata__", {})
    if CHECKSUM_KEY not in meta:
        return None, None
    header = data[8:8 + n]
    # The exact bytes '"crc32":"' cannot occur inside a JSON string (its quotes would be escaped).
    key = b'"crc32":"'
    if header.count(key) != 1:
        raise ValueError("the crc32 entry is not written plainly once in the header")
    return 8 + header.index(key) + len(key), meta[CHECKSUM_KEY]


def seal(data):
    """The file bytes with its crc32 entry (8 characters, e.g. "00000000") set to the file's CRC."""
    data = bytearray(data)
    at, value = _checksum_value_offset(bytes(data))
    if at is None or len(value) != 8 or data[at + 8:at + 9] != b'"':
        raise ValueError("no crc32 metadata entry of 8 characters to seal")
    data[at:at + 8] = b"%08x" % file_crc32(bytes(data), at)
    return bytes(data)


def verify(data):
    """Raises ValueError if the file carries a crc32 entry that is malformed or does not match."""
    at, value = _checksum_value_offset(data)
    if at is None:
        return
    if len(value) != 8 or any(c not in "0123456789abcdef" for c in value) or data[at:at + 8].decode() != value:
        raise ValueError(f"metadata 'crc32' = '{value}' is not 8 lowercase hex digits")
    actual = file_crc32(data, at)
    if actual != int(value, 16):
        raise ValueError(f"weights file checksum mismatch: crc32 says {value}, the file gives {actual:08x} "
                         "(the file is damaged)")


def save_file(tensors, path, metadata=None, checksum=True):
    """Writes a safetensors file; with metadata and checksum (the default) it carries the crc32 entry
    (any crc32 value in `metadata` is replaced). checksum=False writes no crc32 entry."""
    header, chunks, offset = {}, [], 0
    if metadata:
        meta = {str(k): str(v) for k, v in metadata.items() if str(k) != CHECKSUM_KEY}
        if checksum:
            meta[CHECKSUM_KEY] = "00000000"
        if meta:
            header["__metadata__"] = meta
    for name in sorted(tensors):
        t = tensors[name].detach().contiguous().cpu()
        if t.dtype == torch.bfloat16:
            raw = t.view(torch.int16).numpy().astype("<i2").tobytes()
        else:
            raw = t.numpy().astype(t.numpy().dtype.newbyteorder("<")).tobytes()
        header[name] = {"dtype": _DTYPES[t.dtype], "shape": list(t.shape),
                        "data_offsets": [offset, offset + len(raw)]}
        chunks.append(raw)
        offset += len(raw)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    data = struct.pack("<Q", len(text)) + text + b"".join(chunks)
    if CHECKSUM_KEY in header.get("__metadata__", {}):
        data = seal(data)
    with open(path, "wb") as f:
        f.write(data)


def load_file(path, verify_checksum=True):
    """Returns (tensors, metadata). A crc32 entry is verified (ValueError if the file is damaged)
    unless verify_checksum=False."""
    with open(path, "rb") as f:
        data = f.read()
    if verify_checksum:
        verify(data)
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n])
    metadata = header.pop("__metadata__", {})
    base = 8 + n
    tensors = {}
    for name, info in header.items():
        begin, end = info["data_offsets"]
        dtype = info["dtype"]
        if dtype == "BF16":
            raw = np.frombuffer(data[base + begin:base + end], dtype="<i2").copy()
            t = torch.from_numpy(raw).view(torch.bfloat16)
        else:
            arr = np.frombuffer(data[base + begin:base + end], dtype=np.dtype(_NUMPY[dtype]).newbyteorder("<"))
            t = torch.from_numpy(arr.astype(_NUMPY[dtype]).copy())
        tensors[name] = t.reshape(info["shape"])
    return tensors, metadata
