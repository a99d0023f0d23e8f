// The paper's planner figure as a test, on the simulator's "table blocking a door" scene: a path
// planned on the raw scan drives through the table top (the laser sees only the legs); one planned on
// what the robot should see -- the ground truth, and the shipped model's hallucination -- does not.
#include <doctest/doctest.h>

#include <fstream>

#include "figure.hpp"
#include "weights.hpp"

using namespace hallucinate;
using namespace hallucinate::planner;

namespace {

const std::string scene_name = "table_blocking_door";
constexpr std::uint64_t demo_seed = 2018;  // hallucinate-sim demos' default: the README's pictures

struct Scans {
  sim::Scene scene;
  sim::LaserSpec laser = sim::LaserSpec::s300(126);
  sim::ScanPair pair;
};

Scans demo_scans() {
  Scans s;
  s.scene = *sim::demo_scene(scene_name);
  sim::PairSimulator simulator(s.scene, s.laser, sim::TruthSpec{});
  sim::Rng rng(sim::scene_seed(demo_seed, scene_name, 0));
  s.pair = simulator.simulate(*s.scene.robot, rng);
  return s;
}

}  // namespace

TEST_CASE("raw scan: the planner reaches the goal through the doorway, across the table top") {
  const Scans s = demo_scans();
  const Planned raw = plan_on(s.scene, s.laser, s.pair.x, sim::TruthSpec{}.robot_radius);
  CHECK(raw.path.reaches_goal);
  CHECK(crosses(s.scene, raw.path, sim::Family::table));
  // The crossing is real collision geometry, not a drawing artefact: some path point is occupied
  // for the robot's height band in the scene itself.
  bool collides = false;
  for (const Vec2& p : raw.path.points) collides = collides || sim::occupied(s.scene, p);
  CHECK(collides);
}

TEST_CASE("a perfect hallucination (the ground truth): the planner stops clear of the table") {
  const Scans s = demo_scans();
  const Planned truth = plan_on(s.scene, s.laser, s.pair.y, sim::TruthSpec{}.robot_radius);
  CHECK_FALSE(crosses(s.scene, truth.path, sim::Family::table));
  for (const Vec2& p : truth.path.points) CHECK_FALSE(sim::occupied(s.scene, p));
  CHECK(truth.path.points.size() > 10);  // it still drives toward the goal
}

// The shipped model at its default risk levels (the weights file's default_risk, default_far): the raw scan's path
// crosses the table, the hallucinated one does not (it stops short: the doorway is blocked). The point
// model that shipped before could not see this table (docs/tables.md); this case was should_fail then.
TEST_CASE("the shipped model: the hallucinated path does not cross the table") {
  const std::string weights = std::string(HALLUCINATE_SOURCE_DIR) + "/weights/default.safetensors";
  if (!std::ifstream(weights).good()) {
    MESSAGE("skipped: " << weights << " is not there yet (random golden weights cannot see a table)");
    return;
  }
  std::string error;
  auto model = cli::load_model(weights, {}, error);
  REQUIRE_MESSAGE(model, error);
  Figure fig;
  REQUIRE_MESSAGE(make_figure(scene_name, *model, demo_seed, fig, error), error);
  CHECK(crosses(fig.scene, fig.from_raw.path, sim::Family::table));
  CHECK_FALSE(crosses(fig.scene, fig.from_hallucinated.path, sim::Family::table));
  for (const Vec2& p : fig.from_hallucinated.path.points) CHECK_FALSE(sim::occupied(fig.scene, p));
}
