// A local planner's view of one scan: an occupancy grid (what the beams saw free, where they ended,
// the rest unknown), obstacles inflated by the robot's radius, and an 8-connected A* path that moves
// only through cells a beam has seen free -- the planner of the paper's Fig. "planner", in miniature.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <vector>

#include <hallucinate_sim/geometry.hpp>

namespace hallucinate::planner {

using sim::Pose2D;
using sim::Vec2;

enum class Cell : std::uint8_t { unknown, free, occupied };

// The beams of one scan in the world: the pose they were taken from and their angles.
struct ScanRays {
  Pose2D pose;
  double angle_min = 0, angle_increment = 0;  // robot frame [rad], counter-clockwise
  const float* ranges = nullptr;
  int count = 0;
  double max_range = 30;  // readings at or beyond (and +inf, NaN) say "nothing within max_range"
};

struct Grid {
  double x0 = 0, y0 = 0, cell = 0.05;  // world position of cell (0, 0)'s corner [m], cell size [m]
  int width = 0, height = 0;
  std::vector<Cell> cells;
  std::vector<std::uint8_t> inflated;  // within the robot's radius of an occupied cell

  Grid() = default;
  Grid(double x0_, double y0_, double x1, double y1, double cell_size)
      : x0(x0_), y0(y0_), cell(cell_size),
        width(static_cast<int>(std::ceil((x1 - x0_) / cell_size))),
        height(static_cast<int>(std::ceil((y1 - y0_) / cell_size))),
        cells(static_cast<std::size_t>(width) * height, Cell::unknown),
        inflated(cells.size(), 0) {}

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  std::size_t at(int i, int j) const { return static_cast<std::size_t>(j) * width + i; }
  Vec2 centre(int i, int j) const { return {x0 + (i + 0.5) * cell, y0 + (j + 0.5) * cell}; }
  int column(double x) const { return static_cast<int>(std::floor((x - x0) / cell)); }
  int row(double y) const { return static_cast<int>(std::floor((y - y0) / cell)); }
  // Where the robot may drive: seen free and clear of every obstacle by its radius.
  bool traversable(int i, int j) const {
    return inside(i, j) && cells[at(i, j)] == Cell::free && !inflated[at(i, j)];
  }
};

// Marks the scan: a cell is free when its centre lies in a beam's sector closer than the beam's
// return (every cell of the swept area, no gaps between diverging beams), occupied at each return.
// With shadows_are_obstacles, every cell whose centre lies in a beam's sector at or beyond the beam's
// return is occupied too: the robot then keeps its distance from all space the scan did not see
// behind a surface, not only from the returns (whose dots leave gaps in the inflation where a wall is
// seen at a grazing angle, and which say nothing of a face the laser sees edge-on).
inline void rasterise(Grid& g, const ScanRays& s, bool shadows_are_obstacles = false) {
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const Vec2 c = g.centre(i, j);
      const double dx = c.x - s.pose.x, dy = c.y - s.pose.y, r = std::hypot(dx, dy);
      const double a = sim::wrap_angle(std::atan2(dy, dx) - s.pose.yaw);
      const int k = static_cast<int>(std::lround((a - s.angle_min) / s.angle_increment));
      if (k < 0 || k >= s.count) continue;
      const float range = s.ranges[k];
      const double reach = std::isfinite(range) && range < s.max_range ? double(range) : s.max_range;
      if (std::isnan(range)) continue;  // an invalid beam says nothing
      if (r < reach - 0.5 * g.cell) g.cells[g.at(i, j)] = Cell::free;
      else if (shadows_are_obstacles && reach < s.max_range) g.cells[g.at(i, j)] = Cell::occupied;
    }
  }
  for (int k = 0; k < s.count; ++k) {
    const float range = s.ranges[k];
    if (!std::isfinite(range) || range >= s.max_range) continue;
    const double a = s.pose.yaw + s.angle_min + k * s.angle_increment;
    const int i = g.column(s.pose.x + range * std::cos(a)), j = g.row(s.pose.y + range * std::sin(a));
    if (g.inside(i, j)) g.cells[g.at(i, j)] = Cell::occupied;
  }
}

// Every cell within `radius` of an occupied cell's centre is off limits for the robot's centre.
// Only occupied cells with a non-occupied neighbour (of 8) are spread, which gives the same flags on
// every cell that is not occupied itself: the occupied cell nearest to such a cell always has one (if
// all its neighbours were occupied, the one a step towards the cell would be nearer).
inline void inflate(Grid& g, double radius) {
  const int reach = static_cast<int>(std::ceil(radius / g.cell));
  auto occupied = [&](int i, int j) { return g.inside(i, j) && g.cells[g.at(i, j)] == Cell::occupied; };
  auto inner = [&](int i, int j) {
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (!occupied(i + di, j + dj)) return false;
    return true;
  };
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      if (!occupied(i, j) || inner(i, j)) continue;
      for (int dj = -reach; dj <= reach; ++dj)
        for (int di = -reach; di <= reach; ++di)
          if (g.inside(i + di, j + dj) && std::hypot(di, dj) * g.cell <= radius) g.inflated[g.at(i + di, j + dj)] = 1;
    }
}

struct Path {
  std::vector<Vec2> points;  // cell centres from the start to the end
  bool reaches_goal = false; // false: the path ends at the reachable cell nearest the goal
  double length = 0;         // [m]
};

// A* on 8-connected traversable cells (no corner cutting). If the goal cannot be reached, the path
// to the reachable cell closest to it: where a local planner would stop.
inline Path plan(const Grid& g, Vec2 start, Vec2 goal) {
  Path path;
  const int si = g.column(start.x), sj = g.row(start.y), gi = g.column(goal.x), gj = g.row(goal.y);
  if (!g.inside(si, sj)) return path;
  const std::size_t n = g.cells.size();
  std::vector<double> cost(n, INFINITY);
  std::vector<int> parent(n, -1);
  std::vector<std::uint8_t> done(n, 0);
  auto h = [&](int i, int j) {
    const double dx = std::abs(i - gi), dy = std::abs(j - gj);
    return g.cell * (std::max(dx, dy) + (std::sqrt(2.0) - 1) * std::min(dx, dy));
  };
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int s = static_cast<int>(g.at(si, sj));
  cost[static_cast<std::size_t>(s)] = 0;
  open.push({h(si, sj), s});
  int best = s;
  double best_distance = INFINITY;
  while (!open.empty()) {
    const int c = open.top().second;
    open.pop();
    if (done[static_cast<std::size_t>(c)]) continue;
    done[static_cast<std::size_t>(c)] = 1;
    const int ci = c % g.width, cj = c / g.width;
    const double d = std::hypot(ci - gi, cj - gj);
    if (d < best_distance) best_distance = d, best = c;
    if (ci == gi && cj == gj) break;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if ((di == 0 && dj == 0) || !g.traversable(ci + di, cj + dj)) continue;
        if (di != 0 && dj != 0 && (!g.traversable(ci + di, cj) || !g.traversable(ci, cj + dj))) continue;
        const int m = static_cast<int>(g.at(ci + di, cj + dj));
        const double step = (di != 0 && dj != 0 ? std::sqrt(2.0) : 1.0) * g.cell;
        if (cost[static_cast<std::size_t>(c)] + step < cost[static_cast<std::size_t>(m)]) {
          cost[static_cast<std::size_t>(m)] = cost[static_cast<std::size_t>(c)] + step;
          parent[static_cast<std::size_t>(m)] = c;
          open.push({cost[static_cast<std::size_t>(m)] + h(ci + di, cj + dj), m});
        }
      }
  }
  path.reaches_goal = best == static_cast<int>(g.at(gi, gj)) && g.inside(gi, gj);
  path.length = cost[static_cast<std::size_t>(best)];
  for (int c = best; c != -1; c = parent[static_cast<std::size_t>(c)]) path.points.push_back(g.centre(c % g.width, c / g.width));
  std::reverse(path.points.begin(), path.points.end());
  return path;
}

}  // namespace hallucinate::planner
