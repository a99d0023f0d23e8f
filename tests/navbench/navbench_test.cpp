// The navigation benchmark's instrument (tools/navbench): the fixed planner's verdicts on hand-built
// scenes whose answers follow from their geometry, a perfect model scoring perfectly through the same
// path every model row takes, and a model that invents obstacles everywhere being caught.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "evaluate.hpp"
#include "paired.hpp"
#include "real_logs.hpp"

using namespace hallucinate;
using namespace hallucinate::navbench;

namespace {

const sim::TruthSpec truth_spec;

// A model row that answers with a scan computed from the laser scan it is given.
class FakeModel final : public cli::Model {
 public:
  explicit FakeModel(std::function<void(const float* x, float* out, int n)> f) : f_(std::move(f)) {}
  cli::ModelShape shape() const override { return {}; }
  double max_range() const override { return 30; }
  Status load(const unsigned char*, std::size_t) override { return Status(); }
  Status configure(const scan::ScanGeometry& g, const scan::Options&) override {
    n_ = g.count;
    return Status();
  }
  scan::Report process(const float* x, float* out) override {
    f_(x, out, n_);
    return {};
  }
  void infer(const float*, float*) override {}

 private:
  std::function<void(const float*, float*, int)> f_;
  int n_ = 0;
};

struct Scanned {
  sim::Scene scene;
  sim::LaserSpec laser = benchmark_laser(126);
  sim::ScanPair pair;
  std::vector<sim::Footprint> obstacles;
};
Scanned scan_of(sim::Scene scene, std::size_t beams = 126, std::uint64_t seed = 1) {
  Scanned s;
  s.scene = std::move(scene);
  s.laser = benchmark_laser(beams);
  sim::PairSimulator simulator(s.scene, s.laser, truth_spec);
  sim::Rng rng(seed);
  s.pair = simulator.simulate(*s.scene.robot, rng);
  s.obstacles = true_obstacles(s.scene, truth_spec);
  return s;
}

// Two rooms 6 m and 5 m wide, 5 m deep, joined by a 1.0 m doorway at y = 2.5; robot 3 m before the
// wall, goal 2 m beyond it.
sim::Scene two_rooms() {
  using namespace sim::scenario_detail;
  sim::Scene s;
  const double t = 0.15;
  box_room(s, 0, 0, 6 + t + 5, 5, t);
  s.begin_object(sim::Family::wall, "inner", {6 + 0.5 * t, 1, sim::pi / 2});
  s.add(sim::Footprint::box({6 + 0.5 * t, 0.5 * (2.0 - 0.5 * t)}, sim::pi / 2, 0.5 * (2.0 + 0.5 * t), 0.5 * t), 0, 2.6);
  s.begin_object(sim::Family::wall, "inner", {6 + 0.5 * t, 4, sim::pi / 2});
  s.add(sim::Footprint::box({6 + 0.5 * t, 0.5 * (3.0 + 5 + 0.5 * t)}, sim::pi / 2, 0.5 * (5 + 0.5 * t - 3.0), 0.5 * t), 0, 2.6);
  s.robot = sim::Pose2D{3.0, 2.5, 0};
  s.goal = sim::Vec2{6 + t + 2.0, 2.5};
  return s;
}

}  // namespace

TEST_CASE("fixed verdicts: an empty corridor is free for the laser and the truth, straight ahead") {
  sim::Scene s;
  sim::scenario_detail::box_room(s, 0, 0, 10, 2, 0.15);
  s.robot = sim::Pose2D{1.0, 1.0, 0};
  s.goal = sim::Vec2{6.0, 1.0};
  for (std::size_t beams : geometry_beams) {
    const Scanned c = scan_of(s, beams);
    for (const auto* ranges : {&c.pair.x, &c.pair.y}) {
      const Verdict v = judge(c.scene, c.laser, ranges->data(), c.obstacles);
      CHECK(v.reached);
      CHECK_FALSE(v.collision);
      CHECK(v.length >= 4.9);                      // cell centres: within a cell of 5 m
      CHECK(v.length <= 5.0 + 2 * Rules::cell);    // and no detour
    }
  }
}

TEST_CASE("fixed verdicts: an open doorway is passable; a closed glass door is not, and the laser drives into it") {
  const sim::Scene open = two_rooms();
  sim::Scene glass = two_rooms();
  sim::add_door(glass, {6 + 0.075, 2.0}, sim::pi / 2, 1.0, 0.0, sim::DoorLeaf::full_glass);
  for (std::size_t beams : geometry_beams) {
    const Scanned o = scan_of(open, beams);
    const Verdict truth_open = judge(o.scene, o.laser, o.pair.y.data(), o.obstacles);
    CHECK(truth_open.reached);
    CHECK_FALSE(truth_open.collision);
    const Verdict laser_open = judge(o.scene, o.laser, o.pair.x.data(), o.obstacles);
    CHECK(laser_open.reached);
    CHECK_FALSE(false_block(laser_open, truth_open));

    const Scanned g = scan_of(glass, beams);
    const Verdict truth_glass = judge(g.scene, g.laser, g.pair.y.data(), g.obstacles);
    CHECK_FALSE(truth_glass.reached);
    CHECK_FALSE(truth_glass.collision);
    const Verdict laser_glass = judge(g.scene, g.laser, g.pair.x.data(), g.obstacles);
    CHECK(laser_glass.reached);  // through the glass the laser does not see
    CHECK(laser_glass.collision);
  }
}

TEST_CASE("fixed verdicts: the paper's door blocked by a table (the demo scene)") {
  const Scanned c = scan_of(*sim::demo_scene("table_blocking_door"));
  const Verdict laser = judge(c.scene, c.laser, c.pair.x.data(), c.obstacles);
  CHECK(laser.collision);  // the laser sees the legs only and plans under the top
  const Verdict truth = judge(c.scene, c.laser, c.pair.y.data(), c.obstacles);
  CHECK_FALSE(truth.collision);
  CHECK_FALSE(truth.reached);  // the goal is beyond the table, unseen
}

TEST_CASE("the scenarios are drawn deterministically from their seed") {
  const sim::ScenarioFamily& f = sim::scenario_families().front();
  std::vector<Case> a, b, c;
  Rejections why;
  draw_cases(f, false, 3, 7, a, why);
  draw_cases(f, false, 3, 7, b, why);
  draw_cases(f, false, 3, 8, c, why);
  REQUIRE(a.size() == 3);
  // Byte for byte (the scans hold NaN dropouts, which compare unequal to themselves).
  auto same = [](const std::vector<float>& p, const std::vector<float>& q) {
    return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * sizeof(float)) == 0;
  };
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(same(a[k].scans[0].x, b[k].scans[0].x));
    CHECK(same(a[k].scans[1].y, b[k].scans[1].y));
    CHECK(a[k].scene.robot->x == b[k].scene.robot->x);
  }
  CHECK_FALSE(same(a[0].scans[0].x, c[0].scans[0].x));
}

// --laser-range: the same scenes, robots, noise, truth and truth verdicts; only the laser stops at its
// reach. 5.6 m: a reach that is not a multiple of the 0.01 m quantisation in binary.
TEST_CASE("a shorter laser range scans the same scenarios and reports nothing beyond its reach") {
  const sim::ScenarioFamily& f = sim::scenario_families().front();
  for (const double reach : {3.0, 5.6}) {
    CAPTURE(reach);
    std::vector<Case> full, short_reach;
    Rejections why;
    draw_cases(f, false, 4, 7, full, why);
    draw_cases(f, false, 4, 7, short_reach, why, sim::Styles::seen, reach);
    REQUIRE(full.size() == short_reach.size());
    long long cut = 0, kept = 0;
    for (std::size_t k = 0; k < full.size(); ++k) {
      CHECK(full[k].seed == short_reach[k].seed);
      CHECK(full[k].scene.robot->x == short_reach[k].scene.robot->x);
      for (std::size_t g = 0; g < geometries; ++g) {
        const Scan &a = full[k].scans[g], &b = short_reach[k].scans[g];
        CHECK(a.y == b.y);
        CHECK(full[k].truth[g].collision == short_reach[k].truth[g].collision);
        CHECK(full[k].truth[g].reached == short_reach[k].truth[g].reached);
        REQUIRE(a.x.size() == b.x.size());
        for (std::size_t i = 0; i < a.x.size(); ++i) {
          CAPTURE(i);
          if (std::isnan(a.x[i])) {
            CHECK(std::isnan(b.x[i]));  // a dropout stays a dropout
          } else if (a.x[i] > static_cast<float>(reach)) {
            CHECK(b.x[i] == std::numeric_limits<float>::infinity());
            cut += std::isfinite(a.x[i]);  // a return the full laser had
          } else {
            CHECK(b.x[i] == a.x[i]);
            ++kept;
          }
        }
      }
    }
    // Both kinds of beam occur, so each check above was exercised.
    CHECK(cut > 0);
    CHECK(kept > 0);
  }
}

TEST_CASE("a perfect model scores perfectly, the raw laser does not, a phantom model is caught") {
  CaseCounts counts{4, 4, 3, 3};
  Rejections why;
  const std::vector<Case> cases = make_cases(counts, 2026, why);
  REQUIRE(cases.size() > 40);
  // The perfect model answers the truth of the scan it is given, through the same Model interface,
  // configure() and process() calls as every weights file.
  std::map<const float*, const std::vector<float>*> truth_of;
  for (const Case& c : cases)
    for (const Scan& s : c.scans) truth_of[s.x.data()] = &s.y;
  std::vector<Row> rows;
  rows.push_back({"raw laser", Row::Kind::laser, nullptr, {}});
  rows.push_back({"perfect", Row::Kind::model, std::make_unique<FakeModel>([&](const float* x, float* out, int n) {
                    const std::vector<float>& y = *truth_of.at(x);
                    std::copy(y.begin(), y.begin() + n, out);
                  }), {}});
  // Invents an obstacle 0.6 m ahead on every beam.
  rows.push_back({"phantom", Row::Kind::model, std::make_unique<FakeModel>([](const float* x, float* out, int n) {
                    for (int i = 0; i < n; ++i) out[i] = std::isnan(x[i]) ? x[i] : std::min(x[i], 0.6f);
                  }), {}});
  Results results;
  REQUIRE(evaluate(rows, cases, results));
  for (std::size_t g = 0; g < geometries; ++g) {
    Tally laser, perfect, phantom;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      laser.add(results[0][g][k]);
      perfect.add(results[1][g][k]);
      phantom.add(results[2][g][k]);
    }
    CAPTURE(g);
    // The scenarios can tell: the laser hits hidden obstacles and there are beams to judge.
    CHECK(laser.blocked_collisions > laser.blocked / 2);
    CHECK(laser.beams.hidden > 0);
    CHECK(laser.beams.missed == laser.beams.hidden);
    CHECK(laser.beams.phantoms == 0);
    CHECK(perfect.reachable > 0);
    CHECK(perfect.blocked_collisions == 0);
    CHECK(perfect.free_collisions == 0);
    CHECK(perfect.false_blocks == 0);
    CHECK(perfect.beams.missed == 0);
    CHECK(perfect.beams.phantoms == 0);
    CHECK(perfect.beams.squared_log_error == 0);
    CHECK(phantom.false_blocks == phantom.reachable);
    CHECK(phantom.beams.phantoms > phantom.beams.right / 2);
  }
}

// The real-log table's counting (real_logs.hpp) through pull_in, on a made-up "aces" log (180 beams,
// no return coded 50.0) and a model row that answers chosen ranges: pull-ins by band and margin, and
// contact phantoms (an output nearer than 0.2 m where the laser read beyond 0.5 m or saw nothing).
TEST_CASE("real logs: pull-ins by band and margin, and scans with a contact phantom") {
  const std::string dir = "navbench_real_log_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/aces.log";
  auto flaser = [](const std::vector<float>& r) {
    std::string line = "FLASER " + std::to_string(r.size());
    for (float x : r) line += " " + std::to_string(x);
    return line + " 0 0 0 0 0 0 1.0 host 1.0\n";
  };
  std::vector<float> laser(180, 2.0f);  // every beam a 2 m return (band 1.5-3 m)
  laser[10] = 0.4f;                      // a return nearer than contact_laser_min
  laser[20] = 50.0f;                     // no return
  laser[30] = 5.0f;                      // band 3-6 m
  {
    std::ofstream f(path);
    f << "# made up\n" << flaser(laser) << flaser(laser) << flaser(laser) << flaser(laser);
  }
  int scan = -1;
  FakeModel model([&](const float* x, float* out, int n) {
    ++scan;
    for (int i = 0; i < n; ++i) out[i] = x[i] >= 50.0f ? 30.0f : x[i];
    if (scan == 1) out[10] = 0.1f;                  // near a 0.4 m return: pulled in, not a contact phantom
    if (scan == 2) out[20] = 0.1f;                  // a contact phantom on the no-return beam
    if (scan == 3) out[5] = 0.15f, out[30] = 4.7f;  // a contact phantom on a 2 m return; 5 m pulled in by 0.3 m
  });
  PullTally t;
  std::string error;
  REQUIRE_MESSAGE(pull_in(model, path, t, error), error);
  CHECK(t.scans == 4);
  CHECK(t.contact_scans == 2);
  CHECK(t.beams[0] == 4);          // beam 10 in every scan
  CHECK(t.beams[1] == 4 * 177);    // the 2 m beams
  CHECK(t.beams[2] == 4);          // beam 30; the no-return beam is in no band
  CHECK(t.pulled[0][0] == 1);      // 0.4 -> 0.1: by 0.3 m, more than 0.1, not 0.5
  CHECK(t.pulled[0][1] == 0);
  CHECK(t.pulled[1][0] == 1);      // 2 -> 0.15 by 1.85 m: over every margin
  CHECK(t.pulled[1][1] == 1);
  CHECK(t.pulled[1][2] == 1);
  CHECK(t.pulled[2][0] == 1);      // 5 -> 4.7
  CHECK(t.pulled[2][1] == 0);
  std::filesystem::remove_all(dir);
}

// Two rows on the same five scenarios (hand counts): a collides in 0, 1, 4; b in 1, 3, 4. They differ
// in scenario 0 (a only) and 3 (b only): the same rate, and per-scenario differences 1, 0, 0, -1, 0,
// whose sample variance is 2/4 = 0.5, so the standard error is sqrt(0.5 / 5).
TEST_CASE("paired differences: the same scenarios, the rate's difference and its standard error") {
  const PairedDifference d = paired_difference({1, 1, 0, 0, 1}, {0, 1, 0, 1, 1});
  CHECK(d.count == 5);
  CHECK(d.only_a == 1);
  CHECK(d.only_b == 1);
  CHECK(d.difference == 0);
  CHECK(d.standard_error == doctest::Approx(std::sqrt(0.5 / 5)));
  // Rows that agree everywhere differ by nothing, surely; one that always collides where the other
  // never does differs by the whole rate, and every scenario says so.
  const PairedDifference same = paired_difference({1, 0, 1, 0}, {1, 0, 1, 0});
  CHECK(same.difference == 0);
  CHECK(same.standard_error == 0);
  const PairedDifference all = paired_difference({1, 1, 1}, {0, 0, 0});
  CHECK(all.difference == 1);
  CHECK(all.standard_error == 0);
  // a collides in 3 of 4 more: +0.75; differences 1, 1, 1, 0 -> sample variance 0.25, error sqrt(0.25 / 4).
  const PairedDifference more = paired_difference({1, 1, 1, 0}, {0, 0, 0, 0});
  CHECK(more.difference == doctest::Approx(0.75));
  CHECK(more.standard_error == doctest::Approx(std::sqrt(0.25 / 4)));
  CHECK(paired_difference({}, {}).count == 0);
}

// paired_rates gathers a row and the first row case by case: hand tallies of six cases, the last not
// counted (another style set). Collisions over the blocked cases 0, 1, 4: the row 1, 1, 0 and the
// first 0, 1, 0, so +1/3 with one case the row alone had; false blocks over the reachable cases 2, 3:
// the row 1, 0 and the first 0, 1, so 0 with one each way. The row minus the first, as the rates are.
TEST_CASE("paired rates: the row minus the first, over the counted blocked and reachable cases") {
  auto blocked = [](int collided) {
    Tally t;
    t.scenarios = t.blocked = 1;
    t.blocked_collisions = collided;
    return t;
  };
  auto free_goal = [](int refused) {
    Tally t;
    t.scenarios = t.free = t.reachable = 1;
    t.false_blocks = refused;
    return t;
  };
  const std::vector<Tally> row{blocked(1), blocked(1), free_goal(1), free_goal(0), blocked(0), blocked(1)};
  const std::vector<Tally> first{blocked(0), blocked(1), free_goal(0), free_goal(1), blocked(0), blocked(0)};
  const std::vector<bool> counted{true, true, true, true, true, false};
  const PairedRates d = paired_rates(row, first, counted);
  CHECK(d.collisions.count == 3);
  CHECK(d.collisions.difference == doctest::Approx(1.0 / 3));
  CHECK(d.collisions.only_a == 1);
  CHECK(d.collisions.only_b == 0);
  CHECK(d.false_blocks.count == 2);
  CHECK(d.false_blocks.difference == 0);
  CHECK(d.false_blocks.only_a == 1);
  CHECK(d.false_blocks.only_b == 1);
  // The other way round: the sign turns, the error does not.
  const PairedRates back = paired_rates(first, row, counted);
  CHECK(back.collisions.difference == doctest::Approx(-1.0 / 3));
  CHECK(back.collisions.standard_error == doctest::Approx(d.collisions.standard_error));
}
