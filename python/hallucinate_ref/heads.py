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


def mixture_cdf(belief, r):
    """The mixture's own P(true range < r) per beam [batch, N], before the truncation; r a float or a
    [batch, N] tensor. Summed over the components in order, as head.hpp does."""
    if not torch.is_tensor(r):
        r = torch.tensor(r, dtype=belief.location.dtype)
    p = None
    for k in range(belief.components):
        term = belief.weight[:, k] * laplace_cdf(r, belief.location[:, k], belief.scale[:, k])
        p = term if p is None else p + term
    return p


# Below this mass in [0, upper] the mixture says nothing about the beam; the belief is uniform there.
MIN_MASS = 1.0 / 4096.0


def support(belief):
    """F(0) and F(upper) - F(0) per beam: the mixture's mass below 0 and within [0, upper]."""
    f0 = mixture_cdf(belief, 0.0)
    return f0, mixture_cdf(belief, belief.upper) - f0


def cumulative(belief, r):
    """P(true range < r) per beam [batch, N] of the belief conditioned on [0, upper], as head.hpp:
    (F(r) - F(0)) / (F(upper) - F(0)), uniform where that mass is below MIN_MASS."""
    dtype = belief.location.dtype
    if not torch.is_tensor(r):
        r = torch.tensor(r, dtype=dtype)
    f0, mass = support(belief)
    rc = torch.clamp(torch.nan_to_num(r, nan=0.0), 0.0, belief.upper)
    informative = mass >= MIN_MASS
    conditioned = (mixture_cdf(belief, rc) - f0) / torch.where(informative, mass, torch.ones_like(mass))
    return torch.clamp(torch.where(informative, conditioned, rc / belief.upper), 0.0, 1.0)


def quantile_steps(dtype):
    """head.hpp's quantile_steps: one bisection step per mantissa bit (24 float32, 53 float64)."""
    return {torch.float32: 24, torch.float64: 53}[dtype]


def quantile(belief, a):
    """The range r_a per beam with P(true range < r_a) = a under the belief conditioned on [0, upper]:
    the mixture's CDF reaches F(0) + a (F(upper) - F(0)) there, bisected on [0, upper] in
    quantile_steps steps for every head, as head.hpp does; a * upper where the belief is uniform."""
    a = float(a)
    a = 1e-6 if a != a else min(max(a, 1e-6), 1.0 - 1e-6)  # NaN -> 1e-6, as head.hpp's clamp
    dtype = belief.location.dtype
    a_t = torch.tensor(a, dtype=dtype)  # the C++ rounds a to the scalar type first
    f0, mass = support(belief)
    target = f0 + a_t * mass
    lo = torch.zeros_like(f0)
    hi = torch.full_like(f0, belief.upper)
    for _ in range(quantile_steps(dtype)):
        mid = 0.5 * (lo + hi)
        below = mixture_cdf(belief, mid) < target
        lo = torch.where(below, mid, lo)
        hi = torch.where(below, hi, mid)
    r = torch.where(mass >= MIN_MASS, 0.5 * (lo + hi), a_t * belief.upper)
    return torch.clamp(r, 0.0, belief.upper)


def probability_within(belief, d):
    """P(an obstacle lies nearer than d on each beam) = P(true range < d), d in the belief's units."""
    return cumulative(belief, torch.tensor(d, dtype=belief.location.dtype))


def spread(belief):
    """The mixture's own standard deviation per beam, before the truncation to [0, upper] (a Laplace's
    is sqrt(2) scale): the variance summed around the mean, as head.hpp does (no E[r^2] - mean^2
    cancellation)."""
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
