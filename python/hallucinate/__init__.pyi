# Type stubs of the package's top level (python/hallucinate/__init__.py).
from typing import Any, Optional, Tuple

from ._core import Float32Array, Model as Model, Report as Report, carmen_logs as carmen_logs, load as load
from ._core import Hallucinator as _CoreHallucinator

__all__ = ["load", "Model", "Hallucinator", "Report", "carmen_logs"]

class Hallucinator(_CoreHallucinator):
    @classmethod
    def from_scan(cls, model: Model, msg: Any, **options: Any) -> "Hallucinator": ...
    @classmethod
    def centred(cls, model: Model, count: int, resolution_deg: float = 0.5, range_max: float = 30.0,
                **options: Any) -> "Hallucinator": ...
    def process(self, ranges: Float32Array, out: Optional[Float32Array] = None) -> Float32Array: ...
    def process_with_report(self, ranges: Float32Array,
                            out: Optional[Float32Array] = None) -> Tuple[Float32Array, Report]: ...
    def process_with_belief(self, ranges: Float32Array) -> Tuple[Float32Array, Float32Array, Float32Array, Report]: ...
