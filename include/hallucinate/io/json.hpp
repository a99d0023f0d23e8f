// A small allocation-free JSON reader, enough for a safetensors header: it walks the text in place,
// hands out strings as raw views (escapes left in; compare with json::string_equals), and never
// recurses deeper than max_depth, so no file can exhaust the stack.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace hallucinate::json {

constexpr int max_depth = 64;

class Reader {
 public:
  explicit Reader(std::string_view text) noexcept : text_(text) {}

  std::size_t position() const noexcept { return pos_; }
  bool failed() const noexcept { return failed_; }
  const char* error() const noexcept { return error_; }
  bool at_end() noexcept {
    skip_space();
    return pos_ == text_.size();
  }

  // Consumes `c` (after whitespace) or fails.
  bool expect(char c, const char* what) noexcept {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return fail(what);
  }
  // Consumes `c` if it is next; no failure otherwise.
  bool accept(char c) noexcept {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  char peek() noexcept {
    skip_space();
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }

  // A string; `raw` receives the text between the quotes, escapes not decoded.
  bool string(std::string_view& raw) noexcept {
    if (!expect('"', "expected a string")) return false;
    const std::size_t begin = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '"') {
        raw = text_.substr(begin, pos_ - begin);
        ++pos_;
        return true;
      }
      if (static_cast<unsigned char>(c) < 0x20) return fail("control character inside a string");
      if (c == '\\') {
        if (++pos_ >= text_.size()) break;
        const char e = text_[pos_];
        if (e == 'u') {
          for (int i = 0; i < 4; ++i) {
            if (++pos_ >= text_.size() || hex(text_[pos_]) < 0) return fail("bad \\u escape in a string");
          }
        } else if (e != '"' && e != '\\' && e != '/' && e != 'b' && e != 'f' && e != 'n' && e != 'r' &&
                   e != 't') {
          return fail("bad escape in a string");
        }
      }
      ++pos_;
    }
    return fail("unterminated string");
  }

  // A non-negative integer that fits in 64 bits (shapes and offsets are nothing else).
  bool unsigned_integer(std::uint64_t& value) noexcept {
    skip_space();
    if (pos_ >= text_.size() || text_[pos_] < '0' || text_[pos_] > '9') return fail("expected a non-negative integer");
    value = 0;
    while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
      const std::uint64_t digit = static_cast<std::uint64_t>(text_[pos_] - '0');
      if (value > (UINT64_MAX - digit) / 10) return fail("integer too large");
      value = value * 10 + digit;
      ++pos_;
    }
    if (pos_ < text_.size() && (text_[pos_] == '.' || text_[pos_] == 'e' || text_[pos_] == 'E'))
      return fail("expected an integer, found a fraction");
    return true;
  }

  // Skips any JSON value (for keys this reader does not need), depth-limited.
  bool skip_value(int depth = 0) noexcept {
    if (depth > max_depth) return fail("nesting too deep");
    const char c = peek();
    if (c == '"') {
      std::string_view ignored;
      return string(ignored);
    }
    if (c == '{' || c == '[') {
      const char close = c == '{' ? '}' : ']';
      ++pos_;
      if (accept(close)) return true;
      do {
        if (c == '{') {
          std::string_view key;
          if (!string(key) || !expect(':', "expected ':' after a key")) return false;
        }
        if (!skip_value(depth + 1)) return false;
      } while (accept(','));
      return expect(close, c == '{' ? "expected ',' or '}'" : "expected ',' or ']'");
    }
    if (c == 't') return word("true");
    if (c == 'f') return word("false");
    if (c == 'n') return word("null");
    return number();
  }

  bool fail(const char* what) noexcept {
    if (!failed_) {
      failed_ = true;
      error_ = what;
    }
    return false;
  }

 private:
  static int hex(char c) noexcept {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }
  void skip_space() noexcept {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }
  bool word(std::string_view w) noexcept {
    if (text_.substr(pos_, w.size()) != w) return fail("unexpected character");
    pos_ += w.size();
    return true;
  }
  bool number() noexcept {  // JSON grammar, value not needed
    const std::size_t begin = pos_;
    if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
    const std::size_t digits = pos_;
    while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
    if (pos_ == digits) {
      pos_ = begin;
      return fail("unexpected character");
    }
    if (pos_ < text_.size() && text_[pos_] == '.') {
      const std::size_t f = ++pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      if (pos_ == f) return fail("bad number");
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      const std::size_t e = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      if (pos_ == e) return fail("bad number");
    }
    return true;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  bool failed_ = false;
  const char* error_ = "";
};

// Decodes a raw JSON string (as Reader::string gives it) into out; false if it does not fit.
// \uXXXX becomes UTF-8; surrogate pairs are combined, lone surrogates become U+FFFD.
inline bool decode_string(std::string_view raw, char* out, std::size_t capacity, std::size_t& length) noexcept {
  length = 0;
  auto put = [&](char c) {
    if (length + 1 >= capacity) return false;
    out[length++] = c;
    return true;
  };
  auto hex4 = [&](std::size_t at) {
    unsigned v = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const char c = raw[at + i];
      v = v * 16 + static_cast<unsigned>(c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10);
    }
    return v;
  };
  for (std::size_t i = 0; i < raw.size(); ++i) {
    char c = raw[i];
    if (c != '\\') {
      if (!put(c)) return false;
      continue;
    }
    c = raw[++i];  // Reader::string validated every escape
    if (c != 'u') {
      const char plain = c == 'b' ? '\b' : c == 'f' ? '\f' : c == 'n' ? '\n' : c == 'r' ? '\r' : c == 't' ? '\t' : c;
      if (!put(plain)) return false;
      continue;
    }
    unsigned code = hex4(i + 1);
    i += 4;
    if (code >= 0xD800 && code <= 0xDBFF && i + 6 < raw.size() && raw[i + 1] == '\\' && raw[i + 2] == 'u') {
      const unsigned low = hex4(i + 3);
      if (low >= 0xDC00 && low <= 0xDFFF) {
        code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
        i += 6;
      }
    }
    if (code >= 0xD800 && code <= 0xDFFF) code = 0xFFFD;
    bool fits = true;
    if (code < 0x80) {
      fits = put(static_cast<char>(code));
    } else if (code < 0x800) {
      fits = put(static_cast<char>(0xC0 | (code >> 6))) && put(static_cast<char>(0x80 | (code & 0x3F)));
    } else if (code < 0x10000) {
      fits = put(static_cast<char>(0xE0 | (code >> 12))) && put(static_cast<char>(0x80 | ((code >> 6) & 0x3F))) &&
             put(static_cast<char>(0x80 | (code & 0x3F)));
    } else {
      fits = put(static_cast<char>(0xF0 | (code >> 18))) && put(static_cast<char>(0x80 | ((code >> 12) & 0x3F))) &&
             put(static_cast<char>(0x80 | ((code >> 6) & 0x3F))) && put(static_cast<char>(0x80 | (code & 0x3F)));
    }
    if (!fits) return false;
  }
  out[length] = '\0';
  return true;
}

// Whether a raw JSON string decodes to exactly `plain` (names are compared without a copy).
inline bool string_equals(std::string_view raw, std::string_view plain) noexcept {
  if (raw.find('\\') == std::string_view::npos) return raw == plain;
  char buffer[256];
  std::size_t length = 0;
  if (!decode_string(raw, buffer, sizeof buffer, length)) return false;
  return std::string_view(buffer, length) == plain;
}

}  // namespace hallucinate::json
