"""hallucinate: the obstacles a 2D laser misses, from Python.

The network of *Hallucinating Robots* (Lundell, Verdoja, Kyrki, IROS 2018), run by the library's C++
core on numpy arrays without copies:

    import numpy as np, hallucinate
    model = hallucinate.load("weights/default.safetensors")      # the spec comes from the file
    ranges = np.full((32, model.beams), 4.0, dtype=np.float32)   # 32 scans of N beams at 0.5 deg [m]
    obstacles = model.hallucinate(ranges)                        # [32, N] metres, the GIL released
    h = hallucinate.Hallucinator(model, angle_min=-2.356, angle_increment=0.00873,
                                 count=541, range_min=0.05, range_max=29.5)
    fused = h.process(np.full(541, np.inf, dtype=np.float32))   # the same angles out
    s300 = dict(angle_min=-2.356, angle_increment=0.00873, count=541, range_min=0.05, range_max=29.5)
    ring = hallucinate.Hallucinator(model, lasers=[dict(s300, yaw=0.0), dict(s300, yaw=2.094),
                                                   dict(s300, yaw=-2.094)])    # three lasers, one ring
    front, left, right = ring.process([a, b, c])   # a, b, c: each laser's ranges; its own geometry out

Inputs must be float32, C-contiguous, of shape [N] or [scans, N]; anything else raises ValueError
(TypeError for a non-array). Unreadable weights raise OSError, unfit ones ValueError.

Submodules: hallucinate.bag (ROS 1 bags: ``python3 -m hallucinate.bag IN.bag OUT.bag``),
hallucinate.recording (a bag of a drive as a fine-tuning recording: ``python3 -m hallucinate.recording``),
hallucinate.scans (the authors' text format and CARMEN logs into arrays), hallucinate.sim (the
simulator's splits and demo scenes), hallucinate.evaluate (the paper's RMSLE, as hallucinate-eval),
hallucinate.benchmark (``python3 -m hallucinate.benchmark``: the Python call against C++).
"""
import dataclasses
import math
from typing import Optional

from ._core import Model, Report, carmen_logs, load
from ._core import Hallucinator as _CoreHallucinator

__all__ = ["load", "Model", "Hallucinator", "Laser", "Report", "carmen_logs"]


@dataclasses.dataclass(frozen=True)
class Laser:
    """One laser on the robot, for ``Hallucinator(model, lasers=[...])``: a LaserScan's fields and the
    yaw [rad] of its zero angle in the robot frame (counter-clockwise, 0 along +x). A dict with the
    same keys does as well.

    x and y [m] are the mounting position. Lasers are merged by angle only, as if all sat at the robot
    centre, so a Hallucinator refuses any x or y but 0 with ValueError rather than ignore it.
    """
    angle_min: float
    angle_increment: float
    count: int
    range_min: float
    range_max: float
    angle_max: Optional[float] = None  # default: angle_min + (count - 1) * angle_increment
    yaw: float = 0.0
    x: float = 0.0
    y: float = 0.0

    @classmethod
    def from_scan(cls, msg, yaw=0.0, x=0.0, y=0.0):
        """The geometry of a sensor_msgs/LaserScan (or anything with its fields), mounted at ``yaw``."""
        return cls(angle_min=msg.angle_min, angle_increment=msg.angle_increment, count=len(msg.ranges),
                   range_min=msg.range_min, range_max=msg.range_max, angle_max=msg.angle_max, yaw=yaw, x=x, y=y)


class Hallucinator(_CoreHallucinator):
    """The LaserScan front end for one laser's geometry, or for up to 3 lasers merged into one ring.

    Configured from a LaserScan's fields; ``process(ranges)`` sanitises (REP 117 by default, or the
    authors' training preset), resamples to the model's 0.5 deg, runs blended windows and fuses
    ``min(laser, hallucinated)``, giving ``count`` ranges of the same angles.

    Several lasers: ``lasers=[Laser(...) or dict(angle_min=..., ..., yaw=...), ...]`` instead of the
    geometry keywords merges them into one 360 deg ring (ring beam 0 at ``ring_start``; ``ring`` is
    then True unless given): every ring beam takes the nearest of the beams overlapping it, the
    network runs round the ring, and ``process([ranges_0, ranges_1, ...])`` gives a list of one array
    per laser, each in its own laser's geometry.

    Keyword arguments (all but the geometry have the C++ defaults of ``scan::Options``):
      angle_min, angle_increment [rad], count, range_min, range_max [m], angle_max (default
      angle_min + (count - 1) * angle_increment); or lasers (a list of 1 to 3 Laser or dicts);
      sanitising: 'rep117' | 'authors_training'; no_return_at: a driver's no-return codes [m];
      sentinel_tolerance [m]; nan, below_range_min: 'no_return' | 'too_close';
      fusion: 'conservative' | 'raw'; invalid_beams: 'keep_input' | 'finite';
      overlap (beams, -1: half a window); align_windows; ring (a 360 deg laser); ring_start [rad];
      unseen: 'no_return' | 'too_close'; horizon [m] (0: min(range_max, max_range));
      risk (distributional models: the level a of the fused range r_a, P(obstacle nearer) = a;
      by default the model's default_risk, the file's chosen level, else 0.5, the median); far
      ((D, B) or 'D:B': a beam whose r_risk reaches D metres or beyond fuses r at the level B >= risk;
      'off': one level everywhere; by default the model's default_far when no risk is given, else
      off); within_distance [m] (for process_with_belief's probability);
      calibrated_risk (default True: risk, and the probability, read through the file's
      risk_calibration, Model.risk_calibration; False: the belief's own levels).

    Raises ValueError for a geometry or option it cannot serve, with the C++ message (TypeError for
    a missing field or one of the wrong type).
    """

    @classmethod
    def from_scan(cls, model, msg, **options):
        """Configured from a sensor_msgs/LaserScan (or anything with its fields)."""
        return cls(model, angle_min=msg.angle_min, angle_increment=msg.angle_increment,
                   count=len(msg.ranges), range_min=msg.range_min, range_max=msg.range_max,
                   angle_max=msg.angle_max, **options)

    @classmethod
    def centred(cls, model, count, resolution_deg=0.5, range_max=30.0, **options):
        """``count`` beams centred on forward, counter-clockwise, ``resolution_deg`` apart, range_min 0:
        the geometry the CLI gives text and npy scans (with its ``--resolution`` and ``--max-range``).
        The CLI's own options are ``sanitising='authors_training'`` and fusion 'conservative' or 'raw'."""
        increment = resolution_deg * (math.pi / 180.0)
        return cls(model, angle_min=-0.5 * (count - 1) * increment, angle_increment=increment, count=count,
                   range_min=0.0, range_max=range_max, angle_max=0.5 * (count - 1) * increment, **options)

    @property
    def lasers(self):
        """The lasers it was configured with, as Laser (one, at yaw 0, for the geometry keywords)."""
        return tuple(Laser(**fields) for fields in self._lasers)

    def process(self, ranges, out=None):
        """float32 [count] or [scans, count] in metres; the same shape out (into ``out`` if given,
        which may be ``ranges`` itself). The GIL is released while it computes.

        Configured with ``lasers=[...]``: ``ranges`` is a list of one such array per laser (the same
        number of scans in each), and so is the result (and ``out``: each may be its own laser's
        ranges, but may not overlap another laser's arrays)."""
        return self._process(ranges, out)[0]

    def process_with_report(self, ranges, out=None):
        """As process(), and the Report of the input beams' states (summed over the scans and lasers)."""
        return self._process(ranges, out)

    def process_with_belief(self, ranges):
        """A distributional model (``model.head != 'point'``): (fused, spread, p_within, report) for
        float32 [count] or [scans, count] ranges: the fused r_a, each beam's spread [m] (the belief's
        standard deviation) and P(an obstacle nearer than ``within_distance``). With ``lasers=[...]``
        each of the three is a list of one array per laser."""
        return self._process_belief(ranges)

    def process_with_grid(self, ranges):
        """(fused, grid_input, grid_output, report): as process_with_report(), and the lasers merged on
        the model's grid, float32 [grid_beams] or [scans, grid_beams]: what the network read (range /
        max_range, 1 for no return or an unseen beam) and its blended output [m]. Grid beam j points at
        ``grid_start + j * grid_increment`` in the robot frame (a ring: all the way round)."""
        return self._process_grid(ranges)

    def __repr__(self):
        if self._several:
            counts = ", ".join(str(laser.count) for laser in self.lasers)
            return (f"<hallucinate.Hallucinator {len(self.lasers)} lasers ({counts} beams) merged into "
                    f"{'a ring of ' if self.ring else ''}{self.grid_beams} beams, fusion {self.fusion}, "
                    f"{self.model.spec}>")
        return (f"<hallucinate.Hallucinator {self.count} beams from {self.angle_min:.4f} rad by "
                f"{self.angle_increment:.6f}, fusion {self.fusion}, {self.model.spec}>")
