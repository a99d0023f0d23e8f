// Plan-view geometry: footprints (convex polygons or circles) and ray intersections with them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace hallucinate::sim {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2.0 * pi;
inline constexpr double inf = std::numeric_limits<double>::infinity();
inline double deg(double d) { return d * pi / 180.0; }

struct Vec2 {
  double x = 0, y = 0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) { return std::hypot(a.x, a.y); }
inline Vec2 rotate(Vec2 a, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}
// Angle wrapped into (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a + pi, two_pi);
  if (a <= 0) a += two_pi;
  return a - pi;
}

// A robot pose in the plane: position and heading (yaw, counter-clockwise from +x).
struct Pose2D {
  double x = 0, y = 0, yaw = 0;
};

// The plan-view outline of one solid part: a convex polygon (counter-clockwise) or a circle.
struct Footprint {
  enum class Kind { polygon, circle };
  static constexpr std::size_t max_vertices = 8;
  Kind kind = Kind::polygon;
  std::array<Vec2, max_vertices> vertices{};
  std::size_t vertex_count = 0;
  Vec2 centre{};  // circle centre (polygon: centroid of vertices)
  double radius = 0;  // circle radius (polygon: bounding radius about centre)

  static Footprint circle(Vec2 c, double r) {
    Footprint f;
    f.kind = Kind::circle;
    f.centre = c;
    f.radius = r;
    return f;
  }
  // Rectangle of half sizes (hx along the rotated x axis, hy along y) centred at c.
  static Footprint box(Vec2 c, double yaw, double hx, double hy) {
    Footprint f;
    f.kind = Kind::polygon;
    const Vec2 corners[4] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
    for (const Vec2& k : corners) f.vertices[f.vertex_count++] = c + rotate(k, yaw);
    f.centre = c;
    f.radius = std::hypot(hx, hy);
    return f;
  }
};

// Parameter interval [t0, t1] along o + t*d inside the footprint; false if the line misses it.
// Polygons are clipped edge by edge (Cyrus-Beck), which needs convexity and CCW order.
inline bool ray_interval(const Footprint& f, Vec2 o, Vec2 d, double& t0, double& t1) {
  if (f.kind == Footprint::Kind::circle) {
    const Vec2 g = o - f.centre;
    const double a = dot(d, d), b = dot(g, d), c = dot(g, g) - f.radius * f.radius;
    const double disc = b * b - a * c;
    if (disc < 0 || a == 0) return false;
    const double s = std::sqrt(disc);
    t0 = (-b - s) / a;
    t1 = (-b + s) / a;
    return true;
  }
  t0 = -inf;
  t1 = inf;
  for (std::size_t k = 0; k < f.vertex_count; ++k) {
    const Vec2 a = f.vertices[k];
    const Vec2 b = f.vertices[(k + 1) % f.vertex_count];
    const Vec2 n{b.y - a.y, a.x - b.x};  // outward normal of a CCW edge
    const double num = dot(n, a - o), den = dot(n, d);
    if (den == 0) {
      if (num < 0) return false;
    } else if (den > 0) {
      t1 = std::min(t1, num / den);
    } else {
      t0 = std::max(t0, num / den);
    }
    if (t0 > t1) return false;
  }
  return true;
}

// Distance along a ray (unit d) to where it enters the footprint; inf if it never does.
inline double ray_hit(const Footprint& f, Vec2 o, Vec2 d) {
  double t0, t1;
  if (!ray_interval(f, o, d, t0, t1) || t1 < 0) return inf;
  return std::max(t0, 0.0);
}

inline double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return norm(p - (a + t * ab));
}

// Distance from a point to the footprint (0 inside).
inline double distance_to(const Footprint& f, Vec2 p) {
  if (f.kind == Footprint::Kind::circle) return std::max(0.0, norm(p - f.centre) - f.radius);
  bool inside = true;
  double best = inf;
  for (std::size_t k = 0; k < f.vertex_count; ++k) {
    const Vec2 a = f.vertices[k];
    const Vec2 b = f.vertices[(k + 1) % f.vertex_count];
    if (cross(b - a, p - a) < 0) inside = false;
    best = std::min(best, point_segment_distance(p, a, b));
  }
  return inside ? 0.0 : best;
}

// An oriented rectangle used to keep objects from overlapping while placing them.
struct Obb {
  Vec2 c;
  double yaw = 0, hx = 0, hy = 0;
};

// Separating-axis test on the four face normals of two rectangles (with a margin).
inline bool overlaps(const Obb& a, const Obb& b, double margin = 0.0) {
  const Obb* boxes[2] = {&a, &b};
  const Vec2 d = b.c - a.c;
  for (const Obb* owner : boxes) {
    for (int k = 0; k < 2; ++k) {
      const Vec2 axis = rotate(k == 0 ? Vec2{1, 0} : Vec2{0, 1}, owner->yaw);
      double reach = margin;
      for (const Obb* o : boxes) {
        const Vec2 ux = rotate({1, 0}, o->yaw), uy = rotate({0, 1}, o->yaw);
        reach += o->hx * std::abs(dot(ux, axis)) + o->hy * std::abs(dot(uy, axis));
      }
      if (std::abs(dot(d, axis)) > reach) return false;
    }
  }
  return true;
}

}  // namespace hallucinate::sim
