"""The authors' network, with their module layout: `convs` (4 Conv1d then 4 ConvTranspose1d) and `bns`
(8 BatchNorm1d), so state_dict keys are convs.{i}.weight/bias and bns.{i}.weight/bias/running_mean/
running_var/num_batches_tracked. Shapes follow method-facts: kernel 5, stride 2, output_padding 1.
head="laplace" or "laplace_mixture" (heads.py) makes the last layer give the head's channels."""
from fractions import Fraction

import torch
import torch.nn as nn

from . import heads

# The two published shapes: the authors' code (N=126) and the paper's text (N=128).
SPECS = {
    "authors": dict(beams=126, encoder_padding=(3, 2, 2, 2), decoder_padding=(2, 2, 2, 3)),
    "paper": dict(beams=128, encoder_padding=(2, 2, 2, 2), decoder_padding=(2, 2, 2, 2)),
}


class AutoEncoder(nn.Module):
    def __init__(self, beams=126, channels=(16, 32, 64, 128), kernel=5, stride=2,
                 encoder_padding=(3, 2, 2, 2), decoder_padding=(2, 2, 2, 3), output_padding=(1, 1, 1, 1),
                 skip="add", gamma=Fraction(2), max_range=30.0, head="point", components=1):
        super().__init__()
        self.head = head
        self.components = components if head == "laplace_mixture" else 1
        head_channels = heads.head_channels(head, self.components)
        self.beams, self.channels, self.kernel, self.stride = beams, tuple(channels), kernel, stride
        self.encoder_padding, self.decoder_padding = tuple(encoder_padding), tuple(decoder_padding)
        self.output_padding = tuple(output_padding)
        self.skip, self.gamma, self.max_range = skip, Fraction(gamma), max_range
        depth = len(channels)
        ins = [1] + list(channels[:-1])
        convs = [nn.Conv1d(ins[i], channels[i], kernel, stride, encoder_padding[i]) for i in range(depth)]
        outs = list(reversed(channels[:-1])) + [head_channels]
        dec_in = list(reversed(channels))
        convs += [nn.ConvTranspose1d(dec_in[j], outs[j], kernel, stride, decoder_padding[j], output_padding[j])
                  for j in range(depth)]
        self.convs = nn.ModuleList(convs)
        self.bns = nn.ModuleList([nn.BatchNorm1d(c.out_channels) for c in convs])

    def raw(self, x):
        """x: [batch, beams] in [0, 1] -> the last layer's output [batch, C, beams] after its BatchNorm,
        before any ReLU: the point head's ReLU and clamp, or a distributional head's decode, follow."""
        depth = len(self.channels)
        h = x.unsqueeze(1)
        encoded = []
        for i in range(depth):
            h = torch.relu(self.bns[i](self.convs[i](h)))
            encoded.append(h)
        for j in range(depth - 1):
            h = torch.relu(self.bns[depth + j](self.convs[depth + j](h)))
            if self.skip == "add":
                h = h + encoded[depth - 2 - j]
        return self.bns[-1](self.convs[-1](h))

    def belief(self, x, unit=1.0):
        """A distributional head's per-beam belief (heads.Belief) for scaled scans x [batch, beams]."""
        return heads.decode(self.raw(x), self.head, self.gamma, self.components, unit)

    def forward_scaled(self, x):
        """x: [batch, beams] in [0, 1] -> [batch, beams] in [0, 1]: the point head's output, or a
        distributional head's median."""
        if self.head != "point":
            return heads.quantile(self.belief(x), 0.5)
        h = torch.clamp(torch.relu(self.raw(x)), max=1.0)
        return heads.gamma_power(h, self.gamma).squeeze(1)

    def forward(self, x):
        return self.forward_scaled(x)

    def metadata(self, **provenance):
        """The settings the C++ loader checks, as safetensors __metadata__ (strings only)."""
        g = self.gamma
        meta = {
            "beams": str(self.beams),
            "channels": ",".join(map(str, self.channels)),
            "kernel": str(self.kernel),
            "stride": str(self.stride),
            "encoder_padding": ",".join(map(str, self.encoder_padding)),
            "decoder_padding": ",".join(map(str, self.decoder_padding)),
            "output_padding": ",".join(map(str, self.output_padding)),
            "skip": self.skip,
            "gamma": f"{g.numerator}/{g.denominator}" if g.denominator != 1 else str(g.numerator),
            "max_range": repr(float(self.max_range)),
            "bn_eps": repr(float(self.bns[0].eps)),
        }
        if self.head != "point":  # absent means the paper's point head
            meta["head"] = self.head
        if self.head == "laplace_mixture":
            meta["components"] = str(self.components)
        meta.update({k: str(v) for k, v in provenance.items()})
        return meta


def make_model(shape="authors", skip="add", gamma=Fraction(2), **kw):
    return AutoEncoder(**SPECS[shape], skip=skip, gamma=gamma, **kw)


def model_from_metadata(meta):
    """The AutoEncoder a weights file's __metadata__ describes (the keys metadata() writes; absent
    lists default to the authors' shape), so any shipped file loads with strict=True."""
    def ints(key, default):
        return tuple(int(v) for v in meta[key].split(",")) if key in meta else default
    channels = ints("channels", (16, 32, 64, 128))
    depth = len(channels)
    return AutoEncoder(beams=int(meta.get("beams", 126)), channels=channels, kernel=int(meta.get("kernel", 5)),
                       stride=int(meta.get("stride", 2)),
                       encoder_padding=ints("encoder_padding", (3,) + (2,) * (depth - 1)),
                       decoder_padding=ints("decoder_padding", (2,) * (depth - 1) + (3,)),
                       output_padding=ints("output_padding", (1,) * depth), skip=meta.get("skip", "add"),
                       gamma=Fraction(meta.get("gamma", "2")), max_range=float(meta.get("max_range", 30.0)),
                       head=meta.get("head", "point"), components=int(meta.get("components", 1)))
