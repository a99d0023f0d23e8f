// Top-down SVG picture of a scene and one scan pair: footprints coloured by what the laser sees,
// laser returns in green, ground truth in blue dashes.
#pragma once

#include <cstdio>
#include <ostream>
#include <string>

#include "hallucinate_sim/laser.hpp"

namespace hallucinate::sim {

inline void write_svg(std::ostream& out, const Scene& s, const LaserSpec& laser, const TruthSpec& truth,
                      Pose2D pose, const float* x, const float* y) {
  double x0 = inf, y0 = inf, x1 = -inf, y1 = -inf;
  auto grow = [&](double px0, double py0, double px1, double py1) {
    x0 = std::min(x0, px0), y0 = std::min(y0, py0), x1 = std::max(x1, px1), y1 = std::max(y1, py1);
  };
  for (const Part& p : s.parts) {
    const Footprint& f = p.footprint;
    if (f.kind == Footprint::Kind::circle) grow(f.centre.x - f.radius, f.centre.y - f.radius, f.centre.x + f.radius, f.centre.y + f.radius);
    for (std::size_t k = 0; k < f.vertex_count; ++k) grow(f.vertices[k].x, f.vertices[k].y, f.vertices[k].x, f.vertices[k].y);
  }
  if (!(x1 > x0)) x0 = pose.x - 5, x1 = pose.x + 5, y0 = pose.y - 5, y1 = pose.y + 5;
  const double margin = 0.3, scale = std::min(80.0, 900.0 / (x1 - x0 + 2 * margin));
  const double W = (x1 - x0 + 2 * margin) * scale, H = (y1 - y0 + 2 * margin) * scale;
  char buf[128];
  auto px = [&](double wx) { return (wx - x0 + margin) * scale; };
  auto py = [&](double wy) { return (y1 + margin - wy) * scale; };  // SVG y grows downward
  auto pt = [&](double wx, double wy) {
    std::snprintf(buf, sizeof buf, "%.1f,%.1f", px(wx), py(wy));
    return std::string(buf);
  };
  std::snprintf(buf, sizeof buf, "%.0f", W);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << buf;
  std::snprintf(buf, sizeof buf, "%.0f", H + 44);
  out << "\" height=\"" << buf << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // Draw low / invisible parts first, so legs and posts stay visible on top of table tops.
  for (int pass = 0; pass < 2; ++pass) {
    for (const Part& p : s.parts) {
      const bool seen = p.z_min <= laser.height && laser.height <= p.z_max && laser_visible(p.material);
      if ((pass == 1) != seen) continue;
      const bool obstacle = p.z_max >= truth.eps && p.z_min <= truth.robot_height;
      const char* fill = seen ? "#444444" : !obstacle ? "#eeeeee" : p.material == Material::glass ? "#9fd3ff" : "#f2b35e";
      const char* stroke = p.material == Material::glass ? "#2b7bd6" : "#222222";
      const char* opacity = seen ? "1" : "0.6";
      if (p.footprint.kind == Footprint::Kind::circle) {
        std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\"", px(p.footprint.centre.x),
                      py(p.footprint.centre.y), std::max(1.0, p.footprint.radius * scale));
        out << buf;
      } else {
        out << "<polygon points=\"";
        for (std::size_t k = 0; k < p.footprint.vertex_count; ++k)
          out << (k ? " " : "") << pt(p.footprint.vertices[k].x, p.footprint.vertices[k].y);
        out << "\"";
      }
      out << " fill=\"" << fill << "\" fill-opacity=\"" << opacity << "\" stroke=\"" << stroke << "\" stroke-width=\"0.8\"/>\n";
    }
  }
  // Laser rays to their returns, then the ground-truth outline.
  std::string truth_line;
  for (std::size_t i = 0; i < laser.beams; ++i) {
    const double a = pose.yaw + laser.angle(i);
    if (std::isfinite(x[i])) {
      const double hx = pose.x + x[i] * std::cos(a), hy = pose.y + x[i] * std::sin(a);
      out << "<line x1=\"" << px(pose.x) << "\" y1=\"" << py(pose.y) << "\" x2=\"" << px(hx) << "\" y2=\"" << py(hy)
          << "\" stroke=\"#2ca02c\" stroke-opacity=\"0.25\" stroke-width=\"0.6\"/>\n";
      std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2\" fill=\"#2ca02c\"/>\n", px(hx), py(hy));
      out << buf;
    }
    const double tx = pose.x + y[i] * std::cos(a), ty = pose.y + y[i] * std::sin(a);
    truth_line += (truth_line.empty() ? "" : " ") + pt(tx, ty);
  }
  out << "<polyline points=\"" << truth_line
      << "\" fill=\"none\" stroke=\"#1f4fd6\" stroke-width=\"1.6\" stroke-dasharray=\"5,3\"/>\n";
  // Robot and goal.
  std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n", px(pose.x),
                py(pose.y), truth.robot_radius * scale);
  out << buf;
  out << "<line x1=\"" << px(pose.x) << "\" y1=\"" << py(pose.y) << "\" x2=\"" << px(pose.x + 0.5 * std::cos(pose.yaw))
      << "\" y2=\"" << py(pose.y + 0.5 * std::sin(pose.yaw)) << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
  if (s.goal) {
    const double gx = px(s.goal->x), gy = py(s.goal->y);
    std::snprintf(buf, sizeof buf, "<path d=\"M%.1f %.1fl10 10m0 -10l-10 10\" stroke=\"red\" stroke-width=\"3\"/>\n", gx - 5, gy - 5);
    out << buf;
  }
  std::snprintf(buf, sizeof buf, "%.0f", H + 20);
  out << "<text x=\"8\" y=\"" << buf << "\" font-family=\"sans-serif\" font-size=\"12\">" << s.name
      << ": dark = seen by the laser, orange = obstacle the laser misses, light blue = glass, grey = not an obstacle</text>\n";
  std::snprintf(buf, sizeof buf, "%.0f", H + 37);
  out << "<text x=\"8\" y=\"" << buf << "\" font-family=\"sans-serif\" font-size=\"12\">"
      << "green = laser scan x, blue dashed = ground truth y, circle = robot, red cross = goal</text>\n</svg>\n";
}

}  // namespace hallucinate::sim
