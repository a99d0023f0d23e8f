// The command line of `hallucinate` (see usage()).
#pragma once

#include <optional>
#include <string>

#include "scans.hpp"
#include "weights.hpp"

namespace hallucinate::cli {

struct Options {
  std::string weights;                // empty: default_weights_path()
  std::optional<Format> format;       // unset: sniffed from the input
  std::string output = "-";           // "-": stdout
  bool raw = false;                   // --mode raw: the network's output; fused: min(laser, network)
  std::optional<double> fov_deg, resolution_deg;
  double max_range = 30.0;            // [m] the laser's range_max
  ShapeFlags shape;
  std::string svg;                    // picture file (per scan: NAME_0001.svg, ... when several)
  std::string truth;                  // ground truth in the input's format, for the pictures
  int overlap = -1;                   // beams shared by neighbouring windows; -1: half a window
  std::optional<double> risk;         // distributional heads: fuse r_a (unset: the file's default_risk, else 0.5)
  std::string far;                    // "D:B": beyond D metres the level B (risk_levels.hpp); "off"; empty: the file's
  bool uncalibrated_risk = false;     // read --risk as the belief's own level, not through the file's risk_calibration
  std::string spread;                 // distributional heads: the per-beam spread [m], in the input's format
  std::string input = "-";
  bool help = false;
  bool verbose = false;               // a one-line summary on stderr
};

const char* usage();

// false and a one-line message for a malformed command line.
bool parse_options(int argc, char** argv, Options& out, std::string& error);

}  // namespace hallucinate::cli
