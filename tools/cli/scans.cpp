#include "scans.hpp"

#include <charconv>
#include <cmath>

#include <hallucinate/formats/carmen.hpp>
#include <hallucinate/formats/text.hpp>

#include "npy.hpp"

namespace hallucinate::cli {

const char* to_string(Format f) { return f == Format::text ? "text" : f == Format::carmen ? "carmen" : "npy"; }

bool parse_format(std::string_view text, Format& out) {
  if (text == "text") out = Format::text;
  else if (text == "carmen") out = Format::carmen;
  else if (text == "npy") out = Format::npy;
  else return false;
  return true;
}

Format sniff_format(std::string_view bytes) {
  if (bytes.substr(0, 6) == std::string_view("\x93NUMPY", 6)) return Format::npy;
  formats::LineReader lines(bytes);
  std::string_view line;
  while (lines.next(line)) {
    if (formats::is_blank_or_comment(line)) continue;
    formats::Tokens tokens(line);
    std::string_view first;
    tokens.next(first);
    // CARMEN records start with an upper-case keyword (FLASER, PARAM, ODOM, ROBOTLASER1, ...);
    // the authors' format starts with a number.
    return !first.empty() && first[0] >= 'A' && first[0] <= 'Z' ? Format::carmen : Format::text;
  }
  return Format::text;
}

void append_range(std::string& out, float v) {
  if (std::isnan(v)) {
    out += "nan";
  } else if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
  } else {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  }
}

namespace {

constexpr int max_beams = 2048;

bool read_text(std::string_view bytes, ScanTable& t, std::string& error) {
  formats::TextScanReader<max_beams, float> reader(bytes);
  while (reader.next()) {
    t.beams = reader.count();
    t.ranges.insert(t.ranges.end(), reader.ranges(), reader.ranges() + reader.count());
  }
  if (!reader.status()) {
    error = reader.status().message();
    return false;
  }
  return true;
}

bool read_carmen(std::string_view bytes, ScanTable& t, std::string& error) {
  formats::LineReader lines(bytes);
  std::string_view line;
  formats::Flaser<max_beams> record;
  int first_line = 0;
  while (lines.next(line)) {
    t.lines.push_back(line);
    if (!formats::is_flaser(line)) continue;
    const Status s = formats::parse_flaser(line, lines.number(), record);
    if (!s) {
      error = s.message();
      return false;
    }
    if (t.beams == 0) {
      t.beams = record.count, first_line = lines.number();
    } else if (record.count != t.beams) {
      error = "line " + std::to_string(lines.number()) + ": FLASER with " + std::to_string(record.count) +
              " ranges, but the first one (line " + std::to_string(first_line) + ") has " + std::to_string(t.beams);
      return false;
    }
    t.ranges.insert(t.ranges.end(), record.ranges.begin(), record.ranges.begin() + record.count);
    // Keep everything after the ranges verbatim: poses, timestamps and host go back out unchanged.
    formats::Tokens tokens(line);
    std::string_view token;
    for (int k = 0; k < record.count + 2; ++k) tokens.next(token);
    std::size_t tail = static_cast<std::size_t>(tokens.end_column() - 1);
    while (tail < line.size() && formats::is_space(line[tail])) ++tail;
    t.scan_line.push_back(static_cast<int>(t.lines.size() - 1));
    t.scan_tail.push_back(line.substr(tail));
  }
  if (t.beams == 0) {
    error = "no FLASER records in the CARMEN log";
    return false;
  }
  return true;
}

bool read_npy_table(std::string_view bytes, ScanTable& t, std::string& error) {
  int rows = 0, cols = 0;
  if (!read_npy(bytes, t.ranges, rows, cols, error)) return false;
  if (cols > max_beams) {
    error = ".npy rows have " + std::to_string(cols) + " beams; at most " + std::to_string(max_beams) + " supported";
    return false;
  }
  t.beams = rows > 0 ? cols : 0;
  return true;
}

}  // namespace

bool read_scans(std::string_view bytes, Format format, ScanTable& out, std::string& error) {
  out = ScanTable{};
  out.format = format;
  const bool ok = format == Format::text     ? read_text(bytes, out, error)
                  : format == Format::carmen ? read_carmen(bytes, out, error)
                                             : read_npy_table(bytes, out, error);
  if (ok && out.scans() == 0) {
    error = "the input holds no scans";
    return false;
  }
  return ok;
}

std::string write_scans(const ScanTable& t, const std::vector<float>& ranges) {
  if (t.format == Format::npy) return write_npy(ranges.data(), t.scans(), t.beams);
  std::string out;
  out.reserve(ranges.size() * 8);
  auto write_row = [&](int scan) {
    const float* r = ranges.data() + static_cast<std::size_t>(scan) * t.beams;
    for (int k = 0; k < t.beams; ++k) {
      if (k) out.push_back(' ');
      append_range(out, r[k]);
    }
  };
  if (t.format == Format::text) {
    for (int i = 0; i < t.scans(); ++i) {
      write_row(i);
      out.push_back('\n');
    }
    return out;
  }
  // CARMEN: every line as it came, FLASER records with the new ranges.
  std::size_t next = 0;
  for (std::size_t l = 0; l < t.lines.size(); ++l) {
    if (next < t.scan_line.size() && static_cast<std::size_t>(t.scan_line[next]) == l) {
      out += "FLASER " + std::to_string(t.beams) + " ";
      write_row(static_cast<int>(next));
      out += " ";
      out += t.scan_tail[next];
      ++next;
    } else {
      out += t.lines[l];
    }
    out.push_back('\n');
  }
  return out;
}

}  // namespace hallucinate::cli
