// Domain randomisation: furniture and people injected at random positions and rotations,
// against walls (parallel or perpendicular) or free-standing, without overlapping.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "hallucinate_sim/layouts.hpp"

namespace hallucinate::sim {

class Placer {
 public:
  Placer(Scene& s, const Layout& lay, Rng& r) : s_(s), lay_(lay), r_(r), taken_(lay.keep_clear) {}

  // Tries up to `attempts` random poses; `make` returns the object's box for a pose and builds
  // it only when `build` is true. Returns the index of the placed box, or -1.
  using Maker = std::function<Obb(Pose2D, bool build)>;

  int against_wall(double depth_from_face, double half_along, Maker make, double gap_max, int attempts = 30) {
    if (lay_.faces.empty()) return -1;
    for (int k = 0; k < attempts; ++k) {
      const WallFace& f = lay_.faces[static_cast<std::size_t>(r_.integer(0, static_cast<int>(lay_.faces.size()) - 1))];
      const double len = norm(f.b - f.a);
      if (len < 2 * half_along + 0.1) continue;
      const Vec2 u = (1.0 / len) * (f.b - f.a);
      const double along = r_.uniform(half_along + 0.05, len - half_along - 0.05);
      const double gap = r_.uniform(0.0, gap_max);
      const Vec2 c = f.a + along * u + (gap + depth_from_face) * f.in;
      // Object local +y points away from the wall.
      const Pose2D p{c.x, c.y, std::atan2(f.in.y, f.in.x) - pi / 2};
      if (try_place(p, make)) return static_cast<int>(taken_.size()) - 1;
    }
    return -1;
  }

  int free_standing(double wall_clearance, Maker make, int attempts = 30) {
    for (int k = 0; k < attempts; ++k) {
      const Region& g = lay_.interiors[static_cast<std::size_t>(r_.integer(0, static_cast<int>(lay_.interiors.size()) - 1))];
      if (g.x1 - g.x0 < 2 * wall_clearance || g.y1 - g.y0 < 2 * wall_clearance) {
        wall_clearance = 0.25;  // small room: get as far from walls as it allows
      }
      const Pose2D p{r_.uniform(g.x0 + wall_clearance, g.x1 - wall_clearance),
                     r_.uniform(g.y0 + wall_clearance, g.y1 - wall_clearance), r_.uniform(-pi, pi)};
      if (try_place(p, make)) return static_cast<int>(taken_.size()) - 1;
    }
    return -1;
  }

  // Places without checking against box `except` (a chair pushed under its own table).
  bool at(Pose2D p, Maker make, int except = -1) { return try_place(p, make, except); }
  // Places without checking against the doorways' keep-clear boxes (door swings still count).
  bool at_over_doorways(Pose2D p, Maker make) {
    std::vector<bool> skip(taken_.size(), false);
    for (const Doorway& d : lay_.doorways) skip[d.keep_clear] = true;
    return try_place(p, make, -1, &skip);
  }

 private:
  bool inside(const Obb& b) const {
    for (const Region& g : lay_.interiors) {
      const Vec2 ux = rotate({b.hx, 0}, b.yaw), uy = rotate({0, b.hy}, b.yaw);
      bool all = true;
      for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0}) {
          const Vec2 q = b.c + sx * ux + sy * uy;
          all &= q.x >= g.x0 - 1e-6 && q.x <= g.x1 + 1e-6 && q.y >= g.y0 - 1e-6 && q.y <= g.y1 + 1e-6;
        }
      if (all) return true;
    }
    return false;
  }
  bool try_place(Pose2D p, const Maker& make, int except = -1, const std::vector<bool>* skip = nullptr) {
    const Obb box = make(p, false);
    if (!inside(box)) return false;
    for (std::size_t k = 0; k < taken_.size(); ++k)
      if (static_cast<int>(k) != except && !(skip && k < skip->size() && (*skip)[k]) && overlaps(box, taken_[k], 0.05))
        return false;
    make(p, true);
    taken_.push_back(box);
    return true;
  }

  Scene& s_;
  const Layout& lay_;
  Rng& r_;
  std::vector<Obb> taken_;
};

// Fills a layout with furniture and people as the mix asks.
inline void populate(Scene& s, const Layout& lay, Rng& r, const MixSpec& m) {
  Placer place(s, lay, r);
  struct TableSpot {
    int box;
    Pose2D pose;
    TableSize size;
  };
  std::vector<TableSpot> tables;

  // A table that does not fit is redrawn (new size) a few times before giving up, so small
  // rooms still get the tables their mix asks for.
  auto table = [&](const char* mode) {
    for (int redraw = 0; redraw < 5; ++redraw) {
      const bool varied = m.varied_furniture_probability > 0 && r.chance(m.varied_furniture_probability);
      const bool pedestal = !varied && r.chance(m.pedestal_table_probability);
      TableSize t = varied ? random_varied_table(r) : random_table(r, pedestal);
      if (!varied && !pedestal && m.trestle_table_probability > 0 && r.chance(m.trestle_table_probability)) {
        t.trestle = true;
        t.panel_thickness = r.uniform(0.03, 0.06);
        t.panel_inset = r.uniform(0.05, 0.2);
      }
      std::string variant = table_support_name(t) + "_" + mode;
      Pose2D placed{};
      auto make = [&](Pose2D p, bool build) {
        if (build) {
          add_table(s, p, t, variant);
          placed = p;
        }
        return table_obb(p, t);
      };
      int box = -1;
      const std::string md = mode;
      if (md == "parallel") {
        box = place.against_wall(0.5 * t.width, 0.5 * t.length, make, 0.3);
      } else if (md == "perpendicular") {
        // Long axis along the wall normal: turn the table a quarter and push its end to the wall.
        auto turned = [&](Pose2D p, bool build) {
          const Vec2 in = rotate({0, 1}, p.yaw);
          const double shift = 0.5 * t.length - 0.5 * t.width;
          return make({p.x + shift * in.x, p.y + shift * in.y, p.yaw + pi / 2}, build);
        };
        box = place.against_wall(0.5 * t.width, 0.5 * t.width, turned, 0.3);
      } else {
        box = place.free_standing(m.free_table_wall_clearance, make);
      }
      if (box < 0) continue;
      if (!t.pedestal && !t.twin_columns) tables.push_back({box, placed, t});  // chairs fit under
      return;
    }
  };
  for (int k = draw(r, m.tables_parallel); k > 0; --k) table("parallel");
  for (int k = draw(r, m.tables_perpendicular); k > 0; --k) table("perpendicular");
  for (int k = draw(r, m.tables_free); k > 0; --k) table("free");
  // Tables across a passage: the long axis spans an interior's narrow side (a corridor) with its
  // ends 0.02-0.3 m from the walls, at a random place along it; interiors a table cannot span
  // (rooms, halls) get none. No chairs are pushed under them. Drawn only when the mix asks
  // (tables_across, default 0; then no random number is drawn, so older recipes give the same bytes).
  for (int k = m.tables_across.hi > 0 ? draw(r, m.tables_across) : 0; k > 0; --k) {
    for (int attempt = 0; attempt < 10; ++attempt) {
      const Region& g = lay.interiors[static_cast<std::size_t>(r.integer(0, static_cast<int>(lay.interiors.size()) - 1))];
      const bool along_x = g.x1 - g.x0 >= g.y1 - g.y0;  // the passage runs along its long side
      const double span = along_x ? g.y1 - g.y0 : g.x1 - g.x0;
      const double g0 = r.uniform(0.02, 0.3), g1 = r.uniform(0.02, 0.3);
      TableSize t = random_table(r, false);
      t.length = span - g0 - g1;
      if (t.length < 0.8 || t.length > 2.4) continue;
      t.width = std::min(t.width, t.length);
      const double across = (along_x ? g.y0 : g.x0) + g0 + 0.5 * t.length;
      const double lo = (along_x ? g.x0 : g.y0) + 0.5 * t.width + 0.05, hi = (along_x ? g.x1 : g.y1) - 0.5 * t.width - 0.05;
      if (hi <= lo) continue;
      const double along = r.uniform(lo, hi), jitter = r.uniform(-0.03, 0.03);
      const Pose2D p = along_x ? Pose2D{along, across, pi / 2 + jitter} : Pose2D{across, along, jitter};
      if (place.at(p, [&](Pose2D q, bool build) {
            if (build) add_table(s, q, t, "four_legs_across");
            return table_obb(q, t);
          }))
        break;
    }
  }
  // Tables across a doorway: parallel to the wall, the top spanning the doorway with the legs
  // beyond both jambs (length = doorway width + 0.3-1.0 m), the near edge 0.02-0.4 m from the wall
  // face, on either side of the wall, at a random offset along it, yaw +-0.05 rad. Only the
  // doorway's keep-clear box is ignored (an open door's swing is not). Drawn only when the mix asks
  // (tables_across_doorways, default 0; then no random number is drawn).
  for (int k = m.tables_across_doorways.hi > 0 && !lay.doorways.empty() ? draw(r, m.tables_across_doorways) : 0; k > 0; --k) {
    for (int attempt = 0; attempt < 10; ++attempt) {
      const Doorway& d = lay.doorways[static_cast<std::size_t>(r.integer(0, static_cast<int>(lay.doorways.size()) - 1))];
      TableSize t = random_table(r, false);
      t.length = d.width + r.uniform(0.3, 1.0);
      t.width = std::min(t.width, t.length);
      const double side = r.chance(0.5) ? 1.0 : -1.0;
      const Vec2 n{-d.along.y, d.along.x};
      const double gap = r.uniform(0.02, 0.4);
      // Legs (centres at half length - inset - radius) at least 0.03 m beyond each jamb.
      const double slack = 0.5 * t.length - t.leg_inset - t.leg_radius - 0.5 * d.width - 0.03;
      if (slack <= 0) continue;
      const double offset = r.uniform(-slack, slack), jitter = r.uniform(-0.05, 0.05);
      const Vec2 c = d.centre + offset * d.along + (side * (0.5 * d.wall_thickness + gap + 0.5 * t.width)) * n;
      const Pose2D p{c.x, c.y, std::atan2(d.along.y, d.along.x) + jitter};
      if (place.at_over_doorways(p, [&](Pose2D q, bool build) {
            if (build) add_table(s, q, t, "four_legs_over_doorway");
            return table_obb(q, t);
          }))
        break;
    }
  }

  for (int k = draw(r, m.desks); k > 0; --k) {
    const DeskSize d = random_desk(r);
    place.against_wall(0.5 * d.depth, 0.5 * d.length, [&](Pose2D p, bool build) {
      if (build) add_desk(s, p, d, "against_wall");
      return desk_obb(p, d);
    }, 0.05);
  }
  for (int k = draw(r, m.shelves); k > 0; --k) {
    const ShelfSize sh = random_shelf(r);
    place.against_wall(0.0, 0.5 * sh.length, [&](Pose2D p, bool build) {
      if (build) add_shelf(s, p, sh);
      return shelf_obb(p, sh);
    }, 0.02);
  }
  for (int k = draw(r, m.sofas); k > 0; --k) {
    const SofaSize f = random_sofa(r);
    auto make = [&](Pose2D p, bool build) {
      if (build) add_sofa(s, p, f);
      return sofa_obb(p, f);
    };
    if (r.chance(0.7)) place.against_wall(0.5 * f.depth, 0.5 * f.length, make, 0.1);
    else place.free_standing(0.8, make);
  }
  // Chairs pushed under four-legged tables: seat front under the top, back outside it.
  for (int k = draw(r, m.chairs_at_tables); k > 0 && !tables.empty(); --k) {
    const TableSpot& ts = tables[static_cast<std::size_t>(r.integer(0, static_cast<int>(tables.size()) - 1))];
    const bool varied = m.varied_furniture_probability > 0 && r.chance(m.varied_furniture_probability);
    ChairSize c = random_chair(r, false);
    if (varied) {
      c = random_varied_chair(r);
      c.swivel = false;  // a chair pushed under a table stands on legs
    } else if (m.cantilever_chair_probability > 0) {
      c.cantilever = r.chance(m.cantilever_chair_probability);
    }
    const double side = r.chance(0.5) ? 1.0 : -1.0;
    const double end = ts.size.trestle ? ts.size.panel_inset + ts.size.panel_thickness : ts.size.leg_inset + ts.size.leg_radius;
    const double room_x = 0.5 * ts.size.length - end - 0.5 * c.seat - 0.03;
    if (room_x <= 0) continue;
    const double overlap = r.uniform(0.05, std::min(0.25, c.seat - c.back_thickness - 0.03));
    const Vec2 local{r.uniform(-room_x, room_x), side * (0.5 * ts.size.width - overlap + 0.5 * c.seat)};
    const Vec2 w = local_to_world(ts.pose, local);
    const Pose2D p{w.x, w.y, ts.pose.yaw + (side > 0 ? pi : 0.0)};  // facing the table
    place.at(p, [&](Pose2D q, bool build) {
      if (build) add_chair(s, q, c, c.cantilever ? "cantilever_at_table" : c.backless ? "stool_at_table" : "at_table");
      return chair_obb(q, c);
    }, ts.box);
  }
  for (int k = draw(r, m.chairs_free); k > 0; --k) {
    const bool varied = m.varied_furniture_probability > 0 && r.chance(m.varied_furniture_probability);
    ChairSize c = varied ? random_varied_chair(r) : random_chair(r, r.chance(m.swivel_chair_probability));
    if (!varied && !c.swivel && m.cantilever_chair_probability > 0) c.cantilever = r.chance(m.cantilever_chair_probability);
    place.free_standing(1.0, [&](Pose2D p, bool build) {
      if (build) add_chair(s, p, c, chair_support_name(c) + "_alone");
      return chair_obb(p, c);
    });
  }
  for (int k = draw(r, m.people); k > 0; --k) {
    const PersonSize q = random_person(r);
    place.free_standing(0.5, [&](Pose2D p, bool build) {
      if (build) add_person(s, p, q);
      return person_obb(p, q);
    });
  }
  for (int k = draw(r, m.pillars); k > 0; --k) {
    const double rad = r.uniform(0.15, 0.35);
    place.free_standing(1.0, [&](Pose2D p, bool build) {
      if (build) add_pillar(s, {p.x, p.y}, rad, 3.0);
      return Obb{{p.x, p.y}, 0, rad, rad};
    });
  }
  // Clutter last, so a mix without it draws what it drew before (clutter = 0..0: no number drawn).
  for (int k = m.clutter.hi > 0 ? draw(r, m.clutter) : 0; k > 0; --k) {
    const ClutterSize c = random_clutter(r);
    auto make = [&](Pose2D p, bool build) {
      if (build) add_clutter(s, p, c);
      return clutter_obb(p, c);
    };
    if (r.chance(0.5)) place.against_wall(clutter_half_y(c), clutter_half_x(c), make, 0.1);
    else place.free_standing(0.4, make);
  }
}

// One randomised scene (the stand-in for one floor of a building) drawn from a mix.
inline Scene generate_scene(const MixSpec& m, std::uint64_t seed, std::string name = {}) {
  Rng r(seed);
  Scene s;
  s.name = std::move(name);
  const std::string& kind = choose(r, m.layout);
  const Layout lay = kind == "room"       ? build_room(s, r, m)
                     : kind == "corridor"   ? build_corridor(s, r, m)
                     : kind == "l_corridor" ? build_l_corridor(s, r, m)
                                            : build_open(s, r, m);
  populate(s, lay, r, m);
  return s;
}

}  // namespace hallucinate::sim
