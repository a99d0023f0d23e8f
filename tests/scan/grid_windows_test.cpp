// Resampling onto the model's 0.5 deg grid (minimum of each window, never farther when upsampling)
// and the window plans over sectors and rings.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <hallucinate/scan/scan.hpp>

#include "../support/lasers.hpp"

using namespace hallucinate;
using namespace hallucinate::scan;

namespace {
using H = Hallucinator<DefaultSpec, 2048, 3>;
using Net = Network<DefaultSpec>;

using test::laser;

std::vector<float> random_ranges(int count, unsigned seed) { return test::random_ranges(count, seed, 0.2f, 25.0f); }

// Runs the front end on an unloaded network (it outputs zeros): only the grid input matters here.
struct Rig {
  std::unique_ptr<Net> net = std::make_unique<Net>();
  std::unique_ptr<H> h = std::make_unique<H>(*net);
  std::unique_ptr<H::Workspace> ws = std::make_unique<H::Workspace>();
};
}  // namespace

TEST_CASE("a 0.5 deg laser maps one to one onto the grid") {
  Rig rig;
  const ScanGeometry g = laser(541, 0.5, -135.0);
  REQUIRE(rig.h->configure(g).ok());
  CHECK(rig.h->grid().beams == 541);
  const std::vector<float> in = random_ranges(541, 1);
  std::vector<float> out(in.size());
  rig.h->process(in.data(), out.data(), *rig.ws);
  for (int k = 0; k < 541; ++k) CHECK(rig.ws->network_input()[k] == doctest::Approx(in[std::size_t(k)] / 30.0f));
}

TEST_CASE("downsampling 0.25 deg -> 0.5 deg takes the minimum of the beams each grid beam overlaps") {
  Rig rig;
  const ScanGeometry g = laser(1081, 0.25, -135.0);  // a 270 deg laser at 0.25 deg
  REQUIRE(rig.h->configure(g).ok());
  REQUIRE(rig.h->grid().beams == 541);
  const std::vector<float> in = random_ranges(1081, 2);
  std::vector<float> out(in.size());
  rig.h->process(in.data(), out.data(), *rig.ws);
  for (int j = 0; j < 541; ++j) {
    // grid beam j sits on input beam 2j; the half-width cells of 2j - 1 and 2j + 1 reach into it
    float want = in[std::size_t(2 * j)];
    if (j > 0) want = std::min(want, in[std::size_t(2 * j - 1)]);
    if (j < 540) want = std::min(want, in[std::size_t(2 * j + 1)]);
    CHECK(rig.ws->network_input()[j] * 30.0f == doctest::Approx(want));
  }
}

TEST_CASE("upsampling 1 deg -> 0.5 deg never gives a range farther than the neighbouring beams") {
  Rig rig;
  const ScanGeometry g = laser(181, 1.0, -90.0);
  REQUIRE(rig.h->configure(g).ok());
  REQUIRE(rig.h->grid().beams == 361);
  const std::vector<float> in = random_ranges(181, 3);
  std::vector<float> out(in.size());
  rig.h->process(in.data(), out.data(), *rig.ws);
  for (int j = 0; j < 361; ++j) {
    const float got = rig.ws->network_input()[j] * 30.0f;
    if (j % 2 == 0) {
      CHECK(got == doctest::Approx(in[std::size_t(j / 2)]));  // on a beam: that beam
    } else {
      const float a = in[std::size_t(j / 2)], b = in[std::size_t(j / 2 + 1)];
      CHECK(got == doctest::Approx(std::min(a, b)));  // between two: the nearer one
    }
  }
}

TEST_CASE("a clockwise laser (negative increment) lands on the same grid as its mirror") {
  Rig cw, ccw;
  ScanGeometry g = laser(541, 0.5, -135.0);
  ScanGeometry m = g;
  m.angle_min = g.angle_max;
  m.angle_max = g.angle_min;
  m.angle_increment = -g.angle_increment;
  REQUIRE(ccw.h->configure(g).ok());
  REQUIRE(cw.h->configure(m).ok());
  const std::vector<float> in = random_ranges(541, 4);
  std::vector<float> reversed(in.rbegin(), in.rend()), out(in.size());
  ccw.h->process(in.data(), out.data(), *ccw.ws);
  cw.h->process(reversed.data(), out.data(), *cw.ws);
  for (int j = 0; j < 541; ++j) CHECK(cw.ws->network_input()[j] == ccw.ws->network_input()[j]);
}

TEST_CASE("sector windows: first at 0, last ends at the last beam, gaps no larger than the stride") {
  WindowPlan<float, 126, 2048> plan;
  for (int beams : {126, 127, 200, 359, 541}) {
    for (int overlap : {0, 10, 63, 100, 125}) {
      REQUIRE(plan.plan(beams, false, overlap).ok());
      CHECK(plan.start[0] == 0);
      CHECK(plan.start[std::size_t(plan.count - 1)] + 126 == beams);
      for (int w = 1; w < plan.count; ++w) {
        const int gap = plan.start[std::size_t(w)] - plan.start[std::size_t(w - 1)];
        CHECK(gap > 0);
        CHECK(gap <= 126 - overlap);  // at least the requested overlap
      }
    }
  }
}

TEST_CASE("ring windows wrap: the last window continues into the first") {
  WindowPlan<float, 126, 2048> plan;
  for (int overlap : {0, 30, 63, 120}) {
    REQUIRE(plan.plan(720, true, overlap).ok());
    std::vector<int> covered(720, 0);
    for (int w = 0; w < plan.count; ++w)
      for (int t = 0; t < 126; ++t) ++covered[std::size_t(plan.beam(w, t))];
    CHECK(*std::min_element(covered.begin(), covered.end()) >= 1);
    for (int w = 0; w < plan.count; ++w) {
      const int next = w + 1 < plan.count ? plan.start[std::size_t(w + 1)] : plan.start[0] + 720;
      CHECK(next - plan.start[std::size_t(w)] <= 126 - overlap);
    }
    CHECK(plan.beam(plan.count - 1, 125) < plan.start[std::size_t(plan.count - 1)]);  // wrapped past 719
  }
}

TEST_CASE("aligned plans start windows on the 16-beam lattice and still keep the overlap") {
  WindowPlan<float, 126, 2048> plan;
  for (int overlap : {0, 31, 63, 94, 110}) {
    REQUIRE(plan.plan(720, true, overlap, 16).ok());
    CHECK(plan.aligned);
    for (int w = 0; w < plan.count; ++w) {
      CHECK(plan.start[std::size_t(w)] % 16 == 0);
      const int next = w + 1 < plan.count ? plan.start[std::size_t(w + 1)] : plan.start[0] + 720;
      CHECK(next - plan.start[std::size_t(w)] <= 126 - overlap);
    }
    REQUIRE(plan.plan(541, false, overlap, 16).ok());
    for (int w = 0; w + 1 < plan.count; ++w) CHECK(plan.start[std::size_t(w)] % 16 == 0);
    CHECK(plan.start[std::size_t(plan.count - 1)] == 541 - 126);
    for (int w = 1; w < plan.count; ++w) CHECK(plan.start[std::size_t(w)] - plan.start[std::size_t(w - 1)] <= 126 - overlap);
  }
  REQUIRE(plan.plan(720, true, 115, 16).ok());  // a stride of 11 beams is finer than the lattice
  CHECK(!plan.aligned);
  REQUIRE(plan.plan(718, true, 63, 16).ok());  // 718 beams are no whole number of lattice steps
  CHECK(!plan.aligned);
}

TEST_CASE("blending: window borders weigh almost nothing, and windows that all say f(j) blend to f(j)") {
  WindowPlan<double, 126, 2048> plan;
  REQUIRE(plan.plan(720, true, 63).ok());
  CHECK(plan.weight[0] < 0.01);
  CHECK(plan.weight[125] < 0.01);
  CHECK(plan.weight[62] > 0.999);  // the two ramps of a half-window overlap meet in the middle
  WindowPlan<double, 126, 2048> narrow;
  REQUIRE(narrow.plan(720, true, 32).ok());
  CHECK(narrow.weight[32] == 1.0);  // past the ramp: full weight
  CHECK(narrow.weight[31] < 1.0);
  std::vector<double> acc(720, 0.0);
  for (int w = 0; w < plan.count; ++w)
    for (int t = 0; t < 126; ++t) acc[std::size_t(plan.beam(w, t))] += plan.weight[std::size_t(t)] * std::sin(0.1 * plan.beam(w, t));
  for (int j = 0; j < 720; ++j) CHECK(acc[std::size_t(j)] * plan.inverse_weight_sum[std::size_t(j)] == doctest::Approx(std::sin(0.1 * j)));
}

TEST_CASE("plans that cannot work are one-line errors") {
  WindowPlan<float, 126, 2048> plan;
  CHECK(!plan.plan(125, false, 63).ok());
  CHECK(std::string(plan.plan(125, false, 63).message()).find("fewer than one window of 126") != std::string::npos);
  CHECK(!plan.plan(541, false, 126).ok());
  CHECK(!plan.plan(541, false, -1).ok());
  CHECK(!plan.plan(4096, true, 63).ok());
}
