// Compiles and runs docs/readme-scan-snippet.md's block as written, on a LaserScan-shaped message.
#include "readme_scan_snippet.inc"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "../support/files.hpp"

namespace {
// The field names and types of sensor_msgs/LaserScan (header omitted).
struct LaserScan {
  float angle_min, angle_max, angle_increment, time_increment, scan_time, range_min, range_max;
  std::vector<float> ranges, intensities;
};
}  // namespace

TEST_CASE("the README snippet takes a LaserScan to a hallucinated scan of the same geometry") {
  LaserScan msg{-2.35619449f, 2.35619449f, 0.00872664626f, 0.0f, 0.04f, 0.05f, 29.5f, {}, {}};
  for (int k = 0; k < 541; ++k)
    msg.ranges.push_back(k % 37 == 0 ? std::numeric_limits<float>::quiet_NaN()
                                     : (k % 29 == 0 ? std::numeric_limits<float>::infinity()
                                                    : 2.0f + 0.01f * static_cast<float>(k)));
  const hl::Status s = set_up(hallucinate::test::golden("authors_add_g2.safetensors").c_str(), msg);
  REQUIRE_MESSAGE(s.ok(), s.message());
  std::vector<float> out(msg.ranges.size(), -1.0f);
  on_scan(msg, out.data());
  CHECK(hallucinator.geometry().count == 541);
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (std::isfinite(msg.ranges[k])) CHECK(out[k] <= msg.ranges[k]);
    CHECK(out[k] != -1.0f);
  }
}
