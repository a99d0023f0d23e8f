// A building and a drive through it (docs/finetune.md): splits that scan the same rooms again
// (scenes_from), the simulated drive, and the recording a robot would log.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hallucinate_sim/record.hpp"

using namespace hallucinate::sim;

namespace {

const std::string recipes = HALLUCINATE_SIM_RECIPES;

Recipe parse(const std::string& text) {
  std::istringstream in(text);
  return parse_recipe(in, "test.recipe");
}

const char* building_recipe =
    "[mix building]\nlayout = room\n"
    "[split building]\nmix = building\nscenes = 3\nscans_per_scene = 1\n"
    "[split again]\nscenes_from = building\nscenes = 3\nscans_per_scene = 5\n";

bool same_parts(const Scene& a, const Scene& b) {
  if (a.parts.size() != b.parts.size()) return false;
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    const Footprint &f = a.parts[i].footprint, &g = b.parts[i].footprint;
    if (f.kind != g.kind || f.vertex_count != g.vertex_count || f.radius != g.radius || f.centre.x != g.centre.x ||
        a.parts[i].z_max != b.parts[i].z_max)
      return false;
    for (std::size_t v = 0; v < f.vertex_count; ++v)
      if (f.vertices[v].x != g.vertices[v].x || f.vertices[v].y != g.vertices[v].y) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("scenes_from scans the very rooms of another split from poses of its own") {
  const Recipe rec = parse(building_recipe);
  const SplitSpec& building = split_named(rec, "building");
  const SplitSpec& again = split_named(rec, "again");
  CHECK(again.mix == "building");
  for (long long k = 0; k < 3; ++k) {
    const DrawnScene a = split_scene(rec, building, k), b = split_scene(rec, again, k);
    CHECK(same_parts(a.scene, b.scene));
    REQUIRE(b.poses.size() == 5);
    CHECK((b.poses[0].x != a.poses[0].x || b.poses[0].y != a.poses[0].y));
  }
  // Another split's scenes are other rooms.
  const Recipe other = parse(std::string(building_recipe) + "[split other]\nmix = building\nscenes = 1\nscans_per_scene = 1\n");
  CHECK_FALSE(same_parts(split_scene(other, split_named(other, "other"), 0).scene, split_scene(other, building, 0).scene));
}

TEST_CASE("scenes_from: an unknown split, a mix beside it, too many scenes or a chain are one-line errors") {
  auto error_of = [](const std::string& text) {
    try {
      parse(text);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string base = "[mix building]\nlayout = room\n[split building]\nmix = building\nscenes = 3\nscans_per_scene = 1\n";
  CHECK(error_of(base + "[split t]\nscenes_from = nowhere\nscenes = 1\nscans_per_scene = 1\n").find("unknown split 'nowhere'") != std::string::npos);
  CHECK(error_of(base + "[split t]\nscenes_from = building\nmix = building\nscenes = 1\nscans_per_scene = 1\n").find("give no mix") != std::string::npos);
  CHECK(error_of(base + "[split t]\nscenes_from = building\nscenes = 4\nscans_per_scene = 1\n").find("has 3 scenes") != std::string::npos);
  CHECK(error_of(base + "[split t]\nscenes_from = building\nscenes = 1\nscans_per_scene = 1\n[split u]\nscenes_from = t\nscenes = 1\nscans_per_scene = 1\n")
            .find("borrows its scenes itself") != std::string::npos);
}

TEST_CASE("a drive moves at its speed and turn rate, one frame per period, never closer than the robot radius") {
  const Recipe rec = parse(building_recipe);
  const DrawnScene room = split_scene(rec, split_named(rec, "building"), 1);
  DriveSpec spec;
  Rng rng(3);
  const auto path = drive(room.scene, rec.truth, rec.laser, 90.0, spec, rng);
  REQUIRE(path.size() == 180);
  const double step = spec.speed / spec.rate, turn = spec.turn_rate / spec.rate;
  double travelled = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    CAPTURE(i);
    for (const Part& part : room.scene.parts) {
      if (part.z_max < rec.truth.eps || part.z_min > rec.truth.robot_height) continue;
      CHECK(distance_to(part.footprint, {path[i].x, path[i].y}) >= rec.truth.robot_radius - 1e-9);
    }
    if (i == 0) continue;
    const double moved = std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
    // Within one period the robot turns, drives, or does a part of each: never more than both.
    CHECK(moved <= step + 1e-9);
    CHECK(std::fabs(wrap_angle(path[i].yaw - path[i - 1].yaw)) <= turn + 1e-9);
    travelled += moved;
  }
  CHECK(travelled > 0.25 * 90.0 * spec.speed);  // it drives, not only turns
}

TEST_CASE("record writes what recording.txt says, and recording.txt reads back exactly") {
  Recipe rec = parse(building_recipe);
  rec.camera.width = 40;
  rec.camera.height = 30;
  const std::string dir = std::string(HALLUCINATE_TEST_TMP) + "/record_test";
  std::filesystem::remove_all(dir);
  RecordOptions o;
  o.out_dir = dir;
  o.split = "building";
  o.minutes = 0.5;  // 10 s per room at 2 Hz
  const RecordingInfo info = record_drive(rec, o);
  CHECK(info.frames == 60);
  CHECK(info.laser_beams == 541);
  CHECK(info.depth_width == 40);
  std::ifstream in(dir + "/recording.txt");
  const RecordingInfo back = parse_recording(in, dir + "/recording.txt");
  CHECK(back.frames == info.frames);
  CHECK(back.laser_angle_min == info.laser_angle_min);
  CHECK(back.laser_angle_increment == info.laser_angle_increment);
  CHECK(back.camera.intrinsics.fx == info.camera.intrinsics.fx);
  CHECK(back.camera.mount.pitch == info.camera.mount.pitch);
  CHECK(back.camera.limits.max_depth == info.camera.limits.max_depth);
  const auto bytes = [&](const char* name) { return std::filesystem::file_size(dir + "/" + name); };
  CHECK(bytes("scans.npy") == 128 + 60 * 541 * 4);
  CHECK(bytes("depth.npy") == 128 + 60 * 40 * 30 * 4);
  CHECK(bytes("poses.npy") == 128 + 60 * 3 * 4);
  // The same drive again gives the same bytes (a recording is reproducible from its recipe).
  const std::string first = [&] { std::ifstream f(dir + "/scans.npy", std::ios::binary); return std::string(std::istreambuf_iterator<char>(f), {}); }();
  o.out_dir = dir + "_again";
  record_drive(rec, o);
  std::ifstream f2(dir + "_again/scans.npy", std::ios::binary);
  CHECK(first == std::string(std::istreambuf_iterator<char>(f2), {}));
}

TEST_CASE("recording.txt: a missing, repeated, unknown or malformed key is a one-line error naming it") {
  RecordingInfo r;
  r.frames = 2;
  r.rate = 2;
  r.laser_beams = 541;
  r.depth_width = r.depth_height = 4;
  const std::string good = recording_text(r);
  auto error_of = [](const std::string& text) {
    std::istringstream in(text);
    try {
      parse_recording(in, "rec.txt");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of(good) == "no error");
  std::string missing = good;
  missing.erase(missing.find("fx "), missing.find('\n', missing.find("fx ")) - missing.find("fx ") + 1);
  CHECK(error_of(missing) == "rec.txt: no 'fx' line");
  CHECK(error_of(good + "fx 3\n").find("'fx' given twice") != std::string::npos);
  CHECK(error_of(good + "colour blue\n").find("unknown key 'colour'") != std::string::npos);
  std::string bad = good;
  bad.replace(bad.find("frames 2"), 8, "frames -2");
  CHECK(error_of(bad).find("frames must be a count, not '-2'") != std::string::npos);
  CHECK(error_of(good + "laser\n").find("expected 'key value'") != std::string::npos);
}

TEST_CASE("new_building.recipe: its test splits scan the driven rooms or rooms never driven, nothing else") {
  const Recipe rec = load_recipe(recipes + "/new_building.recipe");
  CHECK(split_named(rec, "test_building").scenes_from == "building");
  CHECK(split_named(rec, "train_full").scenes_from == "building");
  CHECK(split_named(rec, "test_sister").scenes_from.empty());
  const MixSpec& m = rec.mixes.at(split_named(rec, "building").mix);
  CHECK(m.trestle_table_probability == 1);
  CHECK(m.cantilever_chair_probability == 1);
}
