// Building shells: rooms inside a ring corridor, corridors with side rooms, open halls.
// Each layout adds its walls, doors and windows and returns the inner walls furniture may stand
// against and the free areas furniture and robots may occupy.
#pragma once

#include <string>
#include <vector>

#include "hallucinate_sim/families.hpp"
#include "hallucinate_sim/recipe.hpp"

namespace hallucinate::sim {

inline double draw(Rng& r, FloatRange f) { return r.uniform(f.lo, f.hi); }
inline int draw(Rng& r, IntRange f) { return r.integer(f.lo, f.hi); }
inline const std::string& choose(Rng& r, const Weights& w) {
  double total = 0;
  for (const auto& [name, weight] : w) total += weight;
  double u = r.uniform() * total;
  for (const auto& item : w) {
    if (u < item.second) return item.first;
    u -= item.second;
  }
  return w.back().first;
}

// The face of a wall that furniture can be placed against: from a to b, inward normal `in`.
struct WallFace {
  Vec2 a, b, in;
};

// A doorway cut out of a wall: its centre, the wall's direction (unit), its width and the wall's
// thickness.
struct Doorway {
  Vec2 centre, along;
  double width, wall_thickness;
  std::size_t keep_clear;  // index of its box in Layout::keep_clear
};

// Shell of one scene, as the furniture placer needs it.
struct Layout {
  std::vector<WallFace> faces;   // interior faces of walls
  std::vector<Region> interiors; // rooms / corridors furniture may go in
  std::vector<Obb> keep_clear;   // door swings and doorways
  std::vector<Doorway> doorways; // every doorway (no random numbers drawn to record them)
  std::string kind;
};

struct Opening {
  double s0, s1;  // along the wall, measured from its start
};

// A wall along the centre line a -> b with doorways cut out of it. Pieces between doorways may
// become glass partitions or windowed walls. Doors are added into the doorways.
inline void build_wall(Scene& s, Layout& lay, Rng& r, const MixSpec& m, Vec2 a, Vec2 b, double t, double h,
                       std::vector<Opening> openings, bool outer) {
  const double len = norm(b - a);
  const Vec2 u = (1.0 / len) * (b - a);
  const Vec2 n{-u.y, u.x};
  const double yaw = std::atan2(u.y, u.x);
  std::sort(openings.begin(), openings.end(), [](const Opening& p, const Opening& q) { return p.s0 < q.s0; });
  double cursor = -0.5 * t;  // overrun so corners close
  auto piece = [&](double p0, double p1) {
    if (p1 - p0 < 1e-6) return;
    const Vec2 pa = a + p0 * u, pb = a + p1 * u;
    if (!outer && r.chance(m.glass_wall_probability)) {
      add_glass_wall(s, pa, pb, t, h, r.chance(0.6) ? r.uniform(0.9, 1.6) : 0.0);
    } else if (outer && p1 - p0 > 1.5 && r.chance(m.window_probability)) {
      add_window_wall(s, pa, pb, t, h, r.uniform(0.7, 1.0), r.uniform(2.0, 2.3));
    } else {
      s.begin_object(Family::wall, outer ? "outer" : "inner", {0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y), yaw});
      s.add(Footprint::box(0.5 * (pa + pb), yaw, 0.5 * (p1 - p0), 0.5 * t), 0, h);
    }
  };
  for (const Opening& o : openings) {
    piece(cursor, o.s0);
    cursor = o.s1;
    const double w = o.s1 - o.s0;
    const std::string& leaf = choose(r, m.door_leaf);
    const Vec2 mid = a + (0.5 * (o.s0 + o.s1)) * u;
    lay.doorways.push_back({mid, u, w, t, lay.keep_clear.size()});
    lay.keep_clear.push_back({mid, yaw, 0.5 * w + 0.1, m.doorway_clearance});  // doorway, both sides
    if (leaf == "none") continue;
    const DoorLeaf type = leaf == "solid" ? DoorLeaf::solid : leaf == "glass_panel" ? DoorLeaf::glass_panel : DoorLeaf::full_glass;
    const bool hinge_at_start = r.chance(0.5);
    const Vec2 hinge = a + (hinge_at_start ? o.s0 : o.s1) * u;
    const double closed_yaw = hinge_at_start ? yaw : yaw + pi;
    double angle = 0;
    if (r.chance(m.door_open_probability)) angle = (r.chance(0.5) ? 1 : -1) * deg(r.uniform(60, 110));
    add_door(s, hinge, closed_yaw, w, angle, type);
    if (angle != 0) {
      const Vec2 c = hinge + rotate({0.5 * w, 0}, closed_yaw + angle);
      lay.keep_clear.push_back({c, closed_yaw + angle, 0.5 * w + 0.05, 0.1});
    }
  }
  piece(cursor, len + 0.5 * t);
  (void)n;
}

// Random doorway positions along a wall of length len.
inline std::vector<Opening> draw_openings(Rng& r, const MixSpec& m, double len, int count) {
  std::vector<Opening> out;
  for (int k = 0; k < count * 6 && static_cast<int>(out.size()) < count; ++k) {
    const double w = draw(r, m.door_width);
    if (len < w + 0.6) break;
    const double s0 = r.uniform(0.3, len - 0.3 - w);
    bool clash = false;
    for (const Opening& o : out) clash |= s0 < o.s1 + 0.4 && s0 + w > o.s0 - 0.4;
    if (!clash) out.push_back({s0, s0 + w});
  }
  return out;
}

// A rectangular room [0,W] x [0,D] with doors onto a ring corridor closed by outer walls.
inline Layout build_room(Scene& s, Rng& r, const MixSpec& m) {
  Layout lay;
  lay.kind = "room";
  const double W = draw(r, m.room_size), D = draw(r, m.room_size);
  const double t = draw(r, m.wall_thickness), h = draw(r, m.wall_height), c = draw(r, m.ring_corridor_width);
  const Vec2 corner[4] = {{-0.5 * t, -0.5 * t}, {W + 0.5 * t, -0.5 * t}, {W + 0.5 * t, D + 0.5 * t}, {-0.5 * t, D + 0.5 * t}};
  // Distribute the doors over the four walls.
  std::vector<int> per_wall(4, 0);
  for (int k = draw(r, m.doors); k > 0; --k) ++per_wall[static_cast<std::size_t>(r.integer(0, 3))];
  for (int w = 0; w < 4; ++w) {
    const Vec2 a = corner[w], b = corner[(w + 1) % 4];
    build_wall(s, lay, r, m, a, b, t, h, draw_openings(r, m, norm(b - a), per_wall[static_cast<std::size_t>(w)]), false);
  }
  const double e = t + c + 0.5 * t;  // outer wall centre line offset
  const Vec2 outer[4] = {{-e, -e}, {W + e, -e}, {W + e, D + e}, {-e, D + e}};
  for (int w = 0; w < 4; ++w) build_wall(s, lay, r, m, outer[w], outer[(w + 1) % 4], t, h, {}, true);
  lay.faces = {{{0, 0}, {W, 0}, {0, 1}}, {{W, 0}, {W, D}, {-1, 0}}, {{W, D}, {0, D}, {0, -1}}, {{0, D}, {0, 0}, {1, 0}}};
  lay.interiors = {{0, 0, W, D}};
  const double o = t + c;
  s.free_space = {{0, 0, W, D}, {-o, -o, W + o, -t}, {-o, D + t, W + o, D + o}, {-o, -t, -t, D + t}, {W + t, -t, W + o, D + t}};
  return lay;
}

// A corridor [0,L] x [0,C] with doors on both sides into side rooms, split by dividers.
inline Layout build_corridor(Scene& s, Rng& r, const MixSpec& m) {
  Layout lay;
  lay.kind = "corridor";
  const double L = draw(r, m.corridor_length), C = draw(r, m.corridor_width);
  const double t = draw(r, m.wall_thickness), h = draw(r, m.wall_height);
  const double R0 = draw(r, m.side_room_depth), R1 = draw(r, m.side_room_depth);
  const double yb = -0.5 * t, yt = C + 0.5 * t;
  auto lower = draw_openings(r, m, L + t, draw(r, m.doors));
  auto upper = draw_openings(r, m, L + t, draw(r, m.doors));
  build_wall(s, lay, r, m, {-0.5 * t, yb}, {L + 0.5 * t, yb}, t, h, lower, false);
  build_wall(s, lay, r, m, {L + 0.5 * t, yt}, {-0.5 * t, yt}, t, h, upper, false);
  // Outer shell: end walls and the back walls of the side rooms.
  const double y0 = -t - R0 - 0.5 * t, y1 = C + t + R1 + 0.5 * t;
  const Vec2 shell[4] = {{-0.5 * t, y0}, {L + 0.5 * t, y0}, {L + 0.5 * t, y1}, {-0.5 * t, y1}};
  for (int w = 0; w < 4; ++w) build_wall(s, lay, r, m, shell[w], shell[(w + 1) % 4], t, h, {}, true);
  // Dividers between neighbouring doorways make separate side rooms.
  auto dividers = [&](std::vector<Opening> ops, double ya, double yb2, bool flipped) {
    std::sort(ops.begin(), ops.end(), [](const Opening& p, const Opening& q) { return p.s0 < q.s0; });
    for (std::size_t k = 1; k < ops.size(); ++k) {
      const double sx = 0.5 * (ops[k - 1].s1 + ops[k].s0);
      const double x = flipped ? L + 0.5 * t - sx : -0.5 * t + sx;
      s.begin_object(Family::wall, "divider", {x, 0.5 * (ya + yb2), pi / 2});
      add_wall(s, {x, ya}, {x, yb2}, t, h);
    }
  };
  dividers(lower, -t, y0, false);
  dividers(upper, C + t, y1, true);
  lay.faces = {{{0, 0}, {L, 0}, {0, 1}}, {{L, C}, {0, C}, {0, -1}}};
  lay.interiors = {{0, 0, L, C}};
  s.free_space = {{0, 0, L, C}, {0, y0 + 0.5 * t, L, -t}, {0, C + t, L, y1 - 0.5 * t}};
  return lay;
}

// An L-shaped corridor, a layout held out of every training split (docs/navigation.md): leg A
// [0,L1] x [0,C] along x, leg B [L1-C,L1] x [C,C+L2] turning left at its end, doorways in its walls
// onto the space between it and a rectangular outer shell (side_room_depth away).
inline Layout build_l_corridor(Scene& s, Rng& r, const MixSpec& m) {
  Layout lay;
  lay.kind = "l_corridor";
  const double C = draw(r, m.corridor_width), t = draw(r, m.wall_thickness), h = draw(r, m.wall_height);
  const double L1 = std::max(draw(r, m.corridor_length), C + 3.0), L2 = std::max(0.6 * draw(r, m.corridor_length), 3.0);
  const double R = draw(r, m.side_room_depth);
  const std::array<Vec2, 6> c = l_corridor_centre_line(L1, L2, C, t);
  for (int w = 0; w < 6; ++w) {
    const Vec2 a = c[static_cast<std::size_t>(w)], b = c[static_cast<std::size_t>((w + 1) % 6)];
    const double len = norm(b - a);
    const int doors = w == 2 || w == 5 ? 0 : draw(r, m.doors);  // none in the two end walls
    build_wall(s, lay, r, m, a, b, t, h, draw_openings(r, m, len, doors), false);
  }
  const double x0 = -t - R, y0 = -t - R, x1 = L1 + t + R, y1 = C + L2 + t + R;
  const Vec2 shell[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int w = 0; w < 4; ++w) build_wall(s, lay, r, m, shell[w], shell[(w + 1) % 4], t, h, {}, true);
  lay.faces = {{{0, 0}, {L1, 0}, {0, 1}},           {{L1, 0}, {L1, C + L2}, {-1, 0}},
               {{L1, C + L2}, {L1 - C, C + L2}, {0, -1}}, {{L1 - C, C + L2}, {L1 - C, C}, {1, 0}},
               {{L1 - C, C}, {0, C}, {0, -1}}};
  lay.interiors = {{0, 0, L1, C}, {L1 - C, C, L1, C + L2}};
  s.free_space = lay.interiors;
  return lay;
}

// A large hall with few things in it: lone objects far from walls.
inline Layout build_open(Scene& s, Rng& r, const MixSpec& m) {
  Layout lay;
  lay.kind = "open";
  const double W = draw(r, m.hall_size), D = draw(r, m.hall_size);
  const double t = draw(r, m.wall_thickness), h = draw(r, m.wall_height);
  const Vec2 corner[4] = {{-0.5 * t, -0.5 * t}, {W + 0.5 * t, -0.5 * t}, {W + 0.5 * t, D + 0.5 * t}, {-0.5 * t, D + 0.5 * t}};
  for (int w = 0; w < 4; ++w) {
    const Vec2 a = corner[w], b = corner[(w + 1) % 4];
    build_wall(s, lay, r, m, a, b, t, h, draw_openings(r, m, norm(b - a), w == 0 ? draw(r, m.doors) : 0), true);
  }
  lay.faces = {{{0, 0}, {W, 0}, {0, 1}}, {{W, 0}, {W, D}, {-1, 0}}, {{W, D}, {0, D}, {0, -1}}, {{0, D}, {0, 0}, {1, 0}}};
  lay.interiors = {{0, 0, W, D}};
  s.free_space = {{0, 0, W, D}};
  return lay;
}

}  // namespace hallucinate::sim
