#include "svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hallucinate::cli {

namespace svg {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}
std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out.push_back(c);
  }
  return out;
}
}  // namespace svg

namespace {

using svg::number;

constexpr const char* laser_colour = "#2ca02c";
constexpr const char* hallucinated_colour = "#d62728";
constexpr const char* truth_colour = "#1f4fd6";

bool drawable(float r, float max_range) { return std::isfinite(r) && r > 0.0f && r <= max_range; }

// Polyline(s) through the finite points; a non-finite beam breaks the line.
template <class Point>
std::string polylines(int count, const float* r, float max_range, Point point, const char* colour, double width,
                      const char* dash) {
  std::string out, points;
  auto flush = [&]() {
    if (points.find(' ') != std::string::npos)
      out += "<polyline points=\"" + points + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"" +
             number(width) + "\"" + (dash ? std::string(" stroke-dasharray=\"") + dash + "\"" : "") + "/>\n";
    points.clear();
  };
  for (int k = 0; k < count; ++k) {
    if (!drawable(r[k], max_range)) {
      flush();
      continue;
    }
    const auto [x, y] = point(k, r[k]);
    if (!points.empty()) points.push_back(' ');
    points += number(x) + "," + number(y);
  }
  flush();
  return out;
}

}  // namespace

std::string scan_svg(const ScanPicture& p) {
  const int n = p.geometry.count;
  // Scale the top-down view to the farthest drawn point, so a room fills the panel.
  float extent = 1.0f;
  for (const float* r : {p.laser, p.hallucinated, p.truth}) {
    if (r == nullptr) continue;
    for (int k = 0; k < n; ++k)
      if (drawable(r[k], p.max_range)) extent = std::max(extent, r[k]);
  }
  extent = std::ceil(extent);
  const double panel = 420, margin = 30, top = 40;
  const double scale = (panel / 2 - 10) / extent;
  const double cx = margin + panel / 2, cy = top + panel / 2;
  // Robot frame -> picture: forward (angle 0) points up, counter-clockwise angles turn left.
  auto top_down = [&](int k, float r) {
    const double a = p.geometry.angle(k);
    return std::pair<double, double>{cx - r * std::sin(a) * scale, cy - r * std::cos(a) * scale};
  };
  const double plot_x0 = margin + panel + 70, plot_w = 520, plot_y0 = top + panel - 30, plot_h = panel - 60;
  float plot_max = std::ceil(extent);
  auto range_plot = [&](int k, float r) {
    return std::pair<double, double>{plot_x0 + (n > 1 ? double(k) / (n - 1) : 0.5) * plot_w,
                                     plot_y0 - std::min(r, plot_max) / plot_max * plot_h};
  };

  std::string s;
  const double width = plot_x0 + plot_w + margin, height = top + panel + 40;
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(width) + "\" height=\"" + number(height) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s += "<text x=\"" + number(margin) + "\" y=\"22\" font-size=\"15\">" + svg::escape(p.title) + "</text>\n";

  // Top-down: range rings every metre (every 5 m past 10 m), the field of view, the robot.
  const int ring_step = extent > 10 ? 5 : 1;
  for (int m = ring_step; m <= int(extent); m += ring_step)
    s += "<circle cx=\"" + number(cx) + "\" cy=\"" + number(cy) + "\" r=\"" + number(m * scale) +
         "\" fill=\"none\" stroke=\"#dddddd\"/>\n";
  s += "<text x=\"" + number(cx + 3) + "\" y=\"" + number(cy - ring_step * scale - 3) + "\" fill=\"#999999\">" +
       std::to_string(ring_step) + " m</text>\n";
  for (int k : {0, n - 1}) {
    const auto [x, y] = top_down(k, extent);
    s += "<line x1=\"" + number(cx) + "\" y1=\"" + number(cy) + "\" x2=\"" + number(x) + "\" y2=\"" + number(y) +
         "\" stroke=\"#bbbbbb\" stroke-dasharray=\"2,3\"/>\n";
  }
  for (int k = 0; k < n; ++k) {
    if (!drawable(p.laser[k], p.max_range)) continue;
    const auto [x, y] = top_down(k, p.laser[k]);
    s += "<circle cx=\"" + number(x) + "\" cy=\"" + number(y) + "\" r=\"1.8\" fill=\"" + laser_colour + "\"/>\n";
  }
  if (p.truth) s += polylines(n, p.truth, p.max_range, top_down, truth_colour, 1.6, "5,3");
  s += polylines(n, p.hallucinated, p.max_range, top_down, hallucinated_colour, 1.6, nullptr);
  s += "<circle cx=\"" + number(cx) + "\" cy=\"" + number(cy) + "\" r=\"5\" fill=\"black\"/>\n";
  s += "<line x1=\"" + number(cx) + "\" y1=\"" + number(cy) + "\" x2=\"" + number(cx) + "\" y2=\"" + number(cy - 14) +
       "\" stroke=\"black\" stroke-width=\"2\"/>\n";

  // Range vs beam: axes, ticks, the three curves.
  s += "<rect x=\"" + number(plot_x0) + "\" y=\"" + number(plot_y0 - plot_h) + "\" width=\"" + number(plot_w) +
       "\" height=\"" + number(plot_h) + "\" fill=\"none\" stroke=\"#888888\"/>\n";
  const int tick = plot_max > 10 ? 5 : 1;
  for (int m = 0; m <= int(plot_max); m += tick) {
    const double y = plot_y0 - m / plot_max * plot_h;
    s += "<line x1=\"" + number(plot_x0 - 4) + "\" y1=\"" + number(y) + "\" x2=\"" + number(plot_x0 + plot_w) +
         "\" y2=\"" + number(y) + "\" stroke=\"#eeeeee\"/>\n<text x=\"" + number(plot_x0 - 8) + "\" y=\"" +
         number(y + 4) + "\" text-anchor=\"end\">" + std::to_string(m) + "</text>\n";
  }
  for (int k = 0; k < n; k += std::max(1, (n / 6 + 9) / 10 * 10)) {
    const double x = range_plot(k, 0).first;
    s += "<text x=\"" + number(x) + "\" y=\"" + number(plot_y0 + 16) + "\" text-anchor=\"middle\">" +
         std::to_string(k) + "</text>\n";
  }
  s += "<text x=\"" + number(plot_x0 + plot_w / 2) + "\" y=\"" + number(plot_y0 + 34) +
       "\" text-anchor=\"middle\">beam</text>\n<text x=\"" + number(plot_x0 - 40) + "\" y=\"" +
       number(plot_y0 - plot_h / 2) + "\" text-anchor=\"middle\" transform=\"rotate(-90 " + number(plot_x0 - 40) + " " +
       number(plot_y0 - plot_h / 2) + ")\">range [m]</text>\n";
  s += polylines(n, p.laser, p.max_range, range_plot, laser_colour, 1.4, nullptr);
  if (p.truth) s += polylines(n, p.truth, p.max_range, range_plot, truth_colour, 1.6, "5,3");
  s += polylines(n, p.hallucinated, p.max_range, range_plot, hallucinated_colour, 1.4, nullptr);

  // Legend.
  double lx = plot_x0;
  const double ly = top - 8;
  auto legend = [&](const char* colour, const char* dash, const char* label) {
    s += "<line x1=\"" + number(lx) + "\" y1=\"" + number(ly) + "\" x2=\"" + number(lx + 24) + "\" y2=\"" + number(ly) +
         "\" stroke=\"" + colour + "\" stroke-width=\"2\"" + (dash ? std::string(" stroke-dasharray=\"") + dash + "\"" : "") +
         "/>\n<text x=\"" + number(lx + 30) + "\" y=\"" + number(ly + 4) + "\">" + label + "</text>\n";
    lx += 150;
  };
  legend(laser_colour, nullptr, "laser");
  legend(hallucinated_colour, nullptr, "hallucinated");
  if (p.truth) legend(truth_colour, "5,3", "ground truth");
  s += "</svg>\n";
  return s;
}

}  // namespace hallucinate::cli
