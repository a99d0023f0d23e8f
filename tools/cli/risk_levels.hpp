// A distributional model's risk levels as the programs around the core take them: the level a of the
// fused range r_a, and optionally a second, farther level beyond a distance (scan::Options' risk,
// far_risk, far_from). One text form for the far level everywhere (CLI --far, hallucinate-navbench
// --far, real_geometry.py --far, metadata default_far): "D:B", beyond D metres the level B; "off". The
// ROS node takes the two numbers (~far_from, ~far_risk): YAML would read 3:0.5 as a base-60 number.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include <hallucinate/io/metadata.hpp>
#include <hallucinate/scan/hallucinator.hpp>

namespace hallucinate::cli {

struct RiskLevels {
  float risk = 0.5f;      // a: r_a fused, P(true range < r_a) = a
  float far_risk = 0.0f;  // a beam whose r_a reaches far_from fuses r at far_risk; 0: one level everywhere
  float far_from = 0.0f;  // [m]

  bool far() const { return far_risk > 0.0f; }
  void apply(scan::Options& o) const {
    o.risk = risk;
    o.far_risk = far_risk;
    o.far_from = far_from;
  }
  // "0.2" or "0.2 within 3 m, 0.5 beyond": for messages and table rows.
  std::string describe() const {
    char b[96];
    if (far())
      std::snprintf(b, sizeof b, "%g within %g m, %g beyond", double(risk), double(far_from), double(far_risk));
    else
      std::snprintf(b, sizeof b, "%g", double(risk));
    return b;
  }
  // "D:B", or "off" when there is no far level: the text parse_far reads.
  std::string far_text() const {
    if (!far()) return "off";
    char b[64];
    std::snprintf(b, sizeof b, "%g:%g", double(far_from), double(far_risk));
    return b;
  }
};

// Reads "D:B" (D > 0 metres, B in [0.001, 0.999]) or "off" into levels' far level; the check against
// levels.risk (B >= risk) is scan::Hallucinator::configure's, so a level given later still counts.
// false and a one-line reason naming `what` (e.g. "--far") otherwise.
inline bool parse_far(const std::string& text, const char* what, RiskLevels& levels, std::string& error) {
  if (text == "off") {
    levels.far_risk = levels.far_from = 0.0f;
    return true;
  }
  const std::size_t colon = text.find(':');
  double d = 0, b = 0;
  if (colon == std::string::npos || !io::detail::parse_number(text.substr(0, colon), d) ||
      !io::detail::parse_number(text.substr(colon + 1), b) || !(d > 0.0) || !std::isfinite(d) ||
      !(b >= 0.001 && b <= 0.999)) {
    error = std::string(what) + " '" + text +
            "': D:B expected, beyond D metres (> 0) the risk level B in [0.001, 0.999], e.g. 3:0.5; or off";
    return false;
  }
  levels.far_from = static_cast<float>(d);
  levels.far_risk = static_cast<float>(b);
  return true;
}

}  // namespace hallucinate::cli
