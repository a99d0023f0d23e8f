#!/usr/bin/env python3
"""Writes the committed seed corpora under corpus/ (run once; the output is committed).

Seeds are small on purpose: a tiny network's whole files, and the default network's JSON header alone
(the safetensors harness's odd mode appends the data section itself). No torch needed."""
import gzip
import json
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def safetensors(tensors, metadata):
    """tensors: list of (name, dtype, shape, raw bytes) -> file bytes, offsets in list order."""
    header, data = {}, b""
    if metadata is not None:
        header["__metadata__"] = metadata
    for name, dtype, shape, raw in tensors:
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(raw)]}
        data += raw
    text = json.dumps(header, separators=(",", ":")).encode()
    return struct.pack("<Q", len(text)) + text + data


def pack(dtype, values):
    if dtype == "F32":
        return struct.pack("<%df" % len(values), *values)
    if dtype == "F64":
        return struct.pack("<%dd" % len(values), *values)
    if dtype == "F16":
        return struct.pack("<%de" % len(values), *values)
    if dtype == "BF16":  # top half of the float32 bits
        return b"".join(struct.pack("<f", v)[2:] for v in values)
    raise ValueError(dtype)


def network_tensors(layers, dtype):
    """layers: list of (weight shape, out channels); the authors' state_dict key names."""
    out = []
    for l, (shape, channels) in enumerate(layers):
        n = math.prod(shape)
        out.append(("convs.%d.weight" % l, dtype, shape, pack(dtype, [0.1 * ((i * 7) % 5 - 2) for i in range(n)])))
        out.append(("convs.%d.bias" % l, dtype, [channels], pack(dtype, [0.05] * channels)))
        out.append(("bns.%d.weight" % l, dtype, [channels], pack(dtype, [1.0] * channels)))
        out.append(("bns.%d.bias" % l, dtype, [channels], pack(dtype, [0.0] * channels)))
        out.append(("bns.%d.running_mean" % l, dtype, [channels], pack(dtype, [0.01] * channels)))
        out.append(("bns.%d.running_var" % l, dtype, [channels], pack(dtype, [0.9] * channels)))
        out.append(("bns.%d.num_batches_tracked" % l, "I64", [], struct.pack("<q", 100)))
    return out


TINY = [([2, 1, 5], 2), ([2, 1, 5], 1)]  # the harness's TinySpec: N = 8, one encoder layer
TINY_META = {"beams": "8", "channels": "2", "kernel": "5", "stride": "2", "encoder_padding": "2",
             "decoder_padding": "2", "output_padding": "1", "skip": "add", "gamma": "2", "max_range": "30.0",
             "bn_eps": "1e-05"}
CH = [16, 32, 64, 128]
DEFAULT = [([CH[0], 1, 5], CH[0]), ([CH[1], CH[0], 5], CH[1]), ([CH[2], CH[1], 5], CH[2]), ([CH[3], CH[2], 5], CH[3]),
           ([CH[3], CH[2], 5], CH[2]), ([CH[2], CH[1], 5], CH[1]), ([CH[1], CH[0], 5], CH[0]), ([CH[0], 1, 5], 1)]
DEFAULT_META = {"beams": "126", "channels": "16,32,64,128", "kernel": "5", "stride": "2",
                "encoder_padding": "3,2,2,2", "decoder_padding": "2,2,2,3", "output_padding": "1,1,1,1",
                "skip": "add", "gamma": "2", "max_range": "30.0", "bn_eps": "1e-05", "provenance": "seed"}


def write(harness, name, data):
    d = os.path.join(HERE, "corpus", harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def main():
    raw = b"\x00"  # the safetensors harness's mode byte: whole file
    for dtype in ("F32", "F64", "F16", "BF16"):
        write("safetensors", "tiny_%s" % dtype.lower(), raw + safetensors(network_tensors(TINY, dtype), TINY_META))
    write("safetensors", "tiny_no_metadata", raw + safetensors(network_tensors(TINY, "F32"), None))
    write("safetensors", "empty_header", raw + struct.pack("<Q", 2) + b"{}")
    # Raw JSON text (escapes as written): \\u escapes in names, keys and values, upper- and lower-case
    # hex, 1- to 4-byte UTF-8, a surrogate pair and a lone surrogate; unknown keys holding numbers,
    # literals and nested values.
    escaped = ('{"__metadata__":{"k\\u00E9y\\n":"v\\u0041\\u00e9\\u4E2d\\ud83d\\ude00\\ud800x\\t\\/\\"",'
               '"max_range":"3\\u0030.0"},'
               '"convs.0.\\u0077eight":{"dtype":"F32","shape":[1],"data_offsets":[0,4],'
               '"x":[-1.5e+3,0.25,7E-2,0,true,false,null,{"a":[[]],"b":{}}]}}')
    write("safetensors", "escapes_and_values", raw + struct.pack("<Q", len(escaped)) + escaped.encode() + pack("F32", [1.0]))
    # One tensor of every dtype, F16 with its infinity, NaN and a subnormal (the view reads them all).
    every = [("t_" + d, d, [2], raw_bytes) for d, raw_bytes in (
        ("F64", pack("F64", [1.5, -2.0])), ("F32", pack("F32", [1.5, -2.0])), ("BF16", pack("BF16", [1.5, -2.0])),
        ("F16", struct.pack("<HH", 0x7C00, 0x7E00)), ("I64", struct.pack("<qq", -5, 7)),
        ("I32", struct.pack("<ii", -5, 7)), ("I16", struct.pack("<hh", -5, 7)), ("I8", struct.pack("<bb", -5, 7)),
        ("U64", struct.pack("<QQ", 5, 7)), ("U32", struct.pack("<II", 5, 7)), ("U16", struct.pack("<HH", 5, 7)),
        ("U8", bytes([5, 7])), ("BOOL", bytes([0, 1])))]
    every.append(("t_F16_subnormal", "F16", [1], struct.pack("<H", 0x0001)))
    write("safetensors", "every_dtype", raw + safetensors(every, {"note": "not a network"}))
    header_only = lambda text: raw + struct.pack("<Q", len(text)) + text.encode()
    write("safetensors", "rank_9", header_only('{"t":{"dtype":"U8","shape":[1,1,1,1,1,1,1,1,1],"data_offsets":[0,1]}}'))
    write("safetensors", "shape_overflow",
          header_only('{"t":{"dtype":"F32","shape":[4294967296,4294967296,16],"data_offsets":[0,4]}}'))
    write("safetensors", "two_metadata", header_only('{"__metadata__":{},"__metadata__":{}}'))
    # Valid tiny files whose folded BatchNorm overflows float: in the bias, and (bias 0) in a weight.
    for name, conv_bias in (("tiny_fold_bias_overflow", 1.0), ("tiny_fold_weight_overflow", 0.0)):
        tensors = network_tensors(TINY, "F32")
        def replace(key, values):
            i = [t[0] for t in tensors].index(key)
            tensors[i] = (key, "F32", tensors[i][2], pack("F32", values))
        replace("convs.0.bias", [conv_bias] * 2)
        replace("bns.0.weight", [3e38] * 2)
        replace("bns.0.bias", [0.0] * 2)
        replace("bns.0.running_mean", [0.0] * 2)
        replace("bns.0.running_var", [0.0] * 2)
        write("safetensors", name, raw + safetensors(tensors, dict(TINY_META, bn_eps="1e-30")))
    default = safetensors(network_tensors(DEFAULT, "F32"), DEFAULT_META)
    (length,) = struct.unpack("<Q", default[:8])
    write("safetensors", "default_header", b"\x01" + default[8:8 + length])

    specials = [0.0, 0.25, 1.0, float("nan"), float("inf"), -float("inf"), -1.0, 1e-45, 1.17549435e-38, 3.4e38]
    scans = {
        "ramp": [i / 126 for i in range(126)],
        "zeros": [0.0] * 126,
        "specials": [specials[i % len(specials)] for i in range(126)],
        "ranges_0_30": [30.0 * i / 126 for i in range(126)],
    }
    for mode, tag in ((0, "ordinary"), (1, "extreme"), (0x80, "ordinary_metres"), (0x81, "extreme_metres")):
        for name, values in scans.items():
            write("infer", "%s_%s" % (tag, name), bytes([mode]) + struct.pack("<126f", *values))

    # Text scans: blank and comment lines, CRLF, specials, and a ragged file (second scan shorter).
    write("scan_text", "good", b"\x00# two scans\n0.5 1.0 nan inf -inf 2.5 +3 1e-3\n\n1 2 3 4 5 6 7 8\r\n")
    write("scan_text", "ragged", b"\x00" + b"1 2 3 4\n1 2 3\n")
    write("scan_text", "expects_4", b"\x04" + b"1 2 3 4\n0x1 2 3 4\n")
    write("scan_text", "authors_126", b"\x00" + (" ".join("%.3f" % (0.2 * i) for i in range(126)) + "\n").encode())

    # CARMEN: the head of each real log (comments, PARAM, ODOM and the first two FLASER records).
    logs = os.path.join(HERE, "..", "..", "..", "shared", "data", "real-scans")
    for name in ("aces", "csail", "freiburg-101", "orebro"):
        path = os.path.join(logs, name + ".log.gz")
        if not os.path.exists(path):
            continue
        kept, flaser = [], 0
        with gzip.open(path, "rb") as f:
            for line in f:
                if line.startswith(b"FLASER"):
                    flaser += 1
                elif len(kept) >= 6:
                    continue
                kept.append(line)
                if flaser == 2:
                    break
        write("carmen", name, b"".join(kept))
    write("carmen", "short_record", b"FLASER 3 1.0 2.0 3.0 0 0 0 0 0 0 12.5 host 12.6\nFLASER 2 1.0\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
