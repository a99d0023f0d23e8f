// Bounds-checked text scanning for the log parsers: lines of a buffer, whitespace-separated tokens
// with their columns, and numbers via std::from_chars (no locale, no exceptions, no allocation).
#pragma once

#include <charconv>
#include <cstddef>
#include <string_view>
#include <system_error>

#include "../status.hpp"

namespace hallucinate::formats {

// The lines of a text buffer; "\n" and "\r\n" endings, a last line without an ending counts.
class LineReader {
 public:
  explicit LineReader(std::string_view text) noexcept : text_(text) {}

  bool next(std::string_view& line) noexcept {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++number_;
    return true;
  }
  int number() const noexcept { return number_; }  // 1-based number of the line last returned

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

constexpr bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The whitespace-separated tokens of one line, each with its 1-based column.
class Tokens {
 public:
  explicit Tokens(std::string_view line) noexcept : line_(line) {}

  bool next(std::string_view& token) noexcept {
    while (pos_ < line_.size() && is_space(line_[pos_])) ++pos_;
    if (pos_ >= line_.size()) return false;
    const std::size_t begin = pos_;
    while (pos_ < line_.size() && !is_space(line_[pos_])) ++pos_;
    token = line_.substr(begin, pos_ - begin);
    column_ = static_cast<int>(begin + 1);
    return true;
  }
  int column() const noexcept { return column_; }  // of the token last returned
  int end_column() const noexcept { return static_cast<int>(pos_ + 1); }

 private:
  std::string_view line_;
  std::size_t pos_ = 0;
  int column_ = 0;
};

enum class NumberError { none, not_a_number, out_of_range };

// A whole token as a number: decimal, exponent, "nan", "inf", "infinity", with an optional sign.
template <class T>
NumberError parse_number(std::string_view token, T& value) noexcept {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
  if (token.empty()) return NumberError::not_a_number;
  const char* begin = token.data();
  const char* end = begin + token.size();
  const std::from_chars_result r = std::from_chars(begin, end, value);
  if (r.ec == std::errc::result_out_of_range) return NumberError::out_of_range;
  if (r.ec != std::errc() || r.ptr != end) return NumberError::not_a_number;
  return NumberError::none;
}

// A token as it may appear in a one-line message: at most 24 characters.
struct Shown {
  int length;
  const char* text;
  const char* more;
  explicit Shown(std::string_view token) noexcept
      : length(static_cast<int>(token.size() < 24 ? token.size() : 24)),
        text(token.data()),
        more(token.size() > 24 ? "..." : "") {}
};

// "line L, column C: 'token' is not a number" (or "is out of range").
inline Status number_error(NumberError e, std::string_view token, int line, int column, const char* what) noexcept {
  const Shown shown(token);
  return Status::error(StatusCode::bad_value, "line %d, column %d: %s '%.*s%s' %s", line, column, what,
                       shown.length, shown.text, shown.more,
                       e == NumberError::out_of_range ? "is out of range" : "is not a number");
}

}  // namespace hallucinate::formats
