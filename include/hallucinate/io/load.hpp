// Loads a PyTorch state_dict (the authors' key names) from safetensors bytes or a file into a
// Network<Spec>, folding each BatchNorm into its convolution. The network is written only after the
// whole file has been validated, so a failed load leaves it exactly as it was.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <string_view>
#include <utility>

#include "../network.hpp"
#include "../status.hpp"
#include "metadata.hpp"
#include "safetensors.hpp"

namespace hallucinate::io {

namespace detail {

// The tensors of one layer l: convs.l.{weight,bias} and bns.l.{weight,bias,running_mean,running_var,
// num_batches_tracked}.
enum Field { conv_weight, conv_bias, bn_weight, bn_bias, bn_mean, bn_var, bn_count, field_count };
constexpr const char* field_names[field_count] = {"weight", "bias", "weight", "bias", "running_mean", "running_var",
                                                  "num_batches_tracked"};

// "convs.3.bias" -> layer 3, conv_bias. False for any other name.
inline bool parse_tensor_name(std::string_view name, int& layer, Field& field) noexcept {
  bool conv;
  if (name.substr(0, 6) == "convs.") {
    conv = true;
    name.remove_prefix(6);
  } else if (name.substr(0, 4) == "bns.") {
    conv = false;
    name.remove_prefix(4);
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
  for (int f = conv ? 0 : 2; f < (conv ? 2 : static_cast<int>(field_count)); ++f) {
    if (rest == field_names[f]) {
      field = static_cast<Field>(f);
      return true;
    }
  }
  return false;
}

template <class S, class F, int... l>
void for_each_layer_index(F&& f, std::integer_sequence<int, l...>) {
  (f(std::integral_constant<int, l>{}), ...);
}
template <class S, class F>
void for_each_layer_index(F&& f) {
  for_each_layer_index<S>(std::forward<F>(f), std::make_integer_sequence<int, S::layers>{});
}

inline void format_shape(const TensorInfo& t, char* out, std::size_t capacity) noexcept {
  std::size_t at = 0;
  at += static_cast<std::size_t>(std::snprintf(out, capacity, "["));
  for (int i = 0; i < t.rank && at + 24 < capacity; ++i)
    at += static_cast<std::size_t>(std::snprintf(out + at, capacity - at, i ? ", %llu" : "%llu",
                                                 static_cast<unsigned long long>(t.shape[i])));
  std::snprintf(out + at, capacity - at, "]");
}

}  // namespace detail

template <class S>
Status load_safetensors(const void* bytes, std::size_t size, Network<S>& net) noexcept {
  using scalar = typename S::scalar;
  constexpr int layers = S::layers;
  SafetensorsView file;
  Status status = file.open(bytes, size);
  if (!status) return status;

  RuntimeSettings settings;
  if (!(status = check_metadata<S>(file, settings))) return status;

  // Pass 1: every tensor is one we expect, once, with the right shape and finite values.
  TensorInfo found[layers][detail::field_count];
  bool have[layers][detail::field_count] = {};
  file.for_each_tensor([&](const TensorInfo& t) {
    char name[128];
    std::size_t length = 0;
    int l = -1;
    detail::Field f = detail::conv_weight;
    const ShortName shown(t.name);
    if (!json::decode_string(t.name, name, sizeof name, length) ||
        !detail::parse_tensor_name(std::string_view(name, length), l, f)) {
      status = Status::error(StatusCode::unexpected_tensor,
                             "unexpected tensor '%s': this network has only convs.{0..%d}.{weight,bias} and "
                             "bns.{0..%d}.{weight,bias,running_mean,running_var,num_batches_tracked}",
                             shown.text, layers - 1, layers - 1);
      return false;
    }
    if (l >= layers) {
      status = Status::error(StatusCode::unexpected_tensor,
                             "unexpected tensor '%s': this network has %d layers (0..%d); the file's model is deeper",
                             shown.text, layers, layers - 1);
      return false;
    }
    if (have[l][f]) {
      status = Status::error(StatusCode::duplicate_tensor, "tensor '%s' appears twice in the file", shown.text);
      return false;
    }
    have[l][f] = true;
    found[l][f] = t;
    if (f == detail::bn_count) return t.elements() <= 1 || (status = Status::error(StatusCode::shape_mismatch,
                                              "tensor '%s' should be a scalar", shown.text), false);
    if (!dtype_is_float(t.dtype)) {
      status = Status::error(StatusCode::unsupported_dtype, "tensor '%s' has dtype %s; expected F32, F64, F16 or BF16",
                             shown.text, ShortName(t.dtype_name).text);
      return false;
    }
    return true;
  });
  if (!status) return status;

  // Shapes, presence and values, layer by layer (the shapes depend on the compile-time layer type).
  detail::for_each_layer_index<S>([&](auto index) {
    constexpr int l = decltype(index)::value;
    using L = typename Network<S>::template layer_type<l>;
    if (!status) return;
    for (int f = 0; f < detail::bn_count; ++f) {
      if (!have[l][f]) {
        status = Status::error(StatusCode::missing_tensor, "tensor '%s.%d.%s' is missing from the file",
                               f < detail::bn_weight ? "convs" : "bns", l, detail::field_names[f]);
        return;
      }
      const TensorInfo& t = found[l][f];
      std::uint64_t want[3] = {static_cast<std::uint64_t>(L::out_channels), 0, 0};
      int rank = 1;
      if (f == detail::conv_weight) {
        rank = 3;
        // Conv1d: [out, in, k]; ConvTranspose1d: [in, out, k].
        want[0] = static_cast<std::uint64_t>(L::transposed ? L::in_channels : L::out_channels);
        want[1] = static_cast<std::uint64_t>(L::transposed ? L::out_channels : L::in_channels);
        want[2] = static_cast<std::uint64_t>(L::kernel);
      }
      bool same = t.rank == rank;
      for (int d = 0; same && d < rank; ++d) same = t.shape[d] == want[d];
      if (!same) {
        char got[96], expected[96];
        detail::format_shape(t, got, sizeof got);
        TensorInfo e;
        e.rank = rank;
        for (int d = 0; d < rank; ++d) e.shape[d] = want[d];
        detail::format_shape(e, expected, sizeof expected);
        status = Status::error(StatusCode::shape_mismatch, "tensor '%s' has shape %s; this network expects %s",
                               ShortName(t.name).text, got, expected);
        return;
      }
      const std::uint64_t n = t.elements();
      for (std::uint64_t i = 0; i < n; ++i) {
        const double v = t.value(static_cast<std::size_t>(i));
        if (!std::isfinite(v)) {
          status = Status::error(StatusCode::bad_value, "tensor '%s' element %llu is %s", ShortName(t.name).text,
                                 static_cast<unsigned long long>(i), std::isnan(v) ? "NaN" : "infinite");
          return;
        }
        if (f == detail::bn_var && v < 0) {
          status = Status::error(StatusCode::bad_value, "tensor '%s' element %llu is negative (%g): a variance cannot be",
                                 ShortName(t.name).text, static_cast<unsigned long long>(i), v);
          return;
        }
      }
    }
  });
  if (!status) return status;

  // No two tensors may share bytes (a corrupt or hand-made file could alias them).
  {
    const TensorInfo* all[layers * detail::field_count];
    int count = 0;
    for (int l = 0; l < layers; ++l)
      for (int f = 0; f < detail::field_count; ++f)
        if (have[l][f] && found[l][f].end > found[l][f].begin) all[count++] = &found[l][f];
    for (int i = 1; i < count; ++i)  // insertion sort by begin: at most a few dozen entries
      for (int j = i; j > 0 && all[j]->begin < all[j - 1]->begin; --j) std::swap(all[j], all[j - 1]);
    for (int i = 1; i < count; ++i)
      if (all[i]->begin < all[i - 1]->end)
        return Status::error(StatusCode::bad_offsets, "tensors '%s' and '%s' overlap in the data section",
                             ShortName(all[i - 1]->name).text, ShortName(all[i]->name).text);
  }

  // Pass 2 (check) and pass 3 (write): fold BatchNorm, y = g (conv(x) - mean) / sqrt(var + eps) + b.
  auto fold = [&](auto index, bool write) {
    constexpr int l = decltype(index)::value;
    using L = typename Network<S>::template layer_type<l>;
    if (!status) return;
    const TensorInfo* t = found[l];
    for (int o = 0; o < L::out_channels; ++o) {
      const std::size_t oi = static_cast<std::size_t>(o);
      const double scale = t[detail::bn_weight].value(oi) / std::sqrt(t[detail::bn_var].value(oi) + settings.bn_eps);
      const double shift = t[detail::bn_bias].value(oi) - t[detail::bn_mean].value(oi) * scale;
      const scalar bias = static_cast<scalar>(t[detail::conv_bias].value(oi) * scale + shift);
      if (!std::isfinite(bias)) {
        status = Status::error(StatusCode::bad_value, "layer %d channel %d: the folded bias overflows", l, o);
        return;
      }
      if (write) net.template layer<l>().bias[oi] = bias;
      for (int i = 0; i < L::in_channels; ++i)
        for (int k = 0; k < L::kernel; ++k) {
          const std::size_t src = L::transposed
              ? (static_cast<std::size_t>(i) * L::out_channels + oi) * L::kernel + static_cast<std::size_t>(k)
              : (oi * L::in_channels + static_cast<std::size_t>(i)) * L::kernel + static_cast<std::size_t>(k);
          const scalar w = static_cast<scalar>(t[detail::conv_weight].value(src) * scale);
          if (!std::isfinite(w)) {
            status = Status::error(StatusCode::bad_value, "layer %d: a folded weight overflows the scalar type", l);
            return;
          }
          if (write) net.template layer<l>().weight[L::packed_index(o, i, k)] = w;
        }
    }
  };
  detail::for_each_layer_index<S>([&](auto index) { fold(index, false); });
  if (!status) return status;
  detail::for_each_layer_index<S>([&](auto index) { fold(index, true); });
  net.set_max_range(static_cast<scalar>(settings.max_range));
  net.set_loaded(true);
  return Status::success();
}

// Reads the whole file (one heap buffer, freed before returning; nothing throws) and loads it.
template <class S>
Status load_safetensors_file(const char* path, Network<S>& net) noexcept {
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
  Status s = load_safetensors(buffer.get(), size, net);
  if (!s) return Status::error(s.code(), "%s: %s", path, s.message());
  return s;
}

}  // namespace hallucinate::io
