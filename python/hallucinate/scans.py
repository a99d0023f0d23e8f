"""Laser scans from files into float32 arrays: the authors' text format and CARMEN logs.

The parsers of the CLI (include/hallucinate/formats/) in Python, for notebooks and the bag tool;
ranges keep their special values (nan, inf, -inf, a driver's sentinel) for the front end to sanitise.
"""
import gzip
import math
import os
from dataclasses import dataclass, field
from typing import Any, Tuple

import numpy as np

from . import Hallucinator, Model, carmen_logs

__all__ = ["read_text", "CarmenScans", "read_carmen", "flaser_geometry", "carmen_hallucinator"]


def _open_text(path):
    return gzip.open(path, "rt") if str(path).endswith(".gz") else open(path, "r")


def read_text(path: str) -> np.ndarray:
    """The authors' format: one scan per line, whitespace-separated metres, blank and '#' lines
    skipped. A float32 array [scans, beams]; ValueError naming the line if a scan has another beam
    count than the first, or a range is not a number."""
    rows = []
    with _open_text(path) as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            try:
                row = [float(v) for v in line.split()]
            except ValueError as e:
                raise ValueError(f"{path}: line {number}: {e}") from None
            if rows and len(row) != len(rows[0]):
                raise ValueError(f"{path}: line {number}: {len(row)} ranges, but the first scan has {len(rows[0])}")
            rows.append(row)
    return np.array(rows, dtype=np.float32).reshape(len(rows), len(rows[0]) if rows else 0)


@dataclass
class CarmenScans:
    """The FLASER records of a CARMEN log."""
    ranges: np.ndarray                          # float32 [scans, beams] [m]
    timestamps: np.ndarray                      # float64 [scans]: each record's ipc timestamp [s]
    poses: np.ndarray                           # float64 [scans, 3]: laser pose x, y, theta
    name: str = ""                              # the file's name, which names its sentinels
    lines: list = field(default_factory=list)   # the record's line number in the file (1-based)


def read_carmen(path: str) -> "CarmenScans":
    """Every FLASER record of a CARMEN log (plain or .gz): `FLASER n r1 .. rn x y theta odom_x odom_y
    odom_theta timestamp host logger_timestamp`. ValueError naming the line for a malformed record."""
    ranges, stamps, poses, lines = [], [], [], []
    with _open_text(path) as f:
        for number, line in enumerate(f, 1):
            if not line.startswith("FLASER"):
                continue
            fields = line.split()
            try:
                n = int(fields[1])
                if len(fields) < 2 + n + 9:
                    raise ValueError(f"{len(fields) - 2} fields after the count, {n + 9} needed")
                row = [float(v) for v in fields[2:2 + n]]
                pose = [float(v) for v in fields[2 + n:5 + n]]
                stamp = float(fields[8 + n])
            except (ValueError, IndexError) as e:
                raise ValueError(f"{path}: line {number}: malformed FLASER record: {e}") from None
            if ranges and n != len(ranges[0]):
                raise ValueError(f"{path}: line {number}: {n} beams, but the first record has {len(ranges[0])}")
            ranges.append(row), poses.append(pose), stamps.append(stamp), lines.append(number)
    beams = len(ranges[0]) if ranges else 0
    return CarmenScans(np.array(ranges, np.float32).reshape(len(ranges), beams), np.array(stamps, np.float64),
                       np.array(poses, np.float64).reshape(len(poses), 3), os.path.basename(str(path)), lines)


def flaser_geometry(count: int) -> Tuple[float, float, float]:
    """(angle_min, angle_increment, angle_max) [rad] of a FLASER record of `count` beams: from -90 deg,
    1 deg for 180/181 beams, 0.5 deg for 360/361 (as formats::flaser_geometry)."""
    if count in (180, 181):
        step = 1.0 * math.pi / 180.0
    elif count in (360, 361):
        step = 0.5 * math.pi / 180.0
    else:
        raise ValueError(f"FLASER with {count} beams: only 180/181 (1 deg) and 360/361 (0.5 deg) have a known geometry")
    return -0.5 * math.pi, step, -0.5 * math.pi + (count - 1) * step


def log_sentinels(name: str) -> Tuple[float, ...]:
    """The "no return" codes of a known real log, by file name ('aces.log.gz' -> (50.0,)); () if unknown."""
    base = os.path.basename(str(name))
    for log, (_, sentinels) in carmen_logs.items():
        if base == log or base.startswith(log + "."):
            return tuple(sentinels)
    return ()


def carmen_hallucinator(model: Model, scans: CarmenScans, max_range: float = 30.0, **options: Any) -> Hallucinator:
    """A Hallucinator for a CARMEN log's records, configured as the CLI's `--format carmen`: FLASER
    geometry, range_max `max_range` (the CLI's --max-range), REP 117 plus the known log's sentinels."""
    angle_min, step, angle_max = flaser_geometry(scans.ranges.shape[1])
    options.setdefault("no_return_at", log_sentinels(scans.name))
    return Hallucinator(model, angle_min=angle_min, angle_increment=step, count=scans.ranges.shape[1],
                        range_min=0.0, range_max=max_range, angle_max=angle_max, **options)
