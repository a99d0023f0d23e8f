// Scan files as the CLI meets them: the authors' text format, CARMEN logs (FLASER records) and
// float32 [count, N] .npy arrays; read into one table of ranges and written back in the same format.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <hallucinate/scan/view.hpp>

namespace hallucinate::cli {

enum class Format { text, carmen, npy };
const char* to_string(Format f);
bool parse_format(std::string_view text, Format& out);
// npy by its magic bytes, carmen when the first record is a CARMEN keyword line, text otherwise.
Format sniff_format(std::string_view bytes);

struct ScanTable {
  Format format = Format::text;
  int beams = 0;              // ranges per scan (every scan has as many)
  std::vector<float> ranges;  // scans() x beams, metres
  // CARMEN only: the input's lines (views into the caller's buffer, which must outlive this table),
  // which of them hold FLASER records, and what follows each record's ranges (pose, timestamps, host).
  std::vector<std::string_view> lines;
  std::vector<int> scan_line;
  std::vector<std::string_view> scan_tail;

  int scans() const { return beams ? static_cast<int>(ranges.size() / static_cast<std::size_t>(beams)) : 0; }
  const float* scan(int i) const { return ranges.data() + static_cast<std::size_t>(i) * beams; }
  float* scan(int i) { return ranges.data() + static_cast<std::size_t>(i) * beams; }
};

// Parses `bytes` in `format`. On failure returns false with a one-line message ("line 3: ...").
bool read_scans(std::string_view bytes, Format format, ScanTable& out, std::string& error);

// The table in its own format with `ranges` (same shape) in place of the input's.
std::string write_scans(const ScanTable& table, const std::vector<float>& ranges);

// Shortest text that reads back as the same float; "nan", "inf", "-inf" for the special values.
void append_range(std::string& out, float v);

}  // namespace hallucinate::cli
