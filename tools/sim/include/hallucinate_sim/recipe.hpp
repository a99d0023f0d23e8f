// Dataset recipes: sensor, ground truth, scene mixes and splits, read from a config file
// (format in config.hpp, keys documented in docs/dataset.md).
#pragma once

#include <cctype>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hallucinate_sim/camera.hpp"
#include "hallucinate_sim/config.hpp"
#include "hallucinate_sim/laser.hpp"

namespace hallucinate::sim {

// How one family of scenes is drawn: layout, sizes, and how many objects of each family.
struct MixSpec {
  Weights layout{{"room", 3}, {"corridor", 2}, {"open", 1}};  // "l_corridor" is held out of training
  FloatRange room_size{3.0, 8.0};
  FloatRange ring_corridor_width{1.2, 2.5};
  FloatRange corridor_length{8.0, 25.0};
  FloatRange corridor_width{1.4, 2.6};
  FloatRange side_room_depth{3.0, 5.0};
  FloatRange hall_size{8.0, 18.0};
  FloatRange wall_thickness{0.10, 0.25};
  FloatRange wall_height{2.5, 3.0};
  IntRange doors{1, 3};
  FloatRange door_width{0.8, 1.1};
  double door_open_probability = 0.5;
  Weights door_leaf{{"solid", 3}, {"glass_panel", 1}, {"full_glass", 1}};
  double glass_wall_probability = 0.1;  // each inner wall piece becomes a glass partition
  double window_probability = 0.15;     // each outer wall piece gets a window
  IntRange pillars{0, 1};
  IntRange tables_parallel{0, 2};
  IntRange tables_perpendicular{0, 2};
  IntRange tables_free{0, 1};
  IntRange tables_across{0, 0};  // tables spanning a passage (corridor) from wall to wall
  IntRange tables_across_doorways{0, 0};  // tables parallel to a wall, spanning one of its doorways
  double pedestal_table_probability = 0.25;
  // Held-out styles (docs/navigation.md): 0 in every training split; at 0 no random number is drawn.
  double trestle_table_probability = 0.0;    // a four-legged table is built on trestle panels instead
  double cantilever_chair_probability = 0.0; // a four-legged chair is a cantilever (sled) chair instead
  // The varied style (families.hpp: other heights, six legs, two columns, T-legs, stools, other swivel
  // bases; none of the held-out styles): each table and chair is drawn from it with this probability.
  // At 0 no random number is drawn (older recipes give the same bytes).
  double varied_furniture_probability = 0.0;
  // Bins, boxes, stands and plants (families.hpp, training only); at 0..0 no random number is drawn.
  IntRange clutter{0, 0};
  IntRange desks{0, 2};
  IntRange chairs_free{0, 2};
  IntRange chairs_at_tables{0, 4};
  double swivel_chair_probability = 0.4;
  IntRange shelves{0, 2};
  IntRange sofas{0, 1};
  IntRange people{0, 2};
  double look_at_object_probability = 0.5;  // robot faces a piece of furniture (else any heading)
  double doorway_clearance = 1.0;           // furniture keeps this far from a doorway, both sides [m]
  double free_table_wall_clearance = 0.8;   // a free-standing table's centre keeps this far from walls [m]
};

struct SplitSpec {
  std::string name, mix;
  long long scenes = 0, scans_per_scene = 0;
  int line = 0;
  std::string sensor;  // a [sensor NAME], or empty for [sensor]
  // Another split whose scenes (rooms) this one scans again from other poses: the same building,
  // e.g. the unseen scans of the building a robot recorded a drive in. Its mix is that split's.
  std::string scenes_from;
  std::size_t pairs() const { return static_cast<std::size_t>(scenes * scans_per_scene); }
};

enum class TruthSource { analytic, camera };

struct Recipe {
  std::string path;
  std::uint64_t seed = 2018;
  bool text_output = false;
  LaserSpec laser;                          // [sensor]: the model grid's laser
  std::map<std::string, LaserSpec> lasers;  // [sensor NAME]: other lasers on the same grid
  TruthSpec truth;
  TruthSource source = TruthSource::analytic;
  DepthCameraSpec camera;
  std::map<std::string, MixSpec> mixes{{"default", MixSpec{}}};
  std::vector<SplitSpec> splits;
};

namespace detail {

inline void read_mix(SectionReader& r, MixSpec& m) {
  r.weights("layout", m.layout, {"room", "corridor", "open", "l_corridor"});
  r.range("room_size", m.room_size, 2.0, 30.0);
  r.range("ring_corridor_width", m.ring_corridor_width, 0.9, 6.0);
  r.range("corridor_length", m.corridor_length, 4.0, 60.0);
  r.range("corridor_width", m.corridor_width, 1.0, 6.0);
  r.range("side_room_depth", m.side_room_depth, 2.0, 10.0);
  r.range("hall_size", m.hall_size, 4.0, 40.0);
  r.range("wall_thickness", m.wall_thickness, 0.05, 0.5);
  r.range("wall_height", m.wall_height, 1.6, 5.0);
  r.count("doors", m.doors, 0, 6);
  r.range("door_width", m.door_width, 0.6, 2.0);
  r.real("door_open_probability", m.door_open_probability, 0, 1);
  r.weights("door_leaf", m.door_leaf, {"none", "solid", "glass_panel", "full_glass"});
  r.real("glass_wall_probability", m.glass_wall_probability, 0, 1);
  r.real("window_probability", m.window_probability, 0, 1);
  r.count("pillars", m.pillars, 0, 10);
  r.count("tables_parallel", m.tables_parallel, 0, 10);
  r.count("tables_perpendicular", m.tables_perpendicular, 0, 10);
  r.count("tables_free", m.tables_free, 0, 10);
  r.count("tables_across", m.tables_across, 0, 10);
  r.count("tables_across_doorways", m.tables_across_doorways, 0, 10);
  r.real("pedestal_table_probability", m.pedestal_table_probability, 0, 1);
  r.real("trestle_table_probability", m.trestle_table_probability, 0, 1);
  r.real("cantilever_chair_probability", m.cantilever_chair_probability, 0, 1);
  r.real("varied_furniture_probability", m.varied_furniture_probability, 0, 1);
  r.count("clutter", m.clutter, 0, 30);
  r.count("desks", m.desks, 0, 10);
  r.count("chairs_free", m.chairs_free, 0, 20);
  r.count("chairs_at_tables", m.chairs_at_tables, 0, 20);
  r.real("swivel_chair_probability", m.swivel_chair_probability, 0, 1);
  r.count("shelves", m.shelves, 0, 10);
  r.count("sofas", m.sofas, 0, 10);
  r.count("people", m.people, 0, 20);
  r.real("look_at_object_probability", m.look_at_object_probability, 0, 1);
  r.real("doorway_clearance", m.doorway_clearance, 0, 3);
  r.real("free_table_wall_clearance", m.free_table_wall_clearance, 0, 3);
}

inline void read_sensor(SectionReader& r, LaserSpec& l, int line) {
  std::string preset = "s300";
  r.word("preset", preset, {"s300"});
  long long beams = static_cast<long long>(l.beams);
  FloatRange sigma{l.noise_sigma_min, l.noise_sigma_max};
  FloatRange height{l.height, std::max(l.height, l.height_max)};
  FloatRange reach{l.reach, std::max(l.reach, l.reach_max)};
  double laser_increment_deg = l.laser_increment * 180 / pi, jitter_deg = l.angular_jitter * 180 / pi;
  double grazing_deg = l.grazing_angle * 180 / pi;
  r.integer("beams", beams, 1, 720);
  r.real("angle_increment_deg", l.angle_increment, 0.01, 10, pi / 180);
  r.real("max_range", l.max_range, 0.5, 200);
  r.real("range_min", l.range_min, 0, 5);
  r.range("laser_height", height, 0, 3);  // a range: each scene draws its own
  r.range("laser_range", reach, 0.5, 200);  // the laser's reach; a range: each scene draws its own
  r.real("laser_increment_deg", laser_increment_deg, 0, 10);
  r.real("mixed_pixel_probability", l.mixed_pixel_probability, 0, 1);
  r.real("grazing_dropout_probability", l.grazing_dropout_probability, 0, 1);
  r.real("grazing_angle_deg", grazing_deg, 0, 90);
  r.real("angular_jitter_deg", jitter_deg, 0, 5);
  r.range("noise_sigma", sigma, 0, 1);
  r.real("quantisation", l.quantisation, 0, 1);
  r.real("dropout_probability", l.dropout_probability, 0, 1);
  r.real("glass_return_probability", l.glass_return_probability, 0, 1);
  r.apply();
  l.beams = static_cast<std::size_t>(beams);
  l.noise_sigma_min = sigma.lo;
  l.noise_sigma_max = sigma.hi;
  l.height = height.lo;
  l.height_max = height.hi > height.lo ? height.hi : 0;
  l.reach = reach.lo;
  l.reach_max = reach.hi > reach.lo ? reach.hi : 0;
  if (l.reach_max > l.max_range || l.reach > l.max_range)
    r.fail(line, "laser_range (this section's or [sensor]'s) exceeds max_range; laser_range = max_range turns it off");
  l.laser_increment = laser_increment_deg * pi / 180;
  l.angular_jitter = jitter_deg * pi / 180;
  l.grazing_angle = grazing_deg * pi / 180;
  if (l.field_of_view() > two_pi + 1e-9) r.fail(line, "beams * angle_increment_deg exceeds 360 degrees");
}

}  // namespace detail

// Parses a recipe; throws ConfigError("file:line: ...") on any problem.
inline Recipe parse_recipe(std::istream& in, const std::string& file) {
  Recipe rec;
  rec.path = file;
  std::vector<ConfigSection> sections = parse_config(in, file);
  std::map<std::string, int> split_lines;
  for (const ConfigSection& sec : sections) {
    SectionReader r(sec, file);
    auto needs_name = [&](bool want) {
      if (want && sec.name.empty()) r.fail(sec.line, "[" + sec.type + "] needs a name, e.g. [" + sec.type + " train]");
      if (!want && !sec.name.empty()) r.fail(sec.line, "[" + sec.type + "] takes no name");
    };
    if (sec.type == "dataset") {
      needs_name(false);
      long long seed = static_cast<long long>(rec.seed);
      r.integer("seed", seed, 0, 9007199254740991LL);
      r.flag("text_output", rec.text_output);
      r.apply();
      rec.seed = static_cast<std::uint64_t>(seed);
    } else if (sec.type == "sensor") {
      // [sensor] is the model grid's laser; [sensor NAME] starts from it and changes the laser only.
      if (sec.name.empty()) {
        detail::read_sensor(r, rec.laser, sec.line);
      } else {
        if (rec.lasers.count(sec.name)) r.fail(sec.line, "[sensor " + sec.name + "] defined twice");
        LaserSpec l = rec.laser;
        detail::read_sensor(r, l, sec.line);
        if (l.beams != rec.laser.beams || l.angle_increment != rec.laser.angle_increment)
          r.fail(sec.line, "[sensor " + sec.name + "] must keep the model grid of [sensor] (beams, angle_increment_deg); "
                 "give the laser's own spacing as laser_increment_deg");
        rec.lasers[sec.name] = l;
      }
    } else if (sec.type == "truth") {
      needs_name(false);
      std::string source = "analytic";
      r.real("eps", rec.truth.eps, 0, 3);
      r.real("robot_height", rec.truth.robot_height, 0.1, 5);
      r.real("robot_radius", rec.truth.robot_radius, 0.05, 2);
      r.word("source", source, {"analytic", "camera"});
      r.apply();
      rec.source = source == "camera" ? TruthSource::camera : TruthSource::analytic;
      if (rec.truth.eps > rec.truth.robot_height) r.fail(sec.line, "eps must not exceed robot_height");
    } else if (sec.type == "camera") {
      needs_name(false);
      DepthCameraSpec& c = rec.camera;
      long long w = static_cast<long long>(c.width), h = static_cast<long long>(c.height);
      r.integer("width", w, 8, 4096);
      r.integer("height", h, 8, 4096);
      r.real("hfov_deg", c.hfov, 1, 170, pi / 180);
      r.real("vfov_deg", c.vfov, 1, 170, pi / 180);
      r.real("min_depth", c.min_depth, 0, 100);
      r.real("max_depth", c.max_depth, 0.1, 100);
      r.real("mount_height", c.mount_height, 0, 5);
      r.real("pitch_deg", c.pitch, -89, 89, pi / 180);
      r.real("yaw_deg", c.yaw, -180, 180, pi / 180);
      r.real("noise_a", c.noise_a, 0, 1);
      r.real("noise_b", c.noise_b, 0, 1);
      r.apply();
      c.width = static_cast<std::size_t>(w);
      c.height = static_cast<std::size_t>(h);
    } else if (sec.type == "mix") {
      needs_name(true);
      MixSpec m;
      std::string base;
      if (const ConfigEntry* e = r.find("base")) {  // inherit first, then override
        const auto it = rec.mixes.find(e->value);
        if (it == rec.mixes.end()) r.fail(e->line, "unknown base mix '" + e->value + "' (define it above)");
        m = it->second;
      }
      r.text("base", base);
      detail::read_mix(r, m);
      r.apply();
      rec.mixes[sec.name] = m;
    } else if (sec.type == "split") {
      needs_name(true);
      SplitSpec s;
      s.name = sec.name;
      s.mix = "default";
      s.line = sec.line;
      r.text("mix", s.mix);
      r.text("sensor", s.sensor);
      r.text("scenes_from", s.scenes_from);
      r.integer("scenes", s.scenes, 1, 10000000);
      r.integer("scans_per_scene", s.scans_per_scene, 1, 100000);
      r.apply();
      if (!r.find("scenes") || !r.find("scans_per_scene"))
        r.fail(sec.line, "[split " + s.name + "] needs 'scenes' and 'scans_per_scene'");
      if (const ConfigEntry* e = r.find("sensor"); e && !rec.lasers.count(s.sensor))
        r.fail(e->line, "unknown sensor '" + s.sensor + "' (define [sensor " + s.sensor + "] above)");
      if (const ConfigEntry* e = r.find("mix"); e && !rec.mixes.count(s.mix))
        r.fail(e->line, "unknown mix '" + s.mix + "' (define [mix " + s.mix + "] above)");
      if (const ConfigEntry* e = r.find("scenes_from")) {
        const SplitSpec* from = nullptr;
        for (const SplitSpec& o : rec.splits) from = o.name == s.scenes_from ? &o : from;
        if (!from) r.fail(e->line, "scenes_from: unknown split '" + s.scenes_from + "' (define it above)");
        if (!from->scenes_from.empty()) r.fail(e->line, "scenes_from: split '" + s.scenes_from + "' borrows its scenes itself");
        if (r.find("mix")) r.fail(e->line, "a split with scenes_from takes the mix of '" + s.scenes_from + "'; give no mix");
        if (s.scenes > from->scenes)
          r.fail(e->line, "scenes_from '" + s.scenes_from + "' has " + std::to_string(from->scenes) + " scenes, fewer than " + std::to_string(s.scenes));
        s.mix = from->mix;
      }
      if (split_lines.count(s.name)) r.fail(sec.line, "split '" + s.name + "' defined twice");
      for (char c : s.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
          r.fail(sec.line, "split name '" + s.name + "' may use only letters, digits, '_' and '-'");
      split_lines[s.name] = sec.line;
      rec.splits.push_back(s);
    } else {
      r.fail(sec.line, "unknown section [" + sec.type + "] (known: dataset, sensor, truth, camera, mix, split)");
    }
  }
  if (rec.splits.empty()) throw ConfigError(file + ":" + std::to_string(sections.empty() ? 1 : sections.back().line) + ": recipe defines no [split NAME]");
  return rec;
}

inline Recipe load_recipe(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ":0: cannot open recipe file");
  return parse_recipe(in, path);
}

}  // namespace hallucinate::sim
