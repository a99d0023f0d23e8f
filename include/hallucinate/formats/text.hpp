// The authors' text format: one scan per line, whitespace-separated ranges in metres ("nan", "inf",
// "-inf" accepted). Blank lines and lines starting with '#' are skipped.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "../status.hpp"
#include "lines.hpp"

namespace hallucinate::formats {

// The ranges of one line into out[0, capacity); count is how many were read.
template <class T>
Status parse_ranges(std::string_view line, int line_number, T* out, int capacity, int& count) noexcept {
  count = 0;
  Tokens tokens(line);
  std::string_view token;
  while (tokens.next(token)) {
    if (count >= capacity)
      return Status::error(StatusCode::bad_value, "line %d, column %d: more than %d ranges on the line", line_number,
                           tokens.column(), capacity);
    T value{};
    const NumberError e = parse_number(token, value);
    if (e != NumberError::none) return number_error(e, token, line_number, tokens.column(), "range");
    out[count++] = value;
  }
  return Status::success();
}

inline bool is_blank_or_comment(std::string_view line) noexcept {
  std::size_t i = 0;
  while (i < line.size() && is_space(line[i])) ++i;
  return i == line.size() || line[i] == '#';
}

// Scans of a text buffer, one at a time; every scan must have as many ranges as the first (or as
// `beams`, when given).
template <int Capacity, class T = float>
class TextScanReader {
  static_assert(Capacity >= 1, "hallucinate: a reader holds at least one range");

 public:
  explicit TextScanReader(std::string_view text, int beams = 0) noexcept : lines_(text), expected_(beams) {}

  // The next scan; false at the end of the text or on an error (then status() is not ok).
  bool next() noexcept {
    if (!status_) return false;
    std::string_view line;
    while (lines_.next(line)) {
      if (is_blank_or_comment(line)) continue;
      status_ = parse_ranges(line, lines_.number(), ranges_.data(), Capacity, count_);
      if (!status_) return false;
      if (expected_ == 0) {
        expected_ = count_;
        first_line_ = lines_.number();
      } else if (count_ != expected_) {
        status_ = Status::error(StatusCode::bad_value, "line %d: %d ranges, but %s has %d", lines_.number(), count_,
                                first_line_ ? "the first scan" : "the format", expected_);
        return false;
      }
      ++scans_;
      return true;
    }
    return false;
  }

  const T* ranges() const noexcept { return ranges_.data(); }
  int count() const noexcept { return count_; }
  int line() const noexcept { return lines_.number(); }
  int scans() const noexcept { return scans_; }
  const Status& status() const noexcept { return status_; }

 private:
  LineReader lines_;
  std::array<T, static_cast<std::size_t>(Capacity)> ranges_{};
  int count_ = 0;
  int expected_ = 0;
  int first_line_ = 0;
  int scans_ = 0;
  Status status_{};
};

}  // namespace hallucinate::formats
