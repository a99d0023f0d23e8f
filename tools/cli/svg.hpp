// Pictures of one scan, as the paper draws them: a top-down view around the robot (laser green,
// hallucinated red, ground truth blue dashed) beside the range-vs-beam plot of its data figure.
// Hand-written SVG text: no library, opens in any browser and renders on GitHub.
#pragma once

#include <string>

#include <hallucinate/scan/view.hpp>

namespace hallucinate::cli {

struct ScanPicture {
  scan::ScanGeometry geometry;         // beam angles (robot frame, counter-clockwise, 0 = forward)
  const float* laser = nullptr;        // geometry.count ranges [m]; NaN / inf are not drawn
  const float* hallucinated = nullptr; // the program's output for the same beams
  const float* truth = nullptr;        // may be null: ground truth when known
  float max_range = 30;                // [m] the plots' upper range limit
  std::string title;
};

std::string scan_svg(const ScanPicture& picture);

// Small SVG helpers shared with the planner figure.
namespace svg {
std::string number(double v);  // "12.3": one decimal, enough at screen scale
std::string escape(const std::string& text);
}  // namespace svg

}  // namespace hallucinate::cli
