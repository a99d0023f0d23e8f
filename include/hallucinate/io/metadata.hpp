// The model settings a weights file's __metadata__ may carry, parsed and checked against a Spec.
// Keys (all optional, values are strings): beams, channels ("16,32,64,128"), kernel, stride,
// encoder_padding, decoder_padding, output_padding (lists, one per layer), skip ("add" | "none"),
// gamma ("2", "1/2", "0.5"), head ("point" | "laplace" | "laplace_mixture", head.hpp), components
// (a mixture's K), max_range (metres), bn_eps, crc32 (the integrity checksum, below), weight_storage
// ("fp16" | "int8": the folded layers in that storage, io/load.hpp; absent: the PyTorch state_dict),
// risk_calibration ("0.01:0.0036,0.05:0.0323,...": a distributional head's knots, asked level:belief
// level, at most 1023 characters; risk_calibration.hpp). Other keys (provenance, default_risk, ...) are free-form.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string_view>

#include "../risk_calibration.hpp"
#include "../spec.hpp"
#include "../status.hpp"
#include "crc32.hpp"
#include "safetensors.hpp"

namespace hallucinate::io {

namespace detail {
inline bool parse_int_list(std::string_view text, int* out, int capacity, int& count) noexcept {
  count = 0;
  std::size_t pos = 0;
  while (true) {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '[')) ++pos;
    int v = 0;
    const auto r = std::from_chars(text.data() + pos, text.data() + text.size(), v);
    if (r.ec != std::errc() || count == capacity) return false;
    out[count++] = v;
    pos = static_cast<std::size_t>(r.ptr - text.data());
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == ']')) ++pos;
    if (pos == text.size()) return true;
    if (text[pos] != ',') return false;
    ++pos;
  }
}
inline bool parse_number(std::string_view text, double& v) noexcept {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && std::isfinite(v);
}
// "a:m,a:m,...": up to `capacity` pairs of numbers; false if the text is not that.
inline bool parse_number_pairs(std::string_view text, double* first, double* second, int capacity, int& count) noexcept {
  count = 0;
  while (true) {
    const std::size_t comma = text.find(',');
    const std::string_view pair = text.substr(0, comma);
    const std::size_t colon = pair.find(':');
    if (colon == std::string_view::npos || count == capacity ||
        !parse_number(pair.substr(0, colon), first[count]) || !parse_number(pair.substr(colon + 1), second[count]))
      return false;
    ++count;
    if (comma == std::string_view::npos) return true;
    text.remove_prefix(comma + 1);
  }
}
// "2", "0.5", "1/2"
inline bool parse_ratio(std::string_view text, double& v) noexcept {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) return parse_number(text, v);
  double n = 0, d = 0;
  if (!parse_number(text.substr(0, slash), n) || !parse_number(text.substr(slash + 1), d) || d == 0) return false;
  v = n / d;
  return true;
}
}  // namespace detail

// The integrity checksum: an optional metadata entry "crc32" whose value is 8 lowercase hex digits,
// the CRC-32 (zlib.crc32) of the WHOLE file - length, header, data - with those 8 characters read as
// '0'. A writer serialises "crc32":"00000000", then patches the CRC in place (seal_checksum; the
// length does not change). The loader verifies it when present; a file without it (a bare PyTorch
// save_file) loads unchecked, unless the caller requires it (require_checksum).
inline constexpr const char* checksum_key = "crc32";

namespace detail {
// The raw value of the first crc32 entry in `raw`; returns how many entries there are.
inline std::size_t checksum_entry(const SafetensorsView& file, std::string_view& raw) noexcept {
  std::size_t n = 0;
  file.for_each_metadata([&](std::string_view k, std::string_view v) {
    if (json::string_equals(k, checksum_key) && n++ == 0) raw = v;
  });
  return n;
}
inline bool parse_hex8(std::string_view raw, std::uint32_t& v) noexcept {
  if (raw.size() != 8) return false;
  v = 0;
  for (const char c : raw) {
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (d < 0) return false;
    v = v << 4 | static_cast<std::uint32_t>(d);
  }
  return true;
}
// The CRC-32 of the file with the 8 bytes at `at` (at + 8 <= size) read as '0'.
inline std::uint32_t file_crc32(const unsigned char* bytes, std::size_t size, std::size_t at) noexcept {
  constexpr char zeros[8] = {'0', '0', '0', '0', '0', '0', '0', '0'};
  return crc32(bytes + at + 8, size - at - 8, crc32(zeros, 8, crc32(bytes, at)));
}
}  // namespace detail

// Checks the crc32 entry of an open view, if it has one: exactly one entry, 8 lowercase hex digits,
// equal to the CRC of the file's bytes. No allocation.
inline Status verify_checksum(const SafetensorsView& file) noexcept {
  if (!file.valid()) return Status::error(StatusCode::bad_argument, "verify_checksum: the view is not open");
  std::string_view raw;
  const std::size_t n = detail::checksum_entry(file, raw);
  if (n == 0) return Status::success();
  if (n > 1) return Status::error(StatusCode::bad_header, "metadata key '%s' appears %zu times", checksum_key, n);
  std::uint32_t stated = 0;
  if (!detail::parse_hex8(raw, stated))
    return Status::error(StatusCode::bad_metadata, "metadata '%s' = '%s' is not 8 lowercase hex digits", checksum_key,
                         ShortName(raw).text);
  const std::size_t at = static_cast<std::size_t>(raw.data() - reinterpret_cast<const char*>(file.bytes()));
  const std::uint32_t actual = detail::file_crc32(file.bytes(), file.size(), at);
  if (actual != stated)
    return Status::error(StatusCode::checksum_mismatch,
                         "weights file checksum mismatch: %s says %08lx, the file gives %08lx (the file is damaged)",
                         checksum_key, static_cast<unsigned long>(stated), static_cast<unsigned long>(actual));
  return Status::success();
}

// For a caller that refuses an unchecked file (load_safetensors with Checksum::required): the view
// must carry a crc32 entry; verify_checksum then says whether it matches.
inline Status require_checksum(const SafetensorsView& file) noexcept {
  if (!file.valid()) return Status::error(StatusCode::bad_argument, "require_checksum: the view is not open");
  std::string_view raw;
  if (detail::checksum_entry(file, raw) == 0)
    return Status::error(StatusCode::checksum_missing,
                         "weights file has no '%s' checksum and this load requires one (python/add_checksum.py adds it)",
                         checksum_key);
  return Status::success();
}

// For writers that know where the 8 value characters of their crc32 entry are (bytes[at, at + 8),
// at + 8 <= size): writes the file's CRC-32 there as 8 lowercase hex digits.
inline void seal_checksum_at(unsigned char* bytes, std::size_t size, std::size_t at) noexcept {
  const std::uint32_t crc = detail::file_crc32(bytes, size, at);
  constexpr char hex[] = "0123456789abcdef";
  for (int i = 0; i < 8; ++i)
    bytes[at + static_cast<std::size_t>(i)] = static_cast<unsigned char>(hex[(crc >> (28 - 4 * i)) & 0xFu]);
}

// For writers: sets the value of the file's crc32 entry (which must be there, once, 8 characters
// long, e.g. "00000000") to the file's CRC-32, in place. Afterwards verify_checksum accepts it.
inline Status seal_checksum(unsigned char* bytes, std::size_t size) noexcept {
  SafetensorsView file;
  Status s = file.open(bytes, size);
  if (!s) return s;
  std::string_view raw;
  const std::size_t n = detail::checksum_entry(file, raw);
  if (n != 1)
    return Status::error(n == 0 ? StatusCode::bad_argument : StatusCode::bad_header,
                         "cannot seal: the file has %zu '%s' metadata entries; expected 1", n, checksum_key);
  if (raw.size() != 8)
    return Status::error(StatusCode::bad_metadata, "cannot seal: metadata '%s' must hold 8 characters", checksum_key);
  seal_checksum_at(bytes, size, static_cast<std::size_t>(raw.data() - reinterpret_cast<const char*>(bytes)));
  return Status::success();
}

// Settings that are not part of the type: read from the file, with PyTorch's and the paper's defaults.
struct RuntimeSettings {
  double max_range = 30.0;
  double bn_eps = 1e-5;
  // A distributional head's risk calibration knots (risk_calibration.hpp); none: the identity.
  int risk_knots = 0;
  RiskCalibration<double>::Knots risk_asked{}, risk_belief{};
};

template <class S>
Status check_metadata(const SafetensorsView& file, RuntimeSettings& settings) noexcept {
  // The checksum first: a damaged file is reported as damaged, not by whichever field the damage hit.
  if (Status c = verify_checksum(file); !c) return c;
  char value[1024];  // a risk_calibration of 32 knots at 9 significant digits fits
  std::size_t length = 0;
  // A known key must appear at most once (readers differ on which duplicate wins) and fit the buffer
  // (a value cut short must not read as an absent key).
  Status bad;
  auto get = [&](const char* key) {
    const std::size_t n = file.metadata_count(key);
    if (n == 0 || !bad.ok()) return false;
    if (n > 1) {
      bad = Status::error(StatusCode::bad_header, "metadata key '%s' appears %zu times", key, n);
      return false;
    }
    if (!file.metadata(key, value, sizeof value, length)) {
      bad = Status::error(StatusCode::bad_metadata, "metadata '%s' is longer than %zu characters", key, sizeof value - 1);
      return false;
    }
    return true;
  };
  auto text = [&]() { return std::string_view(value, length); };

  auto check_int = [&](const char* key, int expected) -> Status {
    if (!get(key)) return bad;
    int v[1], n = 0;
    if (!detail::parse_int_list(text(), v, 1, n) || n != 1)
      return Status::error(StatusCode::bad_metadata, "metadata '%s' = '%s' is not an integer", key, value);
    if (v[0] != expected)
      return Status::error(StatusCode::metadata_mismatch, "metadata '%s' is %d but this network's spec has %d", key,
                           v[0], expected);
    return Status::success();
  };
  // One value per layer, from the spec's accessor over layers [first, first + S::depth).
  auto check_list = [&](const char* key, auto spec_value) -> Status {
    if (!get(key)) return bad;
    int v[64], n = 0;
    if (!detail::parse_int_list(text(), v, 64, n))
      return Status::error(StatusCode::bad_metadata, "metadata '%s' = '%s' is not a list of integers", key, value);
    bool same = n == S::depth;
    for (int i = 0; same && i < n; ++i) same = v[i] == spec_value(i);
    if (!same) {
      char expected[160];
      std::size_t at = 0;
      for (int i = 0; i < S::depth && at + 12 < sizeof expected; ++i)
        at += static_cast<std::size_t>(std::snprintf(expected + at, sizeof expected - at, i ? ",%d" : "%d", spec_value(i)));
      return Status::error(StatusCode::metadata_mismatch, "metadata '%s' is '%s' but this network's spec has '%s'",
                           key, value, expected);
    }
    return Status::success();
  };

  Status s;
  if (!(s = check_int("beams", S::trained_beams))) return s;
  if (!(s = check_int("kernel", S::kernel))) return s;
  if (!(s = check_int("stride", S::stride))) return s;
  if (!(s = check_list("channels", [](int i) { return S::out_channels(i); }))) return s;
  if (!(s = check_list("encoder_padding", [](int i) { return S::padding(i); }))) return s;
  if (!(s = check_list("decoder_padding", [](int i) { return S::padding(S::depth + i); }))) return s;
  if (!(s = check_list("output_padding", [](int i) { return S::output_padding(S::depth + i); }))) return s;

  if (get("skip")) {
    const bool add = text() == "add", none = text() == "none";
    if (!add && !none)
      return Status::error(StatusCode::bad_metadata, "metadata 'skip' = '%s'; expected 'add' or 'none'", value);
    if (add != (S::skip == Skip::add))
      return Status::error(StatusCode::metadata_mismatch, "metadata 'skip' is '%s' but this network's spec has '%s'",
                           value, S::skip == Skip::add ? "add" : "none");
  }
  // The head. A file that states its model (any key above) but no head was written for the paper's
  // point head, as every file before heads existed; a file that states nothing (a bare state_dict)
  // is left to the tensor shapes, whose last layer has the head's channels.
  {
    using H = typename S::head;
    constexpr const char* model_keys[] = {"beams", "channels", "kernel", "stride", "encoder_padding",
                                          "decoder_padding", "output_padding", "skip", "gamma"};
    bool states_model = false;
    for (const char* key : model_keys) states_model = states_model || file.metadata_count(key) > 0;
    HeadKind kind = HeadKind::point;
    bool known = states_model;
    if (get("head")) {
      const std::string_view h = text();
      if (h == "point") kind = HeadKind::point;
      else if (h == "laplace") kind = HeadKind::laplace;
      else if (h == "laplace_mixture") kind = HeadKind::laplace_mixture;
      else
        return Status::error(StatusCode::bad_metadata,
                             "metadata 'head' = '%s'; expected 'point', 'laplace' or 'laplace_mixture'", value);
      known = true;
    }
    if (!bad) return bad;
    if (known && kind != H::kind)
      return Status::error(StatusCode::head_mismatch, "weights file has a %s head%s, the spec a %s head", head_name(kind),
                           file.metadata_count("head") ? "" : " (no 'head' metadata)", head_name(H::kind));
    if (get("components")) {
      int v[1], n = 0;
      if (!detail::parse_int_list(text(), v, 1, n) || n != 1 || v[0] < 1)
        return Status::error(StatusCode::bad_metadata, "metadata 'components' = '%s' is not a positive integer", value);
      if (v[0] != H::components)
        return Status::error(StatusCode::head_mismatch,
                             "weights file has a head of %d components, the spec a %s head of %d", v[0],
                             head_name(H::kind), H::components);
    }
    if (!bad) return bad;
  }
  if (get("gamma")) {
    double g = 0;
    if (!detail::parse_ratio(text(), g) || !(g > 0))
      return Status::error(StatusCode::bad_metadata, "metadata 'gamma' = '%s' is not a positive number", value);
    const double expected = static_cast<double>(S::gamma::num) / static_cast<double>(S::gamma::den);
    if (std::fabs(g - expected) > 1e-9 * expected)
      return Status::error(StatusCode::metadata_mismatch, "metadata 'gamma' is '%s' but this network's spec has %lld/%lld",
                           value, static_cast<long long>(S::gamma::num), static_cast<long long>(S::gamma::den));
  }
  if (get("max_range")) {
    using T = typename S::scalar;
    // The scalar type must hold it, and its reciprocal (the input scale), as finite positive values.
    const bool ok = detail::parse_number(text(), settings.max_range) && settings.max_range > 0 &&
                    std::isfinite(static_cast<T>(settings.max_range)) && static_cast<T>(settings.max_range) > T(0) &&
                    std::isfinite(T(1) / static_cast<T>(settings.max_range)) && T(1) / static_cast<T>(settings.max_range) > T(0);
    if (!ok)
      return Status::error(StatusCode::bad_metadata,
                           "metadata 'max_range' = '%s' is not a positive number of metres this scalar type can hold", value);
  }
  // The weight storage must be the spec's: an int8 file read as floats (or floats as int8) would be garbage.
  {
    constexpr const char* spec_storage = weight_storage_name<typename S::weight_storage>();
    const char* file_storage = "float";
    if (get("weight_storage")) {
      const std::string_view w = text();
      if (w == "fp16") file_storage = "fp16";
      else if (w == "int8") file_storage = "int8";
      else
        return Status::error(StatusCode::bad_metadata, "metadata 'weight_storage' = '%s'; expected 'fp16' or 'int8'",
                             value);
    }
    if (!bad) return bad;
    if (std::string_view(file_storage) != spec_storage)
      return Status::error(StatusCode::storage_mismatch,
                           "weights file stores %s weights%s, the spec %s weights (python/quantise_weights.py writes "
                           "fp16 and int8 files)",
                           file_storage, file.metadata_count("weight_storage") ? "" : " (no 'weight_storage' metadata)",
                           spec_storage);
  }
  if (get("bn_eps")) {
    if (!detail::parse_number(text(), settings.bn_eps) || !(settings.bn_eps > 0))
      return Status::error(StatusCode::bad_metadata, "metadata 'bn_eps' = '%s' is not a positive number", value);
  }
  if (get("risk_calibration")) {
    using C = RiskCalibration<typename S::scalar>;
    if constexpr (!is_distribution_head<typename S::head>) {
      return Status::error(StatusCode::metadata_mismatch,
                           "metadata 'risk_calibration' is given but a point head has no risk levels");
    } else {
      int n = 0;
      if (!detail::parse_number_pairs(text(), settings.risk_asked.data(), settings.risk_belief.data(), C::capacity, n))
        return Status::error(StatusCode::bad_metadata,
                             "metadata 'risk_calibration' is not up to %d pairs 'asked:belief' of numbers, comma-separated",
                             C::capacity);
      const typename C::Check c = C::first_bad_knot(n, settings.risk_asked, settings.risk_belief);
      if (c.fault != C::Fault::none) {
        C probe;
        return C::from_knots(settings.risk_asked.data(), settings.risk_belief.data(), n, probe);  // its message
      }
      settings.risk_knots = n;
    }
  }
  return bad;
}

}  // namespace hallucinate::io
