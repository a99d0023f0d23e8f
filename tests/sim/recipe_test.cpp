// Recipe files: values land where they should, and every mistake is one "file:line:" error.
#include <doctest/doctest.h>

#include <sstream>

#include "hallucinate_sim/recipe.hpp"

using namespace hallucinate::sim;

namespace {

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    parse_recipe(in, "r.recipe");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* split = "\n[split train]\nscenes = 1\nscans_per_scene = 1\n";

}  // namespace

TEST_CASE("a recipe's values are read, mixes inherit from their base") {
  std::istringstream in(
      "# comment\n[dataset]\nseed = 99\n[sensor]\nbeams = 128  # paper\nnoise_sigma = 0.02\n"
      "angle_increment_deg = 0.25\n[truth]\neps = 0.1\nrobot_height = 1.2\n"
      "[mix a]\nchairs_free = 2..5\nlayout = open\n[mix b]\nbase = a\nchairs_free = 1\n"
      "[split s]\nmix = b\nscenes = 3\nscans_per_scene = 4\n");
  const Recipe r = parse_recipe(in, "r.recipe");
  CHECK(r.seed == 99);
  CHECK(r.laser.beams == 128);
  CHECK(r.laser.noise_sigma_min == 0.02);
  CHECK(r.laser.noise_sigma_max == 0.02);
  CHECK(r.laser.angle_increment == doctest::Approx(0.25 * pi / 180));
  CHECK(r.truth.eps == 0.1);
  CHECK(r.truth.robot_height == 1.2);
  REQUIRE(r.mixes.count("b"));
  CHECK(r.mixes.at("a").chairs_free.lo == 2);
  CHECK(r.mixes.at("a").chairs_free.hi == 5);
  CHECK(r.mixes.at("b").chairs_free.lo == 1);
  CHECK(r.mixes.at("b").chairs_free.hi == 1);
  CHECK(r.mixes.at("b").layout.size() == 1);  // inherited from a
  CHECK(r.mixes.at("b").layout[0].first == "open");
  REQUIRE(r.splits.size() == 1);
  CHECK(r.splits[0].pairs() == 12);
}

TEST_CASE("mistakes are reported with file and line") {
  CHECK(error_of(std::string("[sensor]\nbeamz = 3\n") + split) == "r.recipe:2: unknown key 'beamz' in [sensor]");
  CHECK(error_of(std::string("[sensor]\nmax_range = 3O\n") + split) == "r.recipe:2: bad number '3O' for 'max_range'");
  CHECK(error_of(std::string("[sensor]\nnoise_sigma = 0.01..x\n") + split) == "r.recipe:2: bad number 'x' for 'noise_sigma'");
  CHECK(error_of(std::string("[sensor]\nbeams = 0\n") + split) == "r.recipe:2: value 0 for 'beams' is outside [1, 720]");
  CHECK(error_of(std::string("[sensor]\nbeams = 12.5\n") + split) == "r.recipe:2: bad integer '12.5' for 'beams'");
  CHECK(error_of(std::string("[sensor]\nbeams = 720\nangle_increment_deg = 1\n") + split) ==
        "r.recipe:1: beams * angle_increment_deg exceeds 360 degrees");
  CHECK(error_of(std::string("[sensors]\n") + split) ==
        "r.recipe:1: unknown section [sensors] (known: dataset, sensor, truth, camera, mix, split)");
  CHECK(error_of(std::string("[sensor]\nbeams 126\n") + split) == "r.recipe:2: expected 'key = value', got 'beams 126'");
  CHECK(error_of("beams = 1\n") == "r.recipe:1: key 'beams' outside any [section]");
  CHECK(error_of(std::string("[sensor\n") + split) == "r.recipe:1: section header must end with ']'");
  CHECK(error_of(std::string("[mix m]\npeople = 3..1\n") + split) == "r.recipe:2: range '3..1' for 'people' has min > max");
  CHECK(error_of(std::string("[mix m]\nlayout = room:1, castle:2\n") + split) ==
        "r.recipe:2: bad choice 'castle' for 'layout' (allowed: corridor, l_corridor, open, room)");
  CHECK(error_of(std::string("[mix m]\nbase = nothere\n") + split) == "r.recipe:2: unknown base mix 'nothere' (define it above)");
  CHECK(error_of(std::string("[mix m]\nsofas = 1\nsofas = 2\n") + split) == "r.recipe:3: key 'sofas' given twice in [mix m]");
  CHECK(error_of("[split train]\nscenes = 1\n") == "r.recipe:1: [split train] needs 'scenes' and 'scans_per_scene'");
  CHECK(error_of("[split train]\nmix = zz\nscenes = 1\nscans_per_scene = 1\n") ==
        "r.recipe:2: unknown mix 'zz' (define [mix zz] above)");
  CHECK(error_of("[split]\nscenes = 1\n") == "r.recipe:1: [split] needs a name, e.g. [split train]");
  CHECK(error_of("[dataset]\nseed = 1\n") == "r.recipe:1: recipe defines no [split NAME]");
  CHECK(error_of(std::string("[truth]\nsource = lidar\n") + split) ==
        "r.recipe:2: bad value 'lidar' for 'source' (allowed: analytic, camera)");
  CHECK(error_of(std::string("[dataset]\ntext_output = maybe\n") + split) ==
        "r.recipe:2: bad value 'maybe' for 'text_output' (expected true or false)");
}

TEST_CASE("the default recipe: train >= 30000, test >= 10000, and the named hard splits") {
  const Recipe r = load_recipe(std::string(HALLUCINATE_SIM_RECIPES) + "/default.recipe");
  std::map<std::string, std::size_t> pairs;
  for (const SplitSpec& s : r.splits) pairs[s.name] = s.pairs();
  CHECK(pairs["train"] >= 30000);
  CHECK(pairs["test"] >= 10000);
  CHECK(pairs.count("val") == 1);
  for (const char* hard : {"test_perpendicular_tables", "test_lone_objects", "test_glass"}) {
    CAPTURE(hard);
    CHECK(pairs[hard] >= 1000);
  }
  CHECK(r.laser.beams == 126);
  CHECK(r.laser.height == 0.21);
  CHECK(r.truth.eps == 0.05);
  CHECK(r.truth.robot_height == 1.5);
}

TEST_CASE("named sensors: start from [sensor], keep its grid, and a split names one") {
  std::istringstream in(
      "[sensor]\nbeams = 126\nlaser_height = 0.21\n[sensor coarse]\nlaser_increment_deg = 1\nlaser_height = 0.3\n"
      "[split a]\nsensor = coarse\nscenes = 1\nscans_per_scene = 1\n[split b]\nscenes = 1\nscans_per_scene = 1\n");
  const Recipe r = parse_recipe(in, "r.recipe");
  REQUIRE(r.lasers.count("coarse"));
  CHECK(r.lasers.at("coarse").beams == 126);
  CHECK(r.lasers.at("coarse").height == doctest::Approx(0.3));
  CHECK(r.lasers.at("coarse").laser_increment == doctest::Approx(pi / 180));
  CHECK(r.laser.laser_increment == 0);
  CHECK(r.splits[0].sensor == "coarse");
  CHECK(r.splits[1].sensor.empty());
  CHECK(error_of("[sensor x]\nbeams = 128\n" + std::string(split)) ==
        "r.recipe:1: [sensor x] must keep the model grid of [sensor] (beams, angle_increment_deg); give the laser's own "
        "spacing as laser_increment_deg");
  CHECK(error_of("[split s]\nsensor = nope\nscenes = 1\nscans_per_scene = 1\n") ==
        "r.recipe:2: unknown sensor 'nope' (define [sensor nope] above)");
  CHECK(error_of("[sensor x]\n[sensor x]\n" + std::string(split)) == "r.recipe:2: [sensor x] defined twice");
}
