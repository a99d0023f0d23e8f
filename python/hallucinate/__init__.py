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

Inputs must be float32, C-contiguous, of shape [N] or [scans, N]; anything else raises ValueError
(TypeError for a non-array). Unreadable weights raise OSError, unfit ones ValueError.

Submodules: hallucinate.bag (ROS 1 bags: ``python3 -m hallucinate.bag IN.bag OUT.bag``),
hallucinate.scans (the authors' text format and CARMEN logs into arrays), hallucinate.sim (the
simulator's splits and demo scenes), hallucinate.evaluate (the paper's RMSLE, as hallucinate-eval),
hallucinate.benchmark (``python3 -m hallucinate.benchmark``: the Python call against C++).
"""
import math

from ._core import Model, Report, carmen_logs, load
from ._core import Hallucinator as _CoreHallucinator

__all__ = ["load", "Model", "Hallucinator", "Report", "carmen_logs"]


class Hallucinator(_CoreHallucinator):
    """The LaserScan front end for one laser's geometry.

    Configured from a LaserScan's fields; ``process(ranges)`` sanitises (REP 117 by default, or the
    authors' training preset), resamples to the model's 0.5 deg, runs blended windows and fuses
    ``min(laser, hallucinated)``, giving ``count`` ranges of the same angles.

    Keyword arguments (all but the geometry have the C++ defaults of ``scan::Options``):
      angle_min, angle_increment [rad], count, range_min, range_max [m], angle_max (default
      angle_min + (count - 1) * angle_increment);
      sanitising: 'rep117' | 'authors_training'; no_return_at: a driver's no-return codes [m];
      sentinel_tolerance [m]; nan, below_range_min: 'no_return' | 'too_close';
      fusion: 'conservative' | 'raw'; invalid_beams: 'keep_input' | 'finite';
      overlap (beams, -1: half a window); align_windows; ring (a 360 deg laser); ring_start [rad];
      unseen: 'no_return' | 'too_close'; horizon [m] (0: min(range_max, max_range));
      risk (distributional models: the level a of the fused range r_a, P(obstacle nearer) = a;
      by default the model's default_risk, the file's chosen level, else 0.5, the median); within_distance [m] (for process_with_belief's probability).

    Several lasers merged into one ring are not offered yet (the C++ Hallucinator does that).
    Raises ValueError for a geometry or option it cannot serve, with the C++ message.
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

    def process(self, ranges, out=None):
        """float32 [count] or [scans, count] in metres; the same shape out (into ``out`` if given,
        which may be ``ranges`` itself). The GIL is released while it computes."""
        return self._process(ranges, out)[0]

    def process_with_report(self, ranges, out=None):
        """As process(), and the Report of the input beams' states (summed over the scans)."""
        return self._process(ranges, out)

    def process_with_belief(self, ranges):
        """A distributional model (``model.head != 'point'``): (fused, spread, p_within, report) for
        float32 [count] or [scans, count] ranges: the fused r_a, each beam's spread [m] (the belief's
        standard deviation) and P(an obstacle nearer than ``within_distance``)."""
        return self._process_belief(ranges)

    def __repr__(self):
        return (f"<hallucinate.Hallucinator {self.count} beams from {self.angle_min:.4f} rad by "
                f"{self.angle_increment:.6f}, fusion {self.fusion}, {self.model.spec}>")
