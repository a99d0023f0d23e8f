"""Smaller weights (include/hallucinate/layers/weight_storage.hpp): each layer's BatchNorm folded into
its convolution in float64, as the C++ loader folds it, then stored as fp16, or as int8 with one scale
per output channel (the largest |weight| of the channel maps to 127, rounded to nearest), but for the
first and last layers, which int8 keeps in float (weight_storage.hpp's keeps_scalar_weights). The file
holds the folded layers only (convs.<l>.weight F16, I8 or, for those two, F32 in PyTorch's shape,
convs.<l>.weight_scale F32 [out] for the int8 layers, convs.<l>.bias F32 [out]) and metadata
weight_storage = "fp16" | "int8".

dequantised_raw() is the PyTorch reference of such a file: the model with the stored numbers as its
weights (q * scale for int8), the last layer's output before the head."""
import torch
import torch.nn.functional as F

from .model import AutoEncoder, model_from_metadata

STORAGES = ("fp16", "int8")


def _out_axis(conv):
    return 1 if isinstance(conv, torch.nn.ConvTranspose1d) else 0


def fold(model):
    """[(weight, bias)] per layer, float64, PyTorch's weight layout: y = conv(x; weight) + bias equals
    bns[l](convs[l](x)) in eval mode."""
    folded = []
    for conv, bn in zip(model.convs, model.bns):
        scale = bn.weight.double() / torch.sqrt(bn.running_var.double() + bn.eps)
        shift = bn.bias.double() - bn.running_mean.double() * scale
        shape = [1, 1, 1]
        shape[_out_axis(conv)] = -1
        w = conv.weight.detach().double() * scale.reshape(shape)
        b = conv.bias.detach().double() * scale + shift
        folded.append((w, b))
    return folded


def quantise(model, storage):
    """The tensors of `model` (an AutoEncoder) in `storage` ("fp16" or "int8")."""
    if storage not in STORAGES:
        raise ValueError(f"storage must be one of {STORAGES}, not {storage!r}")
    tensors = {}
    layers = len(model.convs)
    for l, ((w, b), conv) in enumerate(zip(fold(model), model.convs)):
        # The C++ loader rounds the folded double to the scalar first; so does this.
        w32 = w.float()
        tensors[f"convs.{l}.bias"] = b.float()
        if storage == "fp16":
            if not torch.isfinite(w32.half()).all():
                raise ValueError(f"layer {l}: a folded weight does not fit fp16 (|w| > 65504)")
            tensors[f"convs.{l}.weight"] = w32.half()
        elif l in (0, layers - 1):  # int8 keeps the first and last layers in float
            tensors[f"convs.{l}.weight"] = w32
        else:
            axis = _out_axis(conv)
            dims = [d for d in range(3) if d != axis]
            largest = w32.abs().amax(dim=dims)
            scale = torch.where(largest > 0, largest / 127, torch.ones_like(largest))
            shape = [1, 1, 1]
            shape[axis] = -1
            q = torch.clamp(torch.round(w32 / scale.reshape(shape)), -127, 127).to(torch.int8)
            tensors[f"convs.{l}.weight"] = q
            tensors[f"convs.{l}.weight_scale"] = scale.float()
    return tensors


def quantised_metadata(model_metadata, storage):
    meta = {k: v for k, v in model_metadata.items() if k not in ("crc32", "bn_eps")}
    meta["weight_storage"] = storage
    return meta


def dequantised_raw(model, tensors, storage, x, dtype=torch.float64):
    """The last layer's output [batch, C, beams] before the head for scaled scans x [batch, beams], of
    the model whose layers are `tensors` (quantise()'s) and whose shape is `model`'s."""
    depth = len(model.channels)
    layers = []
    for l, conv in enumerate(model.convs):
        w = tensors[f"convs.{l}.weight"].to(dtype)
        if f"convs.{l}.weight_scale" in tensors:
            shape = [1, 1, 1]
            shape[_out_axis(conv)] = -1
            w = w * tensors[f"convs.{l}.weight_scale"].to(dtype).reshape(shape)
        layers.append((w, tensors[f"convs.{l}.bias"].to(dtype)))

    def run(l, h):
        conv = model.convs[l]
        w, b = layers[l]
        if isinstance(conv, torch.nn.ConvTranspose1d):
            return F.conv_transpose1d(h, w, b, conv.stride, conv.padding, conv.output_padding)
        return F.conv1d(h, w, b, conv.stride, conv.padding)

    h = x.to(dtype).unsqueeze(1)
    encoded = []
    for i in range(depth):
        h = torch.relu(run(i, h))
        encoded.append(h)
    for j in range(depth - 1):
        h = torch.relu(run(depth + j, h))
        if model.skip == "add":
            h = h + encoded[depth - 2 - j]
    return run(2 * depth - 1, h)


__all__ = ["STORAGES", "fold", "quantise", "quantised_metadata", "dequantised_raw", "AutoEncoder",
           "model_from_metadata"]
