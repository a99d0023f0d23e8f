// The trainable network as a PyTorch state_dict in safetensors: the authors' key names
// (convs.{l}.weight/bias, bns.{l}.weight/bias/running_mean/running_var/num_batches_tracked) and the
// metadata the inference loader checks. The same bytes load into Network<S> (folded) and into the
// PyTorch reference AutoEncoder. Every file carries the crc32 integrity checksum the loader verifies
// (io/metadata.hpp). Files are written to a temporary name and renamed, so a failed write never leaves
// a partial weights file behind.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "../io/metadata.hpp"
#include "../io/safetensors.hpp"
#include "../status.hpp"
#include "parameters.hpp"

namespace hallucinate::train {

using Metadata = std::map<std::string, std::string>;

// One tensor to write: name, safetensors dtype, shape, little-endian bytes.
struct TensorBytes {
  std::string name, dtype;
  std::vector<std::uint64_t> shape;
  std::vector<unsigned char> bytes;
};

namespace detail {
inline void json_string(std::string& out, const std::string& s) {
  out += '"';
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  out += '"';
}
template <class T>
std::vector<unsigned char> raw_bytes(const T* values, std::size_t n) {
  std::vector<unsigned char> b(n * sizeof(T));
  if (n) std::memcpy(b.data(), values, b.size());  // x86-64 and aarch64 are little-endian, as the format
  return b;
}
template <class T>
constexpr const char* dtype_name() {
  return sizeof(T) == 4 ? "F32" : "F64";
}
template <class T>
std::string ratio_text() {
  return T::den == 1 ? std::to_string(T::num) : std::to_string(T::num) + "/" + std::to_string(T::den);
}
template <class S, class F>
std::string join_layers(int first, F&& value) {
  std::string s;
  for (int i = 0; i < S::depth; ++i) s += (i ? "," : "") + std::to_string(value(first + i));
  return s;
}
}  // namespace detail

// The settings io::check_metadata reads back (io/metadata.hpp), for spec S.
template <class S>
Metadata spec_metadata(double max_range = 30.0, double bn_eps = 1e-5) {
  Metadata m;
  m["beams"] = std::to_string(S::beams);
  m["channels"] = detail::join_layers<S>(0, [](int l) { return S::out_channels(l); });
  m["kernel"] = std::to_string(S::kernel);
  m["stride"] = std::to_string(S::stride);
  m["encoder_padding"] = detail::join_layers<S>(0, [](int l) { return S::padding(l); });
  m["decoder_padding"] = detail::join_layers<S>(S::depth, [](int l) { return S::padding(l); });
  m["output_padding"] = detail::join_layers<S>(S::depth, [](int l) { return S::output_padding(l); });
  m["skip"] = S::skip == Skip::add ? "add" : "none";
  m["gamma"] = detail::ratio_text<typename S::gamma>();
  using H = typename S::head;
  if (H::kind != HeadKind::point) m["head"] = head_name(H::kind);  // absent: the paper's point head
  if (H::kind == HeadKind::laplace_mixture) m["components"] = std::to_string(H::components);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", max_range);
  m["max_range"] = buf;
  std::snprintf(buf, sizeof buf, "%.17g", bn_eps);
  m["bn_eps"] = buf;
  return m;
}

// The state_dict tensors in PyTorch's layouts.
template <class S>
std::vector<TensorBytes> state_dict_tensors(const Parameters<S>& p) {
  using T = typename S::scalar;
  std::vector<TensorBytes> out;
  for_each_layer<S>([&](auto li) {
    constexpr int l = decltype(li)::value;
    using G = Geometry<S, l>;
    const std::string conv = std::string(torch_conv_name) + "." + std::to_string(l) + ".";
    const std::string bn = std::string(torch_batchnorm_name) + "." + std::to_string(l) + ".";
    std::vector<T> w(static_cast<std::size_t>(G::weights));
    for (int o = 0; o < G::out; ++o)
      for (int i = 0; i < G::in; ++i)
        for (int k = 0; k < G::kernel; ++k) w[G::torch_index(o, i, k)] = p.weight(l)[G::trainer_index(o, i, k)];
    const auto a = std::uint64_t(G::layer.torch_weight_shape(0)), b = std::uint64_t(G::layer.torch_weight_shape(1));
    const std::uint64_t c = static_cast<std::uint64_t>(G::out);
    const char* dt = detail::dtype_name<T>();
    out.push_back({conv + "weight", dt, {a, b, static_cast<std::uint64_t>(G::kernel)}, detail::raw_bytes(w.data(), w.size())});
    out.push_back({conv + "bias", dt, {c}, detail::raw_bytes(p.bias(l), c)});
    out.push_back({bn + "weight", dt, {c}, detail::raw_bytes(p.bn_weight(l), c)});
    out.push_back({bn + "bias", dt, {c}, detail::raw_bytes(p.bn_bias(l), c)});
    out.push_back({bn + "running_mean", dt, {c}, detail::raw_bytes(p.mean(l), c)});
    out.push_back({bn + "running_var", dt, {c}, detail::raw_bytes(p.var(l), c)});
    const std::int64_t count = p.batches_tracked;
    out.push_back({bn + "num_batches_tracked", "I64", {}, detail::raw_bytes(&count, 1)});
  });
  return out;
}

// Safetensors bytes: u64 header length, JSON header padded with spaces to 8 bytes, data. With
// `checksum` (the default) the metadata gets a "crc32" entry (any given one is replaced), written as
// "00000000" and then sealed with the CRC-32 of the whole file.
inline std::vector<unsigned char> safetensors_bytes(const std::vector<TensorBytes>& tensors, const Metadata& given,
                                                    bool checksum = true) {
  Metadata meta = given;
  if (checksum) meta[io::checksum_key] = "00000000";
  else meta.erase(io::checksum_key);
  std::string header = "{";
  bool first = true;
  std::size_t crc_at = 0;  // where the crc32 value's 8 characters start in the header
  if (!meta.empty()) {
    header += "\"__metadata__\":{";
    for (const auto& [k, v] : meta) {
      if (!first) header += ',';
      first = false;
      detail::json_string(header, k);
      header += ':';
      if (k == io::checksum_key) crc_at = header.size() + 1;  // after the opening quote
      detail::json_string(header, v);
    }
    header += '}';
    first = false;
  }
  std::uint64_t offset = 0;
  for (const auto& t : tensors) {
    if (!first) header += ',';
    first = false;
    detail::json_string(header, t.name);
    header += ":{\"dtype\":\"" + t.dtype + "\",\"shape\":[";
    for (std::size_t d = 0; d < t.shape.size(); ++d) header += (d ? "," : "") + std::to_string(t.shape[d]);
    header += "],\"data_offsets\":[" + std::to_string(offset) + "," + std::to_string(offset + t.bytes.size()) + "]}";
    offset += t.bytes.size();
  }
  header += '}';
  header.append((8 - header.size() % 8) % 8, ' ');
  const std::uint64_t n = header.size();
  std::vector<unsigned char> out(static_cast<std::size_t>(8 + n + offset));
  for (int i = 0; i < 8; ++i) out[static_cast<std::size_t>(i)] = static_cast<unsigned char>(n >> (8 * i));
  std::size_t at = 8;
  std::memcpy(out.data() + at, header.data(), header.size());
  at += header.size();
  for (const auto& t : tensors) {
    if (!t.bytes.empty()) std::memcpy(out.data() + at, t.bytes.data(), t.bytes.size());
    at += t.bytes.size();
  }
  if (checksum) io::seal_checksum_at(out.data(), out.size(), 8 + crc_at);
  return out;
}

template <class S>
std::vector<unsigned char> state_dict_bytes(const Parameters<S>& p, const Metadata& meta) {
  return safetensors_bytes(state_dict_tensors(p), meta);
}

// Writes path + ".tmp", then renames it over path: readers see the old file or the whole new one.
inline Status write_file_atomic(const std::string& path, const std::vector<unsigned char>& bytes) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return Status::error(StatusCode::file_error, "cannot write '%s': %s", tmp.c_str(), std::strerror(errno));
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    std::remove(tmp.c_str());
    return Status::error(StatusCode::file_error, "cannot write '%s' (disk full?)", tmp.c_str());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    return Status::error(StatusCode::file_error, "cannot rename '%s' to '%s': %s", tmp.c_str(), path.c_str(),
                         std::strerror(e));
  }
  return Status::success();
}

// Reads tensor `name` (any float dtype, the expected element count) into out[0..n).
template <class T>
Status read_tensor(const io::SafetensorsView& file, const std::string& name, std::size_t n, T* out) {
  io::TensorInfo t;
  if (!file.find(name, t)) return Status::error(StatusCode::missing_tensor, "tensor '%s' is missing", name.c_str());
  if (t.elements() != n)
    return Status::error(StatusCode::shape_mismatch, "tensor '%s' has %llu elements; expected %zu", name.c_str(),
                         static_cast<unsigned long long>(t.elements()), n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<T>(t.value(i));
  return Status::success();
}

// Fills p from a state_dict (the authors' keys, PyTorch layouts); p is unchanged on failure.
template <class S>
Status read_state_dict(const io::SafetensorsView& file, Parameters<S>& p) {
  using T = typename S::scalar;
  Parameters<S> q = p;
  Status status;
  for_each_layer<S>([&](auto li) {
    constexpr int l = decltype(li)::value;
    using G = Geometry<S, l>;
    if (!status) return;
    const std::string conv = std::string(torch_conv_name) + "." + std::to_string(l) + ".";
    const std::string bn = std::string(torch_batchnorm_name) + "." + std::to_string(l) + ".";
    io::TensorInfo info;
    if (file.find(conv + "weight", info)) {
      const auto a = std::uint64_t(G::layer.torch_weight_shape(0)), b = std::uint64_t(G::layer.torch_weight_shape(1));
      if (info.rank != 3 || info.shape[0] != a || info.shape[1] != b || info.shape[2] != static_cast<std::uint64_t>(G::kernel)) {
        status = Status::error(StatusCode::shape_mismatch, "tensor '%sweight' has the wrong shape for this network",
                               conv.c_str());
        return;
      }
    }
    std::vector<T> w(static_cast<std::size_t>(G::weights));
    const std::size_t c = static_cast<std::size_t>(G::out);
    if (!(status = read_tensor(file, conv + "weight", w.size(), w.data()))) return;
    for (int o = 0; o < G::out; ++o)
      for (int i = 0; i < G::in; ++i)
        for (int k = 0; k < G::kernel; ++k) q.weight(l)[G::trainer_index(o, i, k)] = w[G::torch_index(o, i, k)];
    if (!(status = read_tensor(file, conv + "bias", c, q.bias(l)))) return;
    if (!(status = read_tensor(file, bn + "weight", c, q.bn_weight(l)))) return;
    if (!(status = read_tensor(file, bn + "bias", c, q.bn_bias(l)))) return;
    if (!(status = read_tensor(file, bn + "running_mean", c, q.mean(l)))) return;
    if (!(status = read_tensor(file, bn + "running_var", c, q.var(l)))) return;
    if (file.find(bn + "num_batches_tracked", info) && info.elements() == 1)
      q.batches_tracked = static_cast<long long>(info.value(0));
  });
  if (status) p = std::move(q);
  return status;
}

}  // namespace hallucinate::train
