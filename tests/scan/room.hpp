// A small analytic scene for the scan tests: a room polygon with a doorway to nowhere and a pillar,
// ray-cast from any point. Independent of the front end (and of tools/sim).
#pragma once

#include <cmath>
#include <limits>
#include <vector>

namespace hallucinate::test {

struct Segment {
  double x0, y0, x1, y1;
};

struct Room {
  std::vector<Segment> walls;

  // A 10 m x 8 m room, not centred on the robot, with a 1.2 m doorway in the east wall (beams through
  // it see nothing: no return) and a square pillar.
  static Room office() {
    Room r;
    const double w = -4.0, e = 6.0, s = -3.0, n = 5.0;
    r.walls = {{w, s, e, s}, {e, s, e, 0.4}, {e, 1.6, e, n}, {e, n, w, n}, {w, n, w, s},
               {1.5, 1.5, 2.1, 1.5}, {2.1, 1.5, 2.1, 2.1}, {2.1, 2.1, 1.5, 2.1}, {1.5, 2.1, 1.5, 1.5}};
    return r;
  }

  // Distance from (x, y) along `angle` to the nearest wall, +inf if none.
  double cast(double x, double y, double angle) const {
    const double dx = std::cos(angle), dy = std::sin(angle);
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : walls) {
      const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
      const double den = dx * ey - dy * ex;
      if (std::fabs(den) < 1e-12) continue;  // parallel
      const double qx = s.x0 - x, qy = s.y0 - y;
      const double t = (qx * ey - qy * ex) / den;  // along the ray
      const double u = (qx * dy - qy * dx) / den;  // along the segment
      if (t > 0 && u >= 0 && u <= 1 && t < best) best = t;
    }
    return best;
  }
};

}  // namespace hallucinate::test
