// CARMEN logs: FLASER lines ("FLASER n r1..rn x y theta odom_x odom_y odom_theta timestamp host
// logger_timestamp"), their scan geometry, and the sentinel values of the known real logs.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "../scan/grid.hpp"
#include "../scan/sanitise.hpp"
#include "../scan/view.hpp"
#include "../status.hpp"
#include "lines.hpp"

namespace hallucinate::formats {

// One FLASER record. `host` points into the parsed text.
template <int Capacity = 361>
struct Flaser {
  std::array<float, static_cast<std::size_t>(Capacity)> ranges{};
  int count = 0;
  double x = 0, y = 0, theta = 0;                  // laser pose (corrected)
  double odom_x = 0, odom_y = 0, odom_theta = 0;  // odometry pose
  double timestamp = 0, logger_timestamp = 0;      // [s]
  std::string_view host;
};

inline bool is_flaser(std::string_view line) noexcept {
  Tokens t(line);
  std::string_view first;
  return t.next(first) && first == "FLASER";
}

template <int Capacity>
Status parse_flaser(std::string_view line, int line_number, Flaser<Capacity>& out) noexcept {
  Tokens tokens(line);
  std::string_view token;
  if (!tokens.next(token) || token != "FLASER")
    return Status::error(StatusCode::bad_value, "line %d, column 1: not a FLASER record", line_number);
  if (!tokens.next(token))
    return Status::error(StatusCode::bad_value, "line %d, column %d: FLASER without a beam count", line_number,
                         tokens.end_column());
  int n = 0;
  NumberError e = parse_number(token, n);
  if (e != NumberError::none) return number_error(e, token, line_number, tokens.column(), "beam count");
  if (n < 1 || n > Capacity)
    return Status::error(StatusCode::bad_value, "line %d, column %d: %d beams; this reader takes 1 to %d",
                         line_number, tokens.column(), n, Capacity);
  out.count = n;
  for (int k = 0; k < n; ++k) {
    if (!tokens.next(token))
      return Status::error(StatusCode::truncated, "line %d, column %d: the record ends after %d of %d ranges",
                           line_number, tokens.end_column(), k, n);
    e = parse_number(token, out.ranges[static_cast<std::size_t>(k)]);
    if (e != NumberError::none) return number_error(e, token, line_number, tokens.column(), "range");
  }
  double* const fields[] = {&out.x, &out.y, &out.theta, &out.odom_x, &out.odom_y, &out.odom_theta, &out.timestamp};
  static constexpr const char* names[] = {"x", "y", "theta", "odom_x", "odom_y", "odom_theta", "timestamp"};
  for (std::size_t f = 0; f < 7; ++f) {
    if (!tokens.next(token))
      return Status::error(StatusCode::truncated, "line %d, column %d: the record ends before %s", line_number,
                           tokens.end_column(), names[f]);
    e = parse_number(token, *fields[f]);
    if (e != NumberError::none) return number_error(e, token, line_number, tokens.column(), names[f]);
  }
  if (!tokens.next(token))
    return Status::error(StatusCode::truncated, "line %d, column %d: the record ends before host", line_number,
                         tokens.end_column());
  out.host = token;
  if (!tokens.next(token))
    return Status::error(StatusCode::truncated, "line %d, column %d: the record ends before logger_timestamp",
                         line_number, tokens.end_column());
  e = parse_number(token, out.logger_timestamp);
  if (e != NumberError::none) return number_error(e, token, line_number, tokens.column(), "logger_timestamp");
  if (tokens.next(token))
    return Status::error(StatusCode::bad_value, "line %d, column %d: unexpected field after logger_timestamp",
                         line_number, tokens.column());
  return Status::success();
}

// CARMEN's front laser: 180 or 181 beams are 1 deg steps, 360 or 361 beams 0.5 deg steps, from -90 deg.
// CARMEN logs carry no range limits; range_max is the log's "no return" value.
inline Status flaser_geometry(int count, float range_max, scan::ScanGeometry& out) noexcept {
  double step = 0;
  if (count == 180 || count == 181) step = 1.0 * scan::degrees;
  else if (count == 360 || count == 361) step = 0.5 * scan::degrees;
  else
    return Status::error(StatusCode::bad_value,
                         "FLASER with %d beams: only 180/181 (1 deg) and 360/361 (0.5 deg) have a known geometry", count);
  if (!(range_max > 0.0f))
    return Status::error(StatusCode::bad_argument, "FLASER geometry: range_max %g must be positive", double(range_max));
  out.count = count;
  out.angle_min = static_cast<float>(-0.5 * scan::pi);
  out.angle_increment = static_cast<float>(step);
  out.angle_max = static_cast<float>(-0.5 * scan::pi + (count - 1) * step);
  out.range_min = 0.0f;
  out.range_max = range_max;
  return Status::success();
}

// The real logs of ../shared/data/real-scans: their "no return" codes, as found in each log (SICK
// LMS error codes sit at the top of the range field: 81.83..81.91 m in cm mode, 32.763..32.767 m in mm mode).
struct CarmenLog {
  const char* name;
  float range_max;  // the lowest code: everything at or above is no return
  std::array<float, 4> sentinels;
  int sentinel_count;
};
inline constexpr CarmenLog carmen_logs[] = {
    {"aces", 50.0f, {50.0f}, 1},
    {"csail", 81.91f, {81.91f}, 1},
    {"freiburg-101", 81.83f, {81.83f, 81.91f}, 2},
    {"orebro", 32.763f, {32.763f, 32.765f, 32.767f}, 3},
};

// The known log whose name starts `file_name` ("csail.log.gz" -> csail), or nullptr.
inline const CarmenLog* find_carmen_log(std::string_view file_name) noexcept {
  const std::size_t slash = file_name.find_last_of('/');
  if (slash != std::string_view::npos) file_name.remove_prefix(slash + 1);
  for (const CarmenLog& log : carmen_logs) {
    const std::string_view name(log.name);
    if (file_name.substr(0, name.size()) == name &&
        (file_name.size() == name.size() || file_name[name.size()] == '.'))
      return &log;
  }
  return nullptr;
}

// REP 117 sanitising with the log's sentinels named as "no return".
inline scan::Sanitising carmen_sanitising(const CarmenLog& log) noexcept {
  scan::Sanitising s = scan::Sanitising::rep117();
  for (int i = 0; i < log.sentinel_count; ++i) s.no_return_at(log.sentinels[static_cast<std::size_t>(i)]);
  return s;
}

// The FLASER records of a log buffer, one at a time; other lines (PARAM, ODOM, comments) are skipped.
template <int Capacity = 361>
class CarmenReader {
 public:
  explicit CarmenReader(std::string_view text) noexcept : lines_(text) {}

  // The next FLASER record; false at the end of the text or on an error (then status() is not ok).
  bool next() noexcept {
    if (!status_) return false;
    std::string_view line;
    while (lines_.next(line)) {
      if (!is_flaser(line)) {
        ++skipped_;
        continue;
      }
      status_ = parse_flaser(line, lines_.number(), scan_);
      if (!status_) return false;
      ++scans_;
      return true;
    }
    return false;
  }

  const Flaser<Capacity>& scan() const noexcept { return scan_; }
  int line() const noexcept { return lines_.number(); }
  int scans() const noexcept { return scans_; }
  int skipped() const noexcept { return skipped_; }  // lines that were not FLASER records
  const Status& status() const noexcept { return status_; }

 private:
  LineReader lines_;
  Flaser<Capacity> scan_{};
  int scans_ = 0;
  int skipped_ = 0;
  Status status_{};
};

}  // namespace hallucinate::formats
