"""The authors' network, with their module layout: `convs` (4 Conv1d then 4 ConvTranspose1d) and `bns`
(8 BatchNorm1d), so state_dict keys are convs.{i}.weight/bias and bns.{i}.weight/bias/running_mean/
running_var/num_batches_tracked. Shapes follow method-facts: kernel 5, stride 2, output_padding 1."""
from fractions import Fraction

import torch
import torch.nn as nn

# The two published shapes: the authors' code (N=126) and the paper's text (N=128).
SPECS = {
    "authors": dict(beams=126, encoder_padding=(3, 2, 2, 2), decoder_padding=(2, 2, 2, 3)),
    "paper": dict(beams=128, encoder_padding=(2, 2, 2, 2), decoder_padding=(2, 2, 2, 2)),
}


class AutoEncoder(nn.Module):
    def __init__(self, beams=126, channels=(16, 32, 64, 128), kernel=5, stride=2,
                 encoder_padding=(3, 2, 2, 2), decoder_padding=(2, 2, 2, 3), output_padding=(1, 1, 1, 1),
                 skip="add", gamma=Fraction(2), max_range=30.0):
        super().__init__()
        self.beams, self.channels, self.kernel, self.stride = beams, tuple(channels), kernel, stride
        self.encoder_padding, self.decoder_padding = tuple(encoder_padding), tuple(decoder_padding)
        self.output_padding = tuple(output_padding)
        self.skip, self.gamma, self.max_range = skip, Fraction(gamma), max_range
        depth = len(channels)
        ins = [1] + list(channels[:-1])
        convs = [nn.Conv1d(ins[i], channels[i], kernel, stride, encoder_padding[i]) for i in range(depth)]
        outs = list(reversed(channels[:-1])) + [1]
        dec_in = list(reversed(channels))
        convs += [nn.ConvTranspose1d(dec_in[j], outs[j], kernel, stride, decoder_padding[j], output_padding[j])
                  for j in range(depth)]
        self.convs = nn.ModuleList(convs)
        self.bns = nn.ModuleList([nn.BatchNorm1d(c.out_channels) for c in convs])

    def forward_scaled(self, x):
        """x: [batch, beams] in [0, 1] -> [batch, beams] in [0, 1]."""
        depth = len(self.channels)
        h = x.unsqueeze(1)
        encoded = []
        for i in range(depth):
            h = torch.relu(self.bns[i](self.convs[i](h)))
            encoded.append(h)
        for j in range(depth):
            h = torch.relu(self.bns[depth + j](self.convs[depth + j](h)))
            if self.skip == "add" and j < depth - 1:
                h = h + encoded[depth - 2 - j]
        h = torch.clamp(h, max=1.0)
        g = self.gamma
        h = h ** (float(g) if g.denominator != 1 else int(g))
        return h.squeeze(1)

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
        meta.update({k: str(v) for k, v in provenance.items()})
        return meta


def make_model(shape="authors", skip="add", gamma=Fraction(2), **kw):
    return AutoEncoder(**SPECS[shape], skip=skip, gamma=gamma, **kw)
