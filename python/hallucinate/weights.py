"""Where the default weights are, as the CLI looks for them."""
import os

from . import _core

__all__ = ["default_weights"]


def default_weights() -> str:
    """$HALLUCINATE_WEIGHTS, else PREFIX/share/hallucinate/default.safetensors next to an installed
    package (PREFIX/lib/python3.X/dist-packages/hallucinate), else the source tree's
    weights/default.safetensors this module was built from."""
    env = os.environ.get("HALLUCINATE_WEIGHTS")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    prefix = os.path.normpath(os.path.join(here, "..", "..", "..", ".."))  # PREFIX/lib/python3.X/dist-packages
    installed = os.path.join(prefix, "share", "hallucinate", "default.safetensors")
    if os.path.exists(installed):
        return installed
    return _core.source_weights
