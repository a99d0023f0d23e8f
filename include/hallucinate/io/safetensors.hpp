// A read-only view of a .safetensors file in memory: 8-byte little-endian header length, a JSON
// header {name: {dtype, shape, data_offsets}, "__metadata__": {str: str}}, then the raw data.
// open() validates everything once; afterwards lookups cannot fail on a malformed file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "../status.hpp"
#include "dtype.hpp"
#include "json.hpp"

namespace hallucinate::io {

struct TensorInfo {
  static constexpr int max_rank = 8;
  std::string_view name;        // raw JSON text (escapes as in the file; use json::string_equals)
  std::string_view dtype_name;  // as written in the file
  DType dtype = DType::unknown;
  int rank = 0;
  std::uint64_t shape[max_rank] = {};
  std::uint64_t begin = 0, end = 0;  // byte offsets into the data section
  const unsigned char* data = nullptr;
  std::uint64_t elements() const noexcept {
    std::uint64_t n = 1;
    for (int i = 0; i < rank; ++i) n *= shape[i];
    return n;
  }
  double value(std::size_t index) const noexcept { return element_as_double(dtype, data, index); }
};

// A name cut to fit one line of a message, with "..." where it was cut.
struct ShortName {
  char text[72];
  explicit ShortName(std::string_view raw) noexcept {
    std::size_t n = 0;
    for (; n < raw.size() && n < sizeof text - 4; ++n) text[n] = raw[n];
    if (n < raw.size()) { text[n++] = '.'; text[n++] = '.'; text[n++] = '.'; }
    text[n] = '\0';
  }
};

class SafetensorsView {
 public:
  static constexpr std::size_t max_tensors = 65536;

  Status open(const void* bytes, std::size_t size) noexcept {
    bytes_ = static_cast<const unsigned char*>(bytes);
    size_ = size;
    valid_ = false;
    if (bytes_ == nullptr && size > 0) return Status::error(StatusCode::bad_argument, "no data (null pointer)");
    if (size < 8)
      return Status::error(StatusCode::truncated,
                           "%zu bytes is too short for a safetensors file (it starts with an 8-byte header length)", size);
    const std::uint64_t header_length = detail::little_endian(bytes_, 8);
    if (header_length > size - 8)
      return Status::error(StatusCode::truncated,
                           "safetensors header length %llu runs past the end of the %zu-byte file (truncated?)",
                           static_cast<unsigned long long>(header_length), size);
    header_ = std::string_view(reinterpret_cast<const char*>(bytes_ + 8), static_cast<std::size_t>(header_length));
    data_ = bytes_ + 8 + header_length;
    data_size_ = size - 8 - static_cast<std::size_t>(header_length);
    if (header_.empty() || header_[0] != '{')
      return Status::error(StatusCode::bad_header, "safetensors header does not start with '{' (not a safetensors file?)");
    std::size_t tensors = 0;
    bool seen_metadata = false;
    Status status;
    json::Reader r(header_);
    auto visit = [&](std::string_view key, json::Reader& reader) -> bool {
      if (key == "__metadata__") {
        if (seen_metadata) {
          status = Status::error(StatusCode::bad_header, "safetensors header has two __metadata__ entries");
          return false;
        }
        seen_metadata = true;
        auto ignore = [](std::string_view, std::string_view) {};
        return parse_metadata(reader, status, ignore);
      }
      if (++tensors > max_tensors) {
        status = Status::error(StatusCode::bad_header, "safetensors header lists more than %zu tensors", max_tensors);
        return false;
      }
      TensorInfo info;
      return parse_tensor(key, reader, info, status);
    };
    if (!walk(r, visit)) return status.ok() ? json_error(r) : status;
    tensor_count_ = tensors;
    valid_ = true;
    return Status::success();
  }

  bool valid() const noexcept { return valid_; }
  std::size_t tensor_count() const noexcept { return tensor_count_; }
  std::string_view header() const noexcept { return header_; }
  // The whole file as given to open(): the 8-byte length, the header and the data section.
  const unsigned char* bytes() const noexcept { return bytes_; }
  std::size_t size() const noexcept { return size_; }

  // Calls f(const TensorInfo&) for each tensor in header order; f returns false to stop.
  template <class F>
  void for_each_tensor(F&& f) const noexcept {
    if (!valid_) return;
    json::Reader r(header_);
    Status ignored;
    walk(r, [&](std::string_view key, json::Reader& reader) -> bool {
      if (key == "__metadata__") return reader.skip_value();
      TensorInfo info;
      return parse_tensor(key, reader, info, ignored) && f(static_cast<const TensorInfo&>(info));
    });
  }

  bool find(std::string_view name, TensorInfo& out) const noexcept {
    bool found = false;
    for_each_tensor([&](const TensorInfo& t) {
      if (json::string_equals(t.name, name)) {
        out = t;
        found = true;
        return false;
      }
      return true;
    });
    return found;
  }

  // Calls f(key_raw, value_raw) for each metadata entry (raw JSON strings).
  template <class F>
  void for_each_metadata(F&& f) const noexcept {
    if (!valid_) return;
    json::Reader r(header_);
    Status ignored;
    walk(r, [&](std::string_view key, json::Reader& reader) -> bool {
      if (key != "__metadata__") return reader.skip_value();
      return parse_metadata(reader, ignored, f);
    });
  }

  // How many metadata entries have this key (a well-formed file has at most one).
  std::size_t metadata_count(std::string_view key) const noexcept {
    std::size_t n = 0;
    for_each_metadata([&](std::string_view k, std::string_view) { n += json::string_equals(k, key) ? 1 : 0; });
    return n;
  }

  // The decoded metadata value for `key` in out (NUL-terminated); false if absent or too long.
  bool metadata(std::string_view key, char* out, std::size_t capacity, std::size_t& length) const noexcept {
    bool found = false;
    for_each_metadata([&](std::string_view k, std::string_view v) {
      if (!found && json::string_equals(k, key)) found = json::decode_string(v, out, capacity, length);
    });
    return found;
  }

 private:
  // Visits each top-level key; the visitor must consume the value.
  template <class Visit>
  static bool walk(json::Reader& r, Visit&& visit) noexcept {
    if (!r.expect('{', "expected '{'")) return false;
    if (!r.accept('}')) {
      do {
        std::string_view key;
        if (!r.string(key) || !r.expect(':', "expected ':' after a key")) return false;
        if (!visit(key, r)) return false;
      } while (r.accept(','));
      if (!r.expect('}', "expected ',' or '}'")) return false;
    }
    if (!r.at_end()) return r.fail("text after the closing '}'");
    return true;
  }

  Status json_error(const json::Reader& r) const noexcept {
    return Status::error(StatusCode::bad_header, "malformed safetensors JSON header at byte %zu: %s",
                         r.position(), r.error());
  }

  template <class F>
  static bool parse_metadata(json::Reader& r, Status& status, F& f) noexcept {
    if (r.peek() != '{') {
      status = Status::error(StatusCode::bad_header, "safetensors __metadata__ is not an object");
      return false;
    }
    r.expect('{', "");
    if (r.accept('}')) return true;
    do {
      std::string_view key, value;
      if (!r.string(key) || !r.expect(':', "expected ':' after a key")) return false;
      if (r.peek() != '"') {
        status = Status::error(StatusCode::bad_header, "safetensors __metadata__ value of '%s' is not a string",
                               ShortName(key).text);
        return false;
      }
      if (!r.string(value)) return false;
      f(key, value);
    } while (r.accept(','));
    return r.expect('}', "expected ',' or '}'");
  }

  bool parse_tensor(std::string_view name, json::Reader& r, TensorInfo& info, Status& status) const noexcept {
    const ShortName shown(name);
    info.name = name;
    if (r.peek() != '{') {
      status = Status::error(StatusCode::bad_header, "safetensors entry '%s' is not an object", shown.text);
      return false;
    }
    r.expect('{', "");
    bool has_dtype = false, has_shape = false, has_offsets = false;
    if (!r.accept('}')) {
      do {
        std::string_view key;
        if (!r.string(key) || !r.expect(':', "expected ':' after a key")) return false;
        if (key == "dtype") {
          if (!r.string(info.dtype_name)) return false;
          info.dtype = dtype_from_name(info.dtype_name);
          has_dtype = true;
        } else if (key == "shape") {
          if (!r.expect('[', "expected '[' for a shape")) return false;
          info.rank = 0;
          if (!r.accept(']')) {
            do {
              std::uint64_t d = 0;
              if (!r.unsigned_integer(d)) return false;
              if (info.rank == TensorInfo::max_rank) {
                status = Status::error(StatusCode::bad_header, "tensor '%s' has more than %d dimensions",
                                       shown.text, TensorInfo::max_rank);
                return false;
              }
              info.shape[info.rank++] = d;
            } while (r.accept(','));
            if (!r.expect(']', "expected ',' or ']' in a shape")) return false;
          }
          has_shape = true;
        } else if (key == "data_offsets") {
          if (!r.expect('[', "expected '[' for data_offsets") || !r.unsigned_integer(info.begin) ||
              !r.expect(',', "data_offsets needs two integers") || !r.unsigned_integer(info.end) ||
              !r.expect(']', "data_offsets needs exactly two integers"))
            return false;
          has_offsets = true;
        } else if (!r.skip_value()) {
          return false;
        }
      } while (r.accept(','));
      if (!r.expect('}', "expected ',' or '}'")) return false;
    }
    if (!has_dtype || !has_shape || !has_offsets) {
      status = Status::error(StatusCode::bad_header, "tensor '%s' lacks %s", shown.text,
                             !has_dtype ? "a dtype" : !has_shape ? "a shape" : "data_offsets");
      return false;
    }
    if (info.dtype == DType::unknown) {
      status = Status::error(StatusCode::unsupported_dtype, "tensor '%s' has unknown dtype '%s'", shown.text,
                             ShortName(info.dtype_name).text);
      return false;
    }
    // Byte count, with overflow checks: a hostile shape must not wrap around.
    std::uint64_t bytes = dtype_size(info.dtype);
    for (int i = 0; i < info.rank; ++i) {
      if (info.shape[i] != 0 && bytes > UINT64_MAX / info.shape[i]) {
        status = Status::error(StatusCode::bad_offsets, "tensor '%s' shape is too large", shown.text);
        return false;
      }
      bytes *= info.shape[i];
    }
    if (info.begin > info.end || info.end - info.begin != bytes) {
      status = Status::error(StatusCode::bad_offsets,
                             "tensor '%s' data_offsets [%llu, %llu) do not hold the %llu bytes its dtype and shape need",
                             shown.text, static_cast<unsigned long long>(info.begin),
                             static_cast<unsigned long long>(info.end), static_cast<unsigned long long>(bytes));
      return false;
    }
    if (info.end > data_size_) {
      status = Status::error(StatusCode::truncated,
                             "tensor '%s' data_offsets [%llu, %llu) run past the %zu bytes of data (truncated file?)",
                             shown.text, static_cast<unsigned long long>(info.begin),
                             static_cast<unsigned long long>(info.end), data_size_);
      return false;
    }
    info.data = data_ + info.begin;
    return true;
  }

  const unsigned char* bytes_ = nullptr;
  std::size_t size_ = 0;
  std::string_view header_;
  const unsigned char* data_ = nullptr;
  std::size_t data_size_ = 0;
  std::size_t tensor_count_ = 0;
  bool valid_ = false;
};

}  // namespace hallucinate::io
