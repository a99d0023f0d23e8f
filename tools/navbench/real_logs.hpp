// Real laser logs as a check without ground truth (docs/navigation.md): how often, and how far, a
// model pulls in the beams of real robots' scans, by the laser's own range. A model that invents
// obstacles shows it here first, on geometry and lasers the simulator never made.
#pragma once

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include <hallucinate/formats/carmen.hpp>

#include "model.hpp"

namespace hallucinate::navbench {

// Laser range bands [m] and the pull-in margins [m] the table reports.
constexpr std::array<double, 5> pull_band_edges{0.0, 1.5, 3.0, 6.0, 1e9};
constexpr std::array<double, 3> pull_margins{0.1, 0.5, 1.0};

// A contact phantom: a beam the laser read beyond contact_laser_min [m], or saw no return on, that the
// output puts nearer than contact_range [m]: an obstacle at the robot's own body where the laser saw
// open space. One is enough for a planner to stop the robot, so the table counts scans that have one.
constexpr double contact_range = 0.2;
constexpr double contact_laser_min = 0.5;

struct PullTally {
  // [band]: valid beams, and of them those pulled in by more than each margin.
  std::array<long long, pull_band_edges.size() - 1> beams{};
  std::array<std::array<long long, pull_margins.size()>, pull_band_edges.size() - 1> pulled{};
  long long scans = 0;
  long long contact_scans = 0;  // scans with at least one contact phantom
};

// One scan's laser ranges (the log's raw values: at or above range_max is no return) against the
// model's fused output.
inline void tally_scan(const float* laser, const float* out, int count, double range_max, PullTally& t) noexcept {
  ++t.scans;
  bool contact = false;
  for (int i = 0; i < count; ++i) {
    const double x = laser[i], y = out[i];
    const bool no_return = x >= range_max;
    contact = contact || ((no_return || x > contact_laser_min) && y < contact_range);
    if (!(x >= 0.05 && !no_return)) continue;  // no return, or not a reading
    std::size_t b = 0;
    while (x >= pull_band_edges[b + 1]) ++b;
    ++t.beams[b];
    const double pull = x - y;
    for (std::size_t m = 0; m < pull_margins.size(); ++m) t.pulled[b][m] += pull > pull_margins[m];
  }
  t.contact_scans += contact;
}

// The text of a (gzip) file, or an error message.
inline bool read_log(const std::string& path, std::string& text, std::string& error) {
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  std::FILE* f = gz ? ::popen(("gzip -dc '" + path + "' 2>/dev/null").c_str(), "r") : std::fopen(path.c_str(), "rb");
  if (!f) {
    error = "cannot read '" + path + "'";
    return false;
  }
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const int rc = gz ? ::pclose(f) : std::fclose(f);
  if (rc != 0 || text.empty()) {
    error = "cannot read '" + path + "'" + (gz ? " (gzip -dc failed)" : "");
    return false;
  }
  return true;
}

// Every FLASER scan of one log through the model's front end (the log's own geometry and "no return"
// codes), tallying laser - output for the beams the laser read validly.
inline bool pull_in(cli::Model& model, const std::string& path, PullTally& t, std::string& error,
                    const cli::RiskLevels& levels = {}) {
  const formats::CarmenLog* known = formats::find_carmen_log(path);
  if (!known) {
    error = "'" + path + "' is not one of the known CARMEN logs (aces, csail, freiburg-101, orebro)";
    return false;
  }
  std::string text;
  if (!read_log(path, text, error)) return false;
  formats::CarmenReader<361> reader(text);
  scan::Options options;
  options.sanitising = formats::carmen_sanitising(*known);
  levels.apply(options);
  int configured = -1;
  std::vector<float> out;
  while (reader.next()) {
    const auto& s = reader.scan();
    if (s.count != configured) {
      scan::ScanGeometry g;
      if (const Status st = formats::flaser_geometry(s.count, known->range_max, g); !st) return error = st.message(), false;
      if (const Status st = model.configure(g, options); !st) return error = st.message(), false;
      configured = s.count;
      out.resize(static_cast<std::size_t>(s.count));
    }
    model.process(s.ranges.data(), out.data());
    tally_scan(s.ranges.data(), out.data(), s.count, known->range_max, t);
  }
  if (!reader.status()) return error = path + ": " + reader.status().message(), false;
  return true;
}

}  // namespace hallucinate::navbench
