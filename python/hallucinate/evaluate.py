"""The paper's test figure on arrays, as hallucinate-eval computes it (include/hallucinate/train/).

    score = hallucinate.evaluate.rmsle(model, x, y)   # x, y [count, N] metres, e.g. from hallucinate.sim
    score.rmsle, score.baseline                        # the network, and the raw laser (y = x)
"""
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from ._core import Model

__all__ = ["Score", "scaled_pair", "rmsle"]


@dataclass
class Score:
    rmsle: float      # RMSLE on scaled values per batch, averaged over the batches
    baseline: float   # the same for the raw laser: predict y = x
    samples: int


def scaled_pair(x: np.ndarray, y: np.ndarray, max_range: float) -> Tuple[np.ndarray, np.ndarray]:
    """The trainer's preprocessing: NaN and +inf -> 1, else metres / max_range clamped to [0, 1];
    the target is min(y, x) (an obstacle the laser sees is not farther than the laser says)."""
    def scale(m):
        m = np.asarray(m, np.float64)
        v = np.clip(m / max_range, 0.0, 1.0)
        return np.where(np.isnan(m) | (m == np.inf), 1.0, v)
    xs, ys = scale(x), scale(y)
    return xs.astype(np.float32), np.minimum(ys, xs).astype(np.float32)


def _batch_rmsle(yhat, y):
    d = np.log(yhat.astype(np.float64) + 1.0) - np.log(y.astype(np.float64) + 1.0)
    return float(np.sqrt(np.mean(d * d)))


def rmsle(model: Model, x: np.ndarray, y: np.ndarray, batch: int = 32) -> Score:
    """Score of `model` (hallucinate.load) on laser scans x and ground truth y [count, N] in metres."""
    xs, ys = scaled_pair(x, y, model.max_range)
    if xs.shape != ys.shape or xs.ndim != 2 or xs.shape[0] == 0:
        raise ValueError(f"x {xs.shape} and y {ys.shape}: expected the same non-empty [count, {model.beams}]")
    yhat = model.infer(xs)
    batches = range(0, len(xs), batch)
    net = [_batch_rmsle(yhat[b:b + batch], ys[b:b + batch]) for b in batches]
    raw = [_batch_rmsle(xs[b:b + batch], ys[b:b + batch]) for b in batches]
    return Score(float(np.mean(net)), float(np.mean(raw)), len(xs))
