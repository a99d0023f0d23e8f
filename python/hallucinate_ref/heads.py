"""The output heads of include/hallucinate/head.hpp in PyTorch: what the last layer's channels say
about each beam. The formulas, their order of operations and the mixture quantile's bisection are the
C++ ones, so the two agree to rounding.

Channel order of the last layer ([batch, C, N]): the K locations, the K scales, then (mixtures only)
the K weight logits. From the raw channel values v (no ReLU on any of them):
    location_k = clamp(v_k, 0, 1) ** gamma
    scale_k    = MIN_SCALE + softplus(v_{K+k}),  softplus(s) = max(s, 0) + log1p(exp(-|s|))
(head.hpp evaluates log1p by a fixed series within 0.52 ulp in float32; torch's log1p here.)
    weight_k   = softmax(v_{2K..3K-1})_k        (1 for a single Laplace)
A belief is over the scaled true range (range / max_range); in metres multiply location and scale
by max_range (`unit`)."""
from dataclasses import dataclass
from fractions import Fraction

import torch

HEADS = ("point", "laplace", "laplace_mixture")
# head.hpp's min_scale: a power of two, the same number in float32 and float64.
MIN_SCALE = 1.0 / 4096.0


def head_channels(head, components=1):
    """The last layer's channels for a head: 1, 2, or 3 K."""
    if head == "point":
        return 1
    if head == "laplace":
        return 2
    if head == "laplace_mixture":
        if components < 2:
            raise ValueError("a mixture head needs components >= 2 (1 is the laplace head)")
        return 3 * components
    raise ValueError(f"head {head!r}: expected one of {', '.join(HEADS)}")


def gamma_power(c, gamma):
    """c ** gamma as the point head computes it (an integer power for integer gamma)."""
    g = Fraction(gamma)
    return c ** (int(g) if g.denominator == 1 else float(g))


def exp_floor(dtype):
    """head.hpp's exp_floor: every exp of the heads has a non-positive argument held above it (so that
    libm's exp stays on one path); below it the result is under 1.7e-38 in float32 anyway."""
    return -87.0 if dtype == torch.float32 else -500.0


def exp_nonpositive(x):
    return torch.exp(torch.clamp(x, min=exp_floor(x.dtype)))


def softplus(s):
    """head.hpp's softplus, not torch's (which switches to s above a threshold)."""
    return torch.clamp(s, min=0.0) + torch.log1p(exp_nonpositive(-s.abs()))


@dataclass
class Belief:
    """Per-beam Laplace mixture, tensors [batch, K, N]; `upper` bounds the true range (1 scaled)."""
    location: torch.Tensor
    scale: torch.Tensor
    weight: torch.Tensor
    upper: float = 1.0

    @property
    def components(self):
        return self.location.shape[1]


def decode(raw, head, gamma, components=1, unit=1.0):
    """raw: the last layer's output [batch, C, N] -> Belief in units of `unit` (1: scaled)."""
    if head == "point":
        raise ValueError("decode needs a distributional head")
    K = components if head == "laplace_mixture" else 1
    if raw.shape[1] != head_channels(head, K):
        raise ValueError(f"raw has {raw.shape[1]} channels; a {head} head of {K} components has {head_channels(head, K)}")
    location = gamma_power(torch.clamp(torch.nan_to_num(raw[:, :K], nan=0.0), 0.0, 1.0), gamma) * unit
    scale = (MIN_SCALE + softplus(raw[:, K:2 * K])) * unit
    if K > 1:
        logits = raw[:, 2 * K:3 * K]
        e = exp_nonpositive(logits - logits.max(dim=1, keepdim=True).values)
        total = e[:, 0]
        for k in range(1, K):
            total = total + e[:, k]
        weight = e / total.unsqueeze(1)
    else:
        weight = torch.ones_like(location)
    return Belief(location, scale, weight, float(unit))


def laplace_cdf(r, mu, b):
    """One component's P(true range < r)."""
    z = (r - mu) / b
    half_tail = 0.5 * exp_nonpositive(-z.abs())
    return torch.where(z < 0, half_tail, 1.0 - half_tail)


def laplace_quantile(a, mu, b):
    """One component's a-quantile, a a Python float in (0, 1)."""
    if a < 0.5:
        return mu + b * torch.log(torch.tensor(2.0 * a, dtype=mu.dtype))
    return mu - b * torch.log(torch.tensor(2.0 * (1.0 - a), dtype=mu.dtype))


def cumulative(belief, r):
    """P(true range < r) per beam [batch, N]; r a float or a [batch, N] tensor. Summed over the
    components in order, as head.hpp does."""
    p = None
    for k in range(belief.components):
        term = belief.weight[:, k] * laplace_cdf(r, belief.location[:, k], belief.scale[:, k])
        p = term if p is None else p + term
    return p


def quantile_steps(dtype):
    """head.hpp's quantile_steps: one bisection step per mantissa bit (24 float32, 53 float64)."""
    return {torch.float32: 24, torch.float64: 53}[dtype]


def quantile(belief, a):
    """The range r_a per beam with P(true range < r_a) = a, clamped to [0, upper]. A mixture's is
    bisected between its components' a-quantiles in quantile_steps steps, as head.hpp does."""
    a = min(max(float(a), 1e-6), 1.0 - 1e-6)
    dtype = belief.location.dtype
    a_t = torch.tensor(a, dtype=dtype)  # the C++ rounds a to the scalar type first
    a = float(a_t)
    lo = laplace_quantile(a, belief.location[:, 0], belief.scale[:, 0])
    hi = lo
    for k in range(1, belief.components):
        q = laplace_quantile(a, belief.location[:, k], belief.scale[:, k])
        lo = torch.minimum(lo, q)
        hi = torch.maximum(hi, q)
    if belief.components > 1:
        for _ in range(quantile_steps(dtype)):
            mid = 0.5 * (lo + hi)
            below = cumulative(belief, mid) < a_t
            lo = torch.where(below, mid, lo)
            hi = torch.where(below, hi, mid)
    return torch.clamp(0.5 * (lo + hi), 0.0, belief.upper)


def probability_within(belief, d):
    """P(an obstacle lies nearer than d on each beam) = P(true range < d), d in the belief's units."""
    return torch.clamp(cumulative(belief, torch.tensor(d, dtype=belief.location.dtype)), 0.0, 1.0)


def spread(belief):
    """The belief's standard deviation per beam (a Laplace's is sqrt(2) scale): the variance summed
    around the mean, as head.hpp does (no E[r^2] - mean^2 cancellation)."""
    mean = None
    for k in range(belief.components):
        m = belief.weight[:, k] * belief.location[:, k]
        mean = m if mean is None else mean + m
    var = None
    for k in range(belief.components):
        s, d = belief.scale[:, k], belief.location[:, k] - mean
        v = belief.weight[:, k] * (2.0 * s * s + d * d)
        var = v if var is None else var + v
    return torch.sqrt(var)
