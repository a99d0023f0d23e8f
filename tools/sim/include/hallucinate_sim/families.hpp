// Object families: each builder adds one object's parts to a scene at a given pose and size.
// Sizes are plain structs so tests and demo scenes can place objects of known geometry;
// random_*() draw the sizes used by the domain-randomised generator.
//
// Local frames: x along the object's length, y across it; objects that stand against a wall
// (desk, shelf, sofa, chair backs) have their back at local -y and face +y.
#pragma once

#include <array>
#include <string>

#include "hallucinate_sim/rng.hpp"
#include "hallucinate_sim/scene.hpp"

namespace hallucinate::sim {

inline Vec2 local_to_world(Pose2D p, Vec2 local) { return Vec2{p.x, p.y} + rotate(local, p.yaw); }

inline void add_box(Scene& s, Pose2D p, Vec2 local_centre, double hx, double hy, double z0, double z1,
                    Material m = Material::solid) {
  s.add(Footprint::box(local_to_world(p, local_centre), p.yaw, hx, hy), z0, z1, m);
}
inline void add_post(Scene& s, Pose2D p, Vec2 local_centre, double r, double z0, double z1) {
  s.add(Footprint::circle(local_to_world(p, local_centre), r), z0, z1);
}

// ---------------------------------------------------------------- building
// A straight wall from a to b; it overruns its ends by half its thickness so corners close.
inline void add_wall(Scene& s, Vec2 a, Vec2 b, double thickness, double height,
                     Material m = Material::solid) {
  const Vec2 d = b - a;
  const double len = norm(d);
  if (len <= 1e-9) return;
  const double yaw = std::atan2(d.y, d.x);
  s.add(Footprint::box(0.5 * (a + b), yaw, 0.5 * len + 0.5 * thickness, 0.5 * thickness), 0, height, m);
}

// The wall centre line of an L-shaped corridor, counter-clockwise from the start of leg A: leg A
// [0,L1] x [0,C] along x, leg B [L1-C,L1] x [C,C+L2] turning left at its end; walls of thickness t.
inline std::array<Vec2, 6> l_corridor_centre_line(double L1, double L2, double C, double t) {
  const double e = 0.5 * t;
  return {{{-e, -e}, {L1 + e, -e}, {L1 + e, C + L2 + e}, {L1 - C - e, C + L2 + e}, {L1 - C - e, C + e}, {-e, C + e}}};
}

// A glass partition; mullion_spacing > 0 adds solid posts at the ends and every spacing metres.
inline void add_glass_wall(Scene& s, Vec2 a, Vec2 b, double thickness, double height, double mullion_spacing) {
  s.begin_object(Family::glass_wall, mullion_spacing > 0 ? "mullions" : "frameless",
                 {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), std::atan2(b.y - a.y, b.x - a.x)});
  add_wall(s, a, b, 0.6 * thickness, height, Material::glass);
  if (mullion_spacing <= 0) return;
  const double len = norm(b - a);
  const Vec2 u = (1.0 / len) * (b - a);
  const double yaw = std::atan2(u.y, u.x);
  const int gaps = std::max(1, static_cast<int>(std::round(len / mullion_spacing)));
  for (int k = 0; k <= gaps; ++k) {
    const Vec2 c = a + (len * k / gaps) * u;
    s.add(Footprint::box(c, yaw, 0.03, 0.5 * thickness), 0, height);
  }
}

// A wall section with a window: solid below the sill, glass pane, solid lintel above.
inline void add_window_wall(Scene& s, Vec2 a, Vec2 b, double thickness, double height, double sill,
                            double top) {
  s.begin_object(Family::window, "sill", {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), std::atan2(b.y - a.y, b.x - a.x)});
  const Vec2 d = b - a;
  const double len = norm(d), yaw = std::atan2(d.y, d.x);
  const Vec2 c = 0.5 * (a + b);
  s.add(Footprint::box(c, yaw, 0.5 * len, 0.5 * thickness), 0, sill);
  s.add(Footprint::box(c, yaw, 0.5 * len, 0.15 * thickness), sill, top, Material::glass);
  s.add(Footprint::box(c, yaw, 0.5 * len, 0.5 * thickness), top, height);
}

enum class DoorLeaf { solid, glass_panel, full_glass };
inline const char* to_string(DoorLeaf t) {
  return t == DoorLeaf::solid ? "solid" : t == DoorLeaf::glass_panel ? "glass_panel" : "full_glass";
}

// A door leaf hinged at `hinge`, closing along direction `wall_yaw` over `width`; open_angle 0 is
// closed, positive swings counter-clockwise. glass_panel: solid below 1 m, glass above (the
// laser sees it); full_glass: glass leaf in thin solid stiles (the laser sees only the stiles).
inline void add_door(Scene& s, Vec2 hinge, double wall_yaw, double width, double open_angle, DoorLeaf leaf) {
  const double yaw = wall_yaw + open_angle;
  const Pose2D p{hinge.x, hinge.y, yaw};
  std::string variant = std::string(to_string(leaf)) + (open_angle == 0 ? "_closed" : "_open");
  s.begin_object(Family::door, variant, p);
  const double t = 0.02, h = 2.05;
  switch (leaf) {
    case DoorLeaf::solid: add_box(s, p, {0.5 * width, 0}, 0.5 * width, t, 0, h); break;
    case DoorLeaf::glass_panel:
      add_box(s, p, {0.5 * width, 0}, 0.5 * width, t, 0, 1.0);
      add_box(s, p, {0.5 * width, 0}, 0.5 * width, 0.5 * t, 1.0, h, Material::glass);
      break;
    case DoorLeaf::full_glass:
      add_box(s, p, {0.5 * width, 0}, 0.5 * width - 0.04, 0.5 * t, 0, h, Material::glass);
      add_box(s, p, {0.02, 0}, 0.02, t, 0, h);
      add_box(s, p, {width - 0.02, 0}, 0.02, t, 0, h);
      break;
  }
}

inline void add_pillar(Scene& s, Vec2 c, double radius, double height) {
  s.begin_object(Family::pillar, "round", {c.x, c.y, 0});
  s.add(Footprint::circle(c, radius), 0, height);
}

// ---------------------------------------------------------------- tables and desks
struct TableSize {
  double length = 1.2, width = 0.8;  // top; a round top uses length as its diameter
  double top_height = 0.74, top_thickness = 0.03;
  double leg_radius = 0.025, leg_inset = 0.05;
  bool pedestal = false;  // one central column (round top) instead of four legs
  double column_radius = 0.05;
  // Trestle: a solid panel across each end instead of four legs, joined by a stretcher above the
  // laser. A held-out style (docs/navigation.md): no training recipe draws it.
  bool trestle = false;
  double panel_thickness = 0.04, panel_inset = 0.1;  // panel_inset: from the top's end to the panel
  // The varied style (random_varied_table; training only): more ways to hold a top up. Defaults give
  // the four-legged table above, part for part.
  int legs_per_side = 2;          // 3: a middle leg on each long side
  double leg_inset_y = -1;        // across the width; < 0: leg_inset
  bool square_legs = false;
  bool twin_columns = false;      // two columns along the length on feet below eps (long bench tables)
  bool end_posts = false;         // one post under each end's middle on a foot below eps (T-legs)
};
inline TableSize random_table(Rng& r, bool pedestal) {
  TableSize t;
  t.pedestal = pedestal;
  t.length = pedestal ? r.uniform(0.6, 1.1) : r.uniform(0.8, 2.0);
  t.width = pedestal ? t.length : r.uniform(0.6, std::min(1.0, t.length));
  t.top_height = r.uniform(0.70, 0.78);
  t.top_thickness = r.uniform(0.02, 0.04);
  t.leg_radius = r.uniform(0.015, 0.035);
  t.leg_inset = r.uniform(0.03, 0.10);
  t.column_radius = r.uniform(0.04, 0.07);
  return t;
}
// The held-out table style: sizes as random_table's four-legged tables, ends on trestle panels.
inline TableSize random_trestle_table(Rng& r) {
  TableSize t = random_table(r, false);
  t.trestle = true;
  t.panel_thickness = r.uniform(0.03, 0.06);
  t.panel_inset = r.uniform(0.05, 0.2);
  return t;
}
// The varied style: tables of other heights (coffee tables to bar tables) and supports than the
// seen styles' (six legs, square legs, legs set in, two columns, T-legs), for training on more kinds
// of "a top above what the laser sees". Never panels across an end (the held-out trestle) nor
// any of the held-out chair's parts.
inline TableSize random_varied_table(Rng& r) {
  TableSize t;
  const double kind = r.uniform();
  t.top_height = r.chance(0.25) ? r.uniform(0.40, 0.60) : r.chance(0.2) ? r.uniform(0.85, 1.10) : r.uniform(0.65, 0.80);
  t.top_thickness = r.uniform(0.02, 0.06);
  t.column_radius = r.uniform(0.03, 0.10);
  if (kind < 0.15) {  // one column under a round top
    t.pedestal = true;
    t.length = r.uniform(0.5, 1.2);
    t.width = t.length;
    return t;
  }
  t.length = r.uniform(0.6, 2.4);
  t.width = r.uniform(0.45, std::min(1.2, t.length));
  t.leg_radius = r.uniform(0.012, 0.05);
  t.square_legs = r.chance(0.5);
  t.leg_inset = r.uniform(0.02, std::min(0.3, 0.25 * t.length));
  t.leg_inset_y = r.uniform(0.02, std::min(0.25, 0.3 * t.width));
  if (kind < 0.30) t.twin_columns = true;
  else if (kind < 0.45) t.end_posts = true;
  else if (kind < 0.65 && t.length >= 1.4) t.legs_per_side = 3;
  return t;
}

// How a table's top is held up, as its variant names start: four_legs, pedestal, trestle (held out),
// and the varied style's six_legs, twin_columns, t_legs.
inline std::string table_support_name(const TableSize& t) {
  return t.pedestal ? "pedestal" : t.trestle ? "trestle" : t.twin_columns ? "twin_columns" : t.end_posts ? "t_legs"
         : t.legs_per_side == 3 ? "six_legs" : "four_legs";
}

inline Obb table_obb(Pose2D p, const TableSize& t) { return {{p.x, p.y}, p.yaw, 0.5 * t.length, 0.5 * t.width}; }

inline void add_table(Scene& s, Pose2D p, const TableSize& t, std::string variant) {
  s.begin_object(Family::table, std::move(variant), p);
  const double under = t.top_height - t.top_thickness;
  if (t.pedestal) {
    s.add(Footprint::circle({p.x, p.y}, 0.5 * t.length), under, t.top_height);
    add_post(s, p, {0, 0}, t.column_radius, 0.04, under);
    // Foot plate is below eps: neither the laser nor the ground truth can see it.
    add_post(s, p, {0, 0}, 0.3 * t.length, 0, 0.03);
    return;
  }
  add_box(s, p, {0, 0}, 0.5 * t.length, 0.5 * t.width, under, t.top_height);
  if (t.trestle) {
    const double px = 0.5 * t.length - t.panel_inset - 0.5 * t.panel_thickness, py = 0.5 * t.width - 0.06;
    for (double sx : {-1.0, 1.0}) add_box(s, p, {sx * px, 0}, 0.5 * t.panel_thickness, py, 0, under);
    add_box(s, p, {0, 0}, px, 0.025, 0.45, 0.55);  // the stretcher, above any laser of 0.1-0.4 m
    return;
  }
  const double lx = 0.5 * t.length - t.leg_inset, ly = 0.5 * t.width - (t.leg_inset_y < 0 ? t.leg_inset : t.leg_inset_y);
  if (t.twin_columns || t.end_posts) {
    // Two supports on the long axis; their feet (below eps) are seen by neither laser nor truth.
    const double x = t.end_posts ? lx : 0.3 * t.length;
    for (double sx : {-1.0, 1.0}) {
      if (t.end_posts) add_box(s, p, {sx * x, 0}, t.leg_radius, t.leg_radius, 0.04, under);
      else add_post(s, p, {sx * x, 0}, t.column_radius, 0.04, under);
      add_box(s, p, {sx * x, 0}, t.end_posts ? 0.03 : 0.15, t.end_posts ? ly : 0.15, 0, 0.03);
    }
    return;
  }
  auto leg = [&](Vec2 c) {
    if (t.square_legs) add_box(s, p, c, t.leg_radius, t.leg_radius, 0, under);
    else add_post(s, p, c, t.leg_radius, 0, under);
  };
  for (Vec2 c : {Vec2{lx, ly}, Vec2{-lx, ly}, Vec2{-lx, -ly}, Vec2{lx, -ly}}) leg(c);
  if (t.legs_per_side == 3)
    for (double sy : {-1.0, 1.0}) leg({0, sy * ly});
}

struct DeskSize {
  double length = 1.6, depth = 0.8, top_height = 0.74, top_thickness = 0.03;
  double panel_thickness = 0.025;
  bool modesty_panel = true;  // back panel, 0.35 m up to the top: above the laser
  bool drawer_unit = false;   // a drawer block instead of the right side panel
};
inline DeskSize random_desk(Rng& r) {
  DeskSize d;
  d.length = r.uniform(1.2, 1.8);
  d.depth = r.uniform(0.6, 0.85);
  d.top_height = r.uniform(0.70, 0.78);
  d.top_thickness = r.uniform(0.02, 0.04);
  d.panel_thickness = r.uniform(0.018, 0.03);
  d.modesty_panel = r.chance(0.5);
  d.drawer_unit = r.chance(0.3);
  return d;
}
inline Obb desk_obb(Pose2D p, const DeskSize& d) { return {{p.x, p.y}, p.yaw, 0.5 * d.length, 0.5 * d.depth}; }

inline void add_desk(Scene& s, Pose2D p, const DeskSize& d, std::string variant) {
  s.begin_object(Family::desk, std::move(variant), p);
  const double under = d.top_height - d.top_thickness;
  const double hx = 0.5 * d.length, hy = 0.5 * d.depth, pt = 0.5 * d.panel_thickness;
  add_box(s, p, {0, 0}, hx, hy, under, d.top_height);
  add_box(s, p, {-hx + pt, 0}, pt, hy, 0, under);
  if (d.drawer_unit)
    add_box(s, p, {hx - 0.22, 0.02}, 0.2, hy - 0.04, 0.06, under);
  else
    add_box(s, p, {hx - pt, 0}, pt, hy, 0, under);
  if (d.modesty_panel) add_box(s, p, {0, -hy + pt + 0.02}, hx - 2 * pt, pt, 0.35, under);
}

// ---------------------------------------------------------------- chairs
struct ChairSize {
  double seat = 0.45, seat_height = 0.46, seat_thickness = 0.04;
  double leg_radius = 0.015;
  double back_height = 0.40, back_thickness = 0.04;  // back rises this far above the seat
  bool swivel = false;  // office chair: central column on a five-spoke base
  // Cantilever (sled) chair: two front uprights of a tube frame whose runners lie below eps; the
  // seat and back hang behind them. A held-out style (docs/navigation.md): no training recipe draws it.
  bool cantilever = false;
  // The varied style (random_varied_chair; training only). Defaults give the chairs above.
  bool backless = false;   // a stool
  int legs = 4;            // 3: a three-legged stool
  double leg_inset = 0;    // legs set in from the seat's corners
  int spokes = 5;          // a swivel chair's base
  double spoke_length = 0.32;
};
inline ChairSize random_chair(Rng& r, bool swivel) {
  ChairSize c;
  c.swivel = swivel;
  c.seat = r.uniform(0.40, 0.50);
  c.seat_height = r.uniform(0.42, 0.50);
  c.seat_thickness = r.uniform(0.03, 0.06);
  c.leg_radius = r.uniform(0.010, 0.020);
  c.back_height = r.uniform(0.30, 0.45);
  c.back_thickness = r.uniform(0.03, 0.06);
  return c;
}
inline ChairSize random_cantilever_chair(Rng& r) {
  ChairSize c = random_chair(r, false);
  c.cantilever = true;
  return c;
}
// The varied style: stools (three or four legs, bar height), legs set in, swivel bases of four or
// five spokes of other lengths. Never the held-out cantilever's two front uprights.
inline ChairSize random_varied_chair(Rng& r) {
  ChairSize c = random_chair(r, false);
  c.seat = r.uniform(0.35, 0.55);
  if (r.chance(0.2)) c.seat_height = r.uniform(0.60, 0.80);
  c.leg_radius = r.uniform(0.008, 0.025);
  const double kind = r.uniform();
  if (kind < 0.3) {
    c.swivel = true;
    c.spokes = r.chance(0.5) ? 4 : 5;
    c.spoke_length = r.uniform(0.25, 0.36);
  } else {
    c.leg_inset = r.uniform(0.0, 0.08);
    if (kind < 0.55) {
      c.backless = true;
      c.legs = r.chance(0.5) ? 3 : 4;
    }
  }
  return c;
}

// As chair variant names start: four_legs, swivel, cantilever (held out), and the varied style's stool.
inline std::string chair_support_name(const ChairSize& c) {
  return c.swivel ? "swivel" : c.cantilever ? "cantilever" : c.backless ? "stool" : "four_legs";
}

inline Obb chair_obb(Pose2D p, const ChairSize& c) {
  const double h = c.swivel ? (c.spoke_length > 0.32 ? c.spoke_length + 0.01 : 0.33) : 0.5 * c.seat;
  return {{p.x, p.y}, p.yaw, h, h};
}

inline void add_chair(Scene& s, Pose2D p, const ChairSize& c, std::string variant) {
  s.begin_object(Family::chair, std::move(variant), p);
  const double h = 0.5 * c.seat, under = c.seat_height - c.seat_thickness;
  add_box(s, p, {0, 0}, h, h, under, c.seat_height);
  if (!c.backless)
    add_box(s, p, {0, -h + 0.5 * c.back_thickness}, h, 0.5 * c.back_thickness, c.seat_height,
            c.seat_height + c.back_height);
  if (c.cantilever) {
    const double x = h - 0.02, tube = 0.012;
    for (double sx : {-1.0, 1.0}) {
      add_post(s, p, {sx * x, h - 0.02}, tube, 0, under);                        // front upright
      add_box(s, p, {sx * x, 0.05}, tube, h + 0.02, 0, 0.025);                  // runner, below eps
    }
    return;
  }
  if (c.swivel) {
    add_post(s, p, {0, 0}, 0.03, 0.10, under);
    // Spokes just above eps (five; the varied style also four): the robot's wheels hit them, the
    // laser passes over them.
    for (int k = 0; k < c.spokes; ++k) {
      const double a = two_pi * k / c.spokes;
      const Pose2D spoke{p.x, p.y, p.yaw + a};
      add_box(s, spoke, {0.5 * c.spoke_length, 0}, 0.5 * c.spoke_length, 0.02, 0.04, 0.10);
    }
    return;
  }
  const double l = h - c.leg_radius - c.leg_inset;
  if (c.legs == 3) {
    for (int k = 0; k < 3; ++k) {
      const double a = two_pi * k / 3 + pi / 2;
      add_post(s, p, {l * std::cos(a), l * std::sin(a)}, c.leg_radius, 0, under);
    }
    return;
  }
  for (Vec2 q : {Vec2{l, l}, Vec2{-l, l}, Vec2{-l, -l}, Vec2{l, -l}}) add_post(s, p, q, c.leg_radius, 0, under);
}

// ---------------------------------------------------------------- shelves, sofas, people
enum class ShelfKind { overhang, on_legs, wall_cabinet };
struct ShelfSize {
  ShelfKind kind = ShelfKind::overhang;
  double length = 1.0;
  double depth_low = 0.30, depth_up = 0.45;  // overhang: narrow base, deeper upper part
  double split_height = 0.6;                 // where the upper part starts (on_legs: leg height)
  double height = 1.9;                       // top (wall_cabinet: bottom at split_height)
};
inline ShelfSize random_shelf(Rng& r) {
  ShelfSize sh;
  const double k = r.uniform();
  sh.kind = k < 0.5 ? ShelfKind::overhang : k < 0.8 ? ShelfKind::on_legs : ShelfKind::wall_cabinet;
  sh.length = r.uniform(0.6, 2.0);
  sh.depth_low = r.uniform(0.2, 0.35);
  sh.depth_up = sh.depth_low + r.uniform(0.1, 0.3);
  sh.split_height = sh.kind == ShelfKind::overhang ? r.uniform(0.3, 0.9)
                    : sh.kind == ShelfKind::on_legs ? r.uniform(0.25, 0.4) : r.uniform(0.9, 1.2);
  sh.height = sh.kind == ShelfKind::wall_cabinet ? sh.split_height + r.uniform(0.4, 0.7) : r.uniform(1.6, 2.1);
  return sh;
}
inline const char* to_string(ShelfKind k) {
  return k == ShelfKind::overhang ? "overhang" : k == ShelfKind::on_legs ? "on_legs" : "wall_cabinet";
}
inline Obb shelf_obb(Pose2D p, const ShelfSize& sh) {
  const double d = std::max(sh.depth_low, sh.depth_up);
  return {local_to_world(p, {0, 0.5 * d}), p.yaw, 0.5 * sh.length, 0.5 * d};
}

// The shelf's back is on the pose's local x axis (y = 0) and it extends toward +y.
inline void add_shelf(Scene& s, Pose2D p, const ShelfSize& sh) {
  s.begin_object(Family::shelf, to_string(sh.kind), p);
  const double hx = 0.5 * sh.length;
  switch (sh.kind) {
    case ShelfKind::overhang:
      add_box(s, p, {0, 0.5 * sh.depth_low}, hx, 0.5 * sh.depth_low, 0, sh.split_height);
      add_box(s, p, {0, 0.5 * sh.depth_up}, hx, 0.5 * sh.depth_up, sh.split_height, sh.height);
      break;
    case ShelfKind::on_legs: {
      const double d = sh.depth_up;
      add_box(s, p, {0, 0.5 * d}, hx, 0.5 * d, sh.split_height, sh.height);
      for (Vec2 q : {Vec2{hx - 0.03, 0.03}, Vec2{-hx + 0.03, 0.03}, Vec2{hx - 0.03, d - 0.03}, Vec2{-hx + 0.03, d - 0.03}})
        add_box(s, p, q, 0.02, 0.02, 0, sh.split_height);
      break;
    }
    case ShelfKind::wall_cabinet:
      add_box(s, p, {0, 0.5 * sh.depth_up}, hx, 0.5 * sh.depth_up, sh.split_height, sh.height);
      break;
  }
}

struct SofaSize {
  double length = 1.8, depth = 0.9, seat_height = 0.42, back_height = 0.85, back_thickness = 0.2;
  double arm_width = 0.15, arm_height = 0.6;
};
inline SofaSize random_sofa(Rng& r) {
  SofaSize f;
  f.length = r.uniform(0.8, 2.4);
  f.depth = r.uniform(0.75, 1.0);
  f.seat_height = r.uniform(0.38, 0.46);
  f.back_height = r.uniform(0.7, 0.95);
  f.back_thickness = r.uniform(0.12, 0.25);
  f.arm_width = r.uniform(0.08, 0.22);
  f.arm_height = r.uniform(0.5, 0.68);
  return f;
}
inline Obb sofa_obb(Pose2D p, const SofaSize& f) { return {{p.x, p.y}, p.yaw, 0.5 * f.length, 0.5 * f.depth}; }

// Low and solid down to the floor: the laser sees the whole front.
inline void add_sofa(Scene& s, Pose2D p, const SofaSize& f) {
  s.begin_object(Family::sofa, f.length < 1.2 ? "armchair" : "sofa", p);
  const double hx = 0.5 * f.length, hy = 0.5 * f.depth;
  add_box(s, p, {0, 0}, hx, hy, 0, f.seat_height);
  add_box(s, p, {0, -hy + 0.5 * f.back_thickness}, hx, 0.5 * f.back_thickness, 0, f.back_height);
  for (double sx : {-1.0, 1.0}) add_box(s, p, {sx * (hx - 0.5 * f.arm_width), 0}, 0.5 * f.arm_width, hy, 0, f.arm_height);
}

struct PersonSize {
  double leg_radius = 0.06, stance = 0.22, stride = 0.1, leg_height = 0.88;
  double torso_hx = 0.2, torso_hy = 0.12, torso_top = 1.7;
};
inline PersonSize random_person(Rng& r) {
  PersonSize q;
  q.leg_radius = r.uniform(0.045, 0.075);
  q.stance = r.uniform(0.16, 0.30);
  q.stride = r.uniform(-0.3, 0.3);
  q.leg_height = r.uniform(0.8, 0.95);
  q.torso_hx = r.uniform(0.17, 0.24);
  q.torso_hy = r.uniform(0.10, 0.15);
  q.torso_top = r.uniform(1.5, 1.9);
  return q;
}
inline Obb person_obb(Pose2D p, const PersonSize& q) {
  return {{p.x, p.y}, p.yaw, std::max(q.torso_hx, 0.5 * q.stance + q.leg_radius), std::max(q.torso_hy, 0.5 * std::abs(q.stride) + q.leg_radius)};
}

// Two legs (what the laser sees) under a wider torso (what the robot would bump into).
inline void add_person(Scene& s, Pose2D p, const PersonSize& q) {
  s.begin_object(Family::person, "standing", p);
  add_post(s, p, {-0.5 * q.stance, -0.5 * q.stride}, q.leg_radius, 0, q.leg_height);
  add_post(s, p, {0.5 * q.stance, 0.5 * q.stride}, q.leg_radius, 0, q.leg_height);
  add_box(s, p, {0, 0}, q.torso_hx, q.torso_hy, q.leg_height, q.torso_top);
}

// ---------------------------------------------------------------- clutter (training only)
// What real floors hold besides furniture (docs/dataset.md, the `clutter` mix key): solid things
// the laser sees whole (bins; boxes, cabinets, printers), thin stands with nothing in the truth's
// band but their pole (floor lamps, coat stands: the base lies below eps), and plants whose leaves
// overhang their pot. They teach that a post or a block is not always under something wider.
enum class ClutterKind : std::uint8_t { bin, box, stand, plant };
inline const char* to_string(ClutterKind k) {
  switch (k) {
    case ClutterKind::bin: return "bin";
    case ClutterKind::box: return "box";
    case ClutterKind::stand: return "stand";
    case ClutterKind::plant: return "plant";
  }
  return "?";
}
struct ClutterSize {
  ClutterKind kind = ClutterKind::bin;
  double hx = 0.15, hy = 0.15;  // a box's half sizes; a round thing's radius is hx
  double height = 0.5;          // the top of the bin, the box, the stand's pole, the plant's pot
  double base_radius = 0.15, base_height = 0.03;  // a stand's foot (below eps)
  double leaves_radius = 0.3, leaves_top = 1.0;   // a plant's leaves, from the pot's top up
};
inline ClutterSize random_clutter(Rng& r) {
  ClutterSize c;
  const double u = r.uniform(0.0, 1.0);
  c.kind = u < 0.3 ? ClutterKind::bin : u < 0.6 ? ClutterKind::box : u < 0.8 ? ClutterKind::stand : ClutterKind::plant;
  switch (c.kind) {
    case ClutterKind::bin:
      c.hx = c.hy = r.uniform(0.10, 0.22);
      c.height = r.uniform(0.30, 0.80);
      break;
    case ClutterKind::box:
      c.hx = r.uniform(0.15, 0.45);
      c.hy = r.uniform(0.15, 0.35);
      c.height = r.uniform(0.45, 1.30);
      break;
    case ClutterKind::stand:
      c.hx = c.hy = r.uniform(0.01, 0.03);
      c.height = r.uniform(1.6, 1.9);
      c.base_radius = r.uniform(0.12, 0.22);
      c.base_height = r.uniform(0.02, 0.04);
      break;
    case ClutterKind::plant:
      c.hx = c.hy = r.uniform(0.12, 0.25);
      c.height = r.uniform(0.25, 0.50);
      c.leaves_radius = c.hx + r.uniform(0.05, 0.30);
      c.leaves_top = r.uniform(0.7, 1.6);
      break;
  }
  return c;
}
inline double clutter_half_x(const ClutterSize& c) {
  return c.kind == ClutterKind::stand ? c.base_radius : c.kind == ClutterKind::plant ? c.leaves_radius : c.hx;
}
inline double clutter_half_y(const ClutterSize& c) { return c.kind == ClutterKind::box ? c.hy : clutter_half_x(c); }
inline Obb clutter_obb(Pose2D p, const ClutterSize& c) { return {{p.x, p.y}, p.yaw, clutter_half_x(c), clutter_half_y(c)}; }

inline void add_clutter(Scene& s, Pose2D p, const ClutterSize& c) {
  s.begin_object(Family::clutter, to_string(c.kind), p);
  switch (c.kind) {
    case ClutterKind::bin: add_post(s, p, {0, 0}, c.hx, 0, c.height); break;
    case ClutterKind::box: add_box(s, p, {0, 0}, c.hx, c.hy, 0, c.height); break;
    case ClutterKind::stand:
      add_post(s, p, {0, 0}, c.base_radius, 0, c.base_height);
      add_post(s, p, {0, 0}, c.hx, 0, c.height);
      break;
    case ClutterKind::plant:
      add_post(s, p, {0, 0}, c.hx, 0, c.height);
      add_post(s, p, {0, 0}, c.leaves_radius, c.height, c.leaves_top);
      break;
  }
}

}  // namespace hallucinate::sim
