// Loads a PyTorch state_dict (the authors' key names) from safetensors bytes or a file into a
// Network<Spec>, folding each BatchNorm into its convolution. The network is written only after the
// whole file has been validated, so a failed load leaves it exactly as it was.
// A spec with fp16 or int8 weights (layers/weight_storage.hpp) reads a file of folded layers instead
// (python/quantise_weights.py writes one), with metadata weight_storage "fp16" or "int8":
//   convs.<l>.weight        F16 or I8, PyTorch's shape: the folded weight (int8: q, weight = q * scale;
//                           an int8 file's first and last layers F32, weight_storage.hpp)
//   convs.<l>.weight_scale  F32 [out], int8 layers only: each output channel's scale
//   convs.<l>.bias          F32 [out]: the folded bias
// and no BatchNorm tensors: quantising the folded weights is what makes the stored numbers the model's.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <string_view>
#include <type_traits>
#include <utility>

#include "../network.hpp"
#include "../status.hpp"
#include "metadata.hpp"
#include "safetensors.hpp"

namespace hallucinate::io {

namespace detail {

// The tensors of one layer l: convs.l.{weight,bias} and bns.l.{weight,bias,running_mean,running_var,
// num_batches_tracked}; an int8 file's convs.l.weight_scale.
enum Field { conv_weight, conv_bias, bn_weight, bn_bias, bn_mean, bn_var, bn_count, conv_scale, field_count };
constexpr const char* field_names[field_count] = {"weight", "bias", "weight", "bias", "running_mean", "running_var",
                                                  "num_batches_tracked", "weight_scale"};

// A spec whose weights are not its scalar reads folded layers (the header above).
template <class S>
inline constexpr bool folded_file = !std::is_same<typename S::weight_storage, typename S::scalar>::value;
template <class S>
inline constexpr bool int8_file = std::is_same<typename S::weight_storage, Int8>::value;
// Layer l of an int8 file stores int8 (not the scalar, as its first and last layers do).
template <class S>
constexpr bool int8_layer(int l) noexcept {
  return int8_file<S> && !keeps_scalar_weights<typename S::weight_storage>(l, S::layers);
}
// Which tensors of layer l a file for S must have (num_batches_tracked may be there in a state_dict).
template <class S>
constexpr bool field_required(int f, int l) noexcept {
  if constexpr (folded_file<S>) return f == conv_weight || f == conv_bias || (f == conv_scale && int8_layer<S>(l));
  return f < bn_count;
}
template <class S>
constexpr bool field_allowed(int f, int l) noexcept {
  return folded_file<S> ? field_required<S>(f, l) : f != conv_scale;
}

// "convs.3.bias" -> layer 3, conv_bias. False for any other name.
// Removes "<module>." from the front of name; false if name does not start so.
inline bool strip_module(std::string_view& name, std::string_view module) noexcept {
  if (name.size() <= module.size() || name.substr(0, module.size()) != module || name[module.size()] != '.') return false;
  name.remove_prefix(module.size() + 1);
  return true;
}

inline bool parse_tensor_name(std::string_view name, int& layer, Field& field) noexcept {
  bool conv;
  if (strip_module(name, torch_conv_name)) {
    conv = true;
  } else if (strip_module(name, torch_batchnorm_name)) {
    conv = false;
  } else {
    return false;
  }
  const std::size_t dot = name.find('.');
  if (dot == 0 || dot == std::string_view::npos || dot > 4) return false;
  layer = 0;
  for (std::size_t i = 0; i < dot; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
    layer = layer * 10 + (name[i] - '0');
  }
  const std::string_view rest = name.substr(dot + 1);
  for (int f = 0; f < static_cast<int>(field_count); ++f) {
    if ((f == conv_weight || f == conv_bias || f == conv_scale) == conv && rest == field_names[f]) {
      field = static_cast<Field>(f);
      return true;
    }
  }
  return false;
}

inline void format_shape(const TensorInfo& t, char* out, std::size_t capacity) noexcept {
  std::size_t at = 0;
  at += static_cast<std::size_t>(std::snprintf(out, capacity, "["));
  for (int i = 0; i < t.rank && at + 24 < capacity; ++i)
    at += static_cast<std::size_t>(std::snprintf(out + at, capacity - at, i ? ", %llu" : "%llu",
                                                 static_cast<unsigned long long>(t.shape[i])));
  std::snprintf(out + at, capacity - at, "]");
}

// The file's tensors by layer and field; `have` says which were there.
template <class S>
struct FoundTensors {
  TensorInfo tensor[S::layers][field_count];
  bool have[S::layers][field_count] = {};
};

// Step 1: every tensor is one this network has, once, of a float dtype (num_batches_tracked a scalar).
template <class S>
Status collect_tensors(const SafetensorsView& file, FoundTensors<S>& found) noexcept {
  constexpr int layers = S::layers;
  Status status;
  file.for_each_tensor([&](const TensorInfo& t) {
    char name[128];
    std::size_t length = 0;
    int l = -1;
    Field f = conv_weight;
    const ShortName shown(t.name);
    if (!json::decode_string(t.name, name, sizeof name, length) ||
        !parse_tensor_name(std::string_view(name, length), l, f)) {
      status = Status::error(StatusCode::unexpected_tensor,
                             "unexpected tensor '%s': this network has only %s.{0..%d}.{weight,bias} and "
                             "%s.{0..%d}.{weight,bias,running_mean,running_var,num_batches_tracked}",
                             shown.text, torch_conv_name, layers - 1, torch_batchnorm_name, layers - 1);
    } else if (l >= layers) {
      status = Status::error(StatusCode::unexpected_tensor,
                             "unexpected tensor '%s': this network has %d layers (0..%d); the file's model is deeper",
                             shown.text, layers, layers - 1);
    } else if (!field_allowed<S>(f, l)) {
      if constexpr (folded_file<S>)
        status = Status::error(StatusCode::unexpected_tensor,
                               "unexpected tensor '%s': a %s weights file holds the folded layers only, %s.{0..%d}."
                               "{weight,bias%s}",
                               shown.text, weight_storage_name<typename S::weight_storage>(), torch_conv_name,
                               layers - 1, int8_file<S> ? ",weight_scale (not the first and last layers)" : "");
      else
        status = Status::error(StatusCode::unexpected_tensor,
                               "unexpected tensor '%s': a weight scale belongs to an int8 file, and this spec stores "
                               "%s weights",
                               shown.text, weight_storage_name<typename S::weight_storage>());
    } else if (found.have[l][f]) {
      status = Status::error(StatusCode::duplicate_tensor, "tensor '%s' appears twice in the file", shown.text);
    } else {
      found.have[l][f] = true;
      found.tensor[l][f] = t;
      constexpr DType stored = std::is_same<typename S::weight_storage, Fp16>::value   ? DType::F16
                               : std::is_same<typename S::weight_storage, Int8>::value ? DType::I8
                                                                                        : DType::unknown;
      if (f == bn_count) {
        if (t.elements() > 1)
          status = Status::error(StatusCode::shape_mismatch, "tensor '%s' should be a scalar", shown.text);
      } else if (folded_file<S> && f == conv_weight && (stored == DType::F16 || int8_layer<S>(l))) {
        if (t.dtype != stored)
          status = Status::error(StatusCode::unsupported_dtype, "tensor '%s' has dtype %s; a %s weights file has %s",
                                 shown.text, ShortName(t.dtype_name).text,
                                 weight_storage_name<typename S::weight_storage>(), stored == DType::F16 ? "F16" : "I8");
      } else if (!dtype_is_float(t.dtype)) {
        status = Status::error(StatusCode::unsupported_dtype, "tensor '%s' has dtype %s; expected F32, F64, F16 or BF16",
                               shown.text, ShortName(t.dtype_name).text);
      }
    }
    return status.ok();  // false stops the walk at the first bad tensor
  });
  return status;
}

// Step 2: every tensor the layer table names is there, of the table's shape, with finite values (and
// no negative variance or scale).
template <class S>
Status check_shapes_and_values(const FoundTensors<S>& found) noexcept {
  for (const LayerDescription& d : S::layer_table()) {
    const int l = d.index;
    for (int f = 0; f < field_count; ++f) {
      if (!field_required<S>(f, l)) continue;
      if (!found.have[l][f])
        return Status::error(StatusCode::missing_tensor, "tensor '%s.%d.%s' is missing from the file",
                             f < bn_weight || f == conv_scale ? torch_conv_name : torch_batchnorm_name, l, field_names[f]);
      const TensorInfo& t = found.tensor[l][f];
      TensorInfo want;
      want.rank = f == conv_weight ? 3 : 1;
      for (int i = 0; i < want.rank; ++i)
        want.shape[i] = static_cast<std::uint64_t>(f == conv_weight ? d.torch_weight_shape(i) : d.out_channels);
      bool same = t.rank == want.rank;
      for (int i = 0; same && i < want.rank; ++i) same = t.shape[i] == want.shape[i];
      if (!same) {
        char got[96], expected[96];
        format_shape(t, got, sizeof got);
        format_shape(want, expected, sizeof expected);
        if (d.last)  // the output layer's channels are the head's: name them, a head mismatch is likely
          return Status::error(StatusCode::shape_mismatch,
                               "tensor '%s' has shape %s; this network expects %s (the last layer has the head's "
                               "channels: 1 point, 2 laplace, 3K a mixture of K; the spec's head is %s)",
                               ShortName(t.name).text, got, expected, head_name(S::head::kind));
        return Status::error(StatusCode::shape_mismatch, "tensor '%s' has shape %s; this network expects %s",
                             ShortName(t.name).text, got, expected);
      }
      const std::uint64_t n = t.elements();
      for (std::uint64_t i = 0; i < n; ++i) {
        const double v = t.value(static_cast<std::size_t>(i));
        if (!std::isfinite(v))
          return Status::error(StatusCode::bad_value, "tensor '%s' element %llu is %s", ShortName(t.name).text,
                               static_cast<unsigned long long>(i), std::isnan(v) ? "NaN" : "infinite");
        if ((f == bn_var || f == conv_scale) && v < 0)
          return Status::error(StatusCode::bad_value, "tensor '%s' element %llu is negative (%g): a %s cannot be",
                               ShortName(t.name).text, static_cast<unsigned long long>(i), v,
                               f == bn_var ? "variance" : "scale");
      }
    }
  }
  return Status::success();
}

// Step 3: no two tensors share bytes (a corrupt or hand-made file could alias them).
template <class S>
Status check_no_overlap(const FoundTensors<S>& found) noexcept {
  const TensorInfo* all[S::layers * field_count];
  int count = 0;
  for (int l = 0; l < S::layers; ++l)
    for (int f = 0; f < field_count; ++f)
      if (found.have[l][f] && found.tensor[l][f].end > found.tensor[l][f].begin) all[count++] = &found.tensor[l][f];
  for (int i = 1; i < count; ++i)  // insertion sort by begin: at most a few dozen entries
    for (int j = i; j > 0 && all[j]->begin < all[j - 1]->begin; --j) std::swap(all[j], all[j - 1]);
  for (int i = 1; i < count; ++i)
    if (all[i]->begin < all[i - 1]->end)
      return Status::error(StatusCode::bad_offsets, "tensors '%s' and '%s' overlap in the data section",
                           ShortName(all[i - 1]->name).text, ShortName(all[i]->name).text);
  return Status::success();
}

// A folded file's layer l (fp16 or int8): the stored numbers as they are, the bias and scale in the scalar.
template <class S, int l>
Status copy_folded(const TensorInfo* t, Network<S>* into) noexcept {
  using scalar = typename S::scalar;
  constexpr LayerDescription d = S::layer(l);
  using L = typename Network<S>::template layer_type<l>;
  for (int o = 0; o < d.out_channels; ++o) {
    const std::size_t oi = static_cast<std::size_t>(o);
    const scalar bias = static_cast<scalar>(t[conv_bias].value(oi));
    constexpr bool int8 = int8_layer<S>(l);
    scalar scale = scalar(1);
    if constexpr (int8) scale = static_cast<scalar>(t[conv_scale].value(oi));
    if (!std::isfinite(bias) || !std::isfinite(scale))
      return Status::error(StatusCode::bad_value, "layer %d channel %d: the bias or scale overflows the scalar type", l, o);
    if (!into) continue;
    auto& layer = NetworkWriter::layer<l>(*into);
    layer.bias[oi] = bias;
    if constexpr (int8) layer.weight.scale[oi] = scale;
    for (int i = 0; i < d.in_channels; ++i)
      for (int k = 0; k < d.kernel; ++k) {
        const std::size_t from = d.torch_index(o, i, k), to = L::packed_index(o, i, k);
        const unsigned char* p = t[conv_weight].data + from * dtype_size(t[conv_weight].dtype);
        if constexpr (int8)
          layer.weight.values[to] = static_cast<std::int8_t>(p[0]);
        else if constexpr (int8_file<S>)  // a layer kept in the scalar (checked finite in step 2)
          layer.weight[to] = static_cast<scalar>(t[conv_weight].value(from)), (void)p;
        else
          layer.weight.bits[to] = static_cast<std::uint16_t>(p[0] | (p[1] << 8));
      }
  }
  return Status::success();
}

// Step 4 (into = nullptr: only check that every folded number fits the scalar) and step 5 (write them
// into the network): fold BatchNorm, y = g (conv(x) - mean) / sqrt(var + eps) + b. Checking first
// needs no second copy of the weights, which an embedded caller may have no room for.
template <class S>
Status fold_batchnorm(const FoundTensors<S>& found, double bn_eps, Network<S>* into) noexcept {
  using scalar = typename S::scalar;
  Status status;
  for_each_layer<S>([&](auto index) {
    constexpr int l = decltype(index)::value;
    constexpr LayerDescription d = S::layer(l);
    using L = typename Network<S>::template layer_type<l>;
    if (!status) return;
    const TensorInfo* t = found.tensor[l];
    if constexpr (folded_file<S>) {
      status = copy_folded<S, l>(t, into);
      return;
    }
    for (int o = 0; o < d.out_channels; ++o) {
      const std::size_t oi = static_cast<std::size_t>(o);
      const double scale = t[bn_weight].value(oi) / std::sqrt(t[bn_var].value(oi) + bn_eps);
      const double shift = t[bn_bias].value(oi) - t[bn_mean].value(oi) * scale;
      const scalar bias = static_cast<scalar>(t[conv_bias].value(oi) * scale + shift);
      if (!std::isfinite(bias)) {
        status = Status::error(StatusCode::bad_value, "layer %d channel %d: the folded bias overflows", l, o);
        return;
      }
      if (into) NetworkWriter::layer<l>(*into).bias[oi] = bias;
      for (int i = 0; i < d.in_channels; ++i)
        for (int k = 0; k < d.kernel; ++k) {
          const scalar w = static_cast<scalar>(t[conv_weight].value(d.torch_index(o, i, k)) * scale);
          if (!std::isfinite(w)) {
            status = Status::error(StatusCode::bad_value, "layer %d: a folded weight overflows the scalar type", l);
            return;
          }
          if constexpr (!folded_file<S>)
            if (into) NetworkWriter::layer<l>(*into).weight[L::packed_index(o, i, k)] = w;
        }
    }
  });
  return status;
}

}  // namespace detail

// Whether a file must carry the crc32 checksum (metadata.hpp) to load. Either way a checksum that
// is there must match.
enum class Checksum {
  if_present,  // a file without it (a bare PyTorch save_file) loads unchecked
  required,    // a file without it is refused: checksum_missing
};

// Loads the file's tensors into `net` in named steps, each returning at the first problem; the
// network is written only in the last, after everything has been checked.
template <class S>
Status load_safetensors(const void* bytes, std::size_t size, Network<S>& net,
                        Checksum checksum = Checksum::if_present) noexcept {
  SafetensorsView file;
  Status status = file.open(bytes, size);
  if (!status) return status;
  if (checksum == Checksum::required && !(status = require_checksum(file))) return status;
  RuntimeSettings settings;
  if (!(status = check_metadata<S>(file, settings))) return status;  // verifies the checksum first
  detail::FoundTensors<S> found;
  if (!(status = detail::collect_tensors<S>(file, found))) return status;
  if (!(status = detail::check_shapes_and_values<S>(found))) return status;
  if (!(status = detail::check_no_overlap<S>(found))) return status;
  if (!(status = detail::fold_batchnorm<S>(found, settings.bn_eps, nullptr))) return status;
  // Commit: nothing below can fail.
  detail::fold_batchnorm<S>(found, settings.bn_eps, &net);
  NetworkWriter::set_max_range(net, static_cast<typename S::scalar>(settings.max_range));
  NetworkWriter::set_risk_calibration(
      net, settings.risk_knots > 0
               ? RiskCalibration<typename S::scalar>::constant(settings.risk_knots, settings.risk_asked, settings.risk_belief)
               : RiskCalibration<typename S::scalar>{});  // checked in check_metadata
  NetworkWriter::set_loaded(net, true);
  return Status::success();
}

// Reads the whole file (one heap buffer, freed before returning; nothing throws) and loads it.
template <class S>
Status load_safetensors_file(const char* path, Network<S>& net, Checksum checksum = Checksum::if_present) noexcept {
  if (path == nullptr) return Status::error(StatusCode::bad_argument, "no weights path given");
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return Status::error(StatusCode::file_error, "cannot open '%s': %s", path, std::strerror(errno));
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  if (std::fseek(f, 0, SEEK_END) != 0)
    return Status::error(StatusCode::file_error, "cannot read '%s': not a seekable file", path);
  const long end = std::ftell(f);
  constexpr long limit = 1L << 30;
  if (end < 0 || std::fseek(f, 0, SEEK_SET) != 0)
    return Status::error(StatusCode::file_error, "cannot read '%s': %s", path, std::strerror(errno));
  if (end > limit) return Status::error(StatusCode::file_error, "'%s' is larger than 1 GiB; not a weights file", path);
  const std::size_t size = static_cast<std::size_t>(end);
  std::unique_ptr<unsigned char[]> buffer(new (std::nothrow) unsigned char[size > 0 ? size : 1]);
  if (!buffer) return Status::error(StatusCode::file_error, "cannot read '%s': out of memory", path);
  if (std::fread(buffer.get(), 1, size, f) != size)
    return Status::error(StatusCode::file_error, "cannot read '%s': %s", path,
                         std::ferror(f) ? std::strerror(errno) : "file shrank while reading");
  Status s = load_safetensors(buffer.get(), size, net, checksum);
  if (!s) return Status::error(s.code(), "%s: %s", path, s.message());
  return s;
}

}  // namespace hallucinate::io
