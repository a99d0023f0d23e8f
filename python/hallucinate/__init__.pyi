# Type stubs of the package's top level (python/hallucinate/__init__.py).
from typing import Any, Optional, Tuple

from ._core import Float32Array, Fused, Model as Model, Ranges, Report as Report, carmen_logs as carmen_logs
from ._core import load as load
from ._core import Hallucinator as _CoreHallucinator

__all__ = ["load", "Model", "Hallucinator", "Laser", "Report", "carmen_logs"]

class Laser:
    angle_min: float
    angle_increment: float
    count: int
    range_min: float
    range_max: float
    angle_max: Optional[float]
    yaw: float
    x: float
    y: float
    def __init__(self, angle_min: float, angle_increment: float, count: int, range_min: float, range_max: float,
                 angle_max: Optional[float] = None, yaw: float = 0.0, x: float = 0.0, y: float = 0.0) -> None: ...
    @classmethod
    def from_scan(cls, msg: Any, yaw: float = 0.0, x: float = 0.0, y: float = 0.0) -> "Laser": ...

class Hallucinator(_CoreHallucinator):
    @classmethod
    def from_scan(cls, model: Model, msg: Any, **options: Any) -> "Hallucinator": ...
    @classmethod
    def centred(cls, model: Model, count: int, resolution_deg: float = 0.5, range_max: float = 30.0,
                **options: Any) -> "Hallucinator": ...
    @property
    def lasers(self) -> Tuple[Laser, ...]: ...
    def process(self, ranges: Ranges, out: Optional[Ranges] = None) -> Fused: ...
    def process_with_report(self, ranges: Ranges, out: Optional[Ranges] = None) -> Tuple[Fused, Report]: ...
    def process_with_belief(self, ranges: Ranges) -> Tuple[Fused, Fused, Fused, Report]: ...
    def process_with_grid(self, ranges: Ranges) -> Tuple[Fused, Float32Array, Float32Array, Report]: ...
