// The scan front end with a distributional head (head.hpp): the risk level a chooses which range is
// fused, spread and P(within) come out per input beam, and bad settings are one-line set-up errors.
// The weights are random (fixed seed), written through NetworkWriter: these tests check the
// pipeline's arithmetic against the network's own belief, not what a trained model says.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <hallucinate/network.hpp>
#include <hallucinate/scan/scan.hpp>

#include "../support/counting_new.hpp"
#include "../support/lasers.hpp"

using namespace hallucinate;
using namespace hallucinate::scan;

namespace {

// Random folded weights, scaled by the fan-in, so that every layer stays in a useful range and the
// beliefs differ from beam to beam (a mixture's weights are not all one half).
template <class S>
std::unique_ptr<Network<S>> random_network(unsigned seed) {
  auto net = std::make_unique<Network<S>>();
  std::mt19937 rng(seed);
  for_each_layer<S>([&](auto li) {
    constexpr int l = decltype(li)::value;
    auto& layer = NetworkWriter::layer<l>(*net);
    using L = std::decay_t<decltype(layer)>;
    std::normal_distribution<float> w(0.0f, 1.0f / std::sqrt(float(L::in_channels * L::kernel)));
    std::uniform_real_distribution<float> b(-0.1f, 0.3f);
    for (float& v : layer.weight) v = w(rng);
    for (float& v : layer.bias) v = b(rng);
  });
  NetworkWriter::set_max_range(*net, 30.0f);
  NetworkWriter::set_loaded(*net, true);
  return net;
}

// Exactly one window at the training resolution, and a SICK S300.
ScanGeometry window_laser() { return test::laser(126, 0.5, -31.25); }
ScanGeometry s300() { return test::laser(541, 0.5, -135.0); }

std::vector<float> scan_of(int n, unsigned seed) { return test::random_ranges(n, seed, 0.3f, 12.0f); }

template <class S>
struct Rig {
  using H = Hallucinator<S, 2048, 1>;
  std::unique_ptr<Network<S>> net = random_network<S>(11);
  std::unique_ptr<H> h = std::make_unique<H>(*net);
  std::unique_ptr<typename H::Workspace> ws = std::make_unique<typename H::Workspace>();
};

}  // namespace

TEST_CASE_TEMPLATE("one window: the fused range is the network's r_a, the spread its belief's", S, LaplaceSpec,
                   MixtureSpec) {
  Rig<S> rig;
  const std::vector<float> in = scan_of(126, 3);
  using Net = Network<S>;
  auto ws = std::make_unique<typename Net::Workspace>();
  auto belief = std::make_unique<typename Net::Belief>();
  rig.net->hallucinate_belief(in.data(), *belief, *ws);
  std::array<float, 126> sd{};
  spread(*belief, sd.data());
  for (const float a : {0.05f, 0.5f, 0.9f}) {
    CAPTURE(a);
    Options o;
    o.fusion = Fusion::raw;
    o.risk = a;
    REQUIRE(rig.h->configure(window_laser(), o).ok());
    REQUIRE(rig.h->windows().count == 1);
    std::vector<float> out(126);
    rig.h->process(in.data(), out.data(), *rig.ws);
    std::array<float, 126> direct{};
    rig.net->hallucinate_at_risk(in.data(), a, direct.data(), *ws);
    int differ = 0;
    for (int k = 0; k < 126; ++k) {
      CHECK(out[std::size_t(k)] == doctest::Approx(direct[std::size_t(k)]).epsilon(1e-5));
      CHECK(rig.ws->spread()[k] == doctest::Approx(sd[std::size_t(k)]).epsilon(1e-5));
      differ += std::fabs(direct[std::size_t(k)] - belief->location[0][std::size_t(k)]) > 1e-3f;
    }
    if (a != 0.5f || S::head::components > 1) CHECK(differ > 0);  // r_a is not just a location
  }
}

TEST_CASE_TEMPLATE("a lower risk level never gives a farther range; fused never exceeds the laser", S, LaplaceSpec,
                   MixtureSpec) {
  Rig<S> rig;
  const std::vector<float> in = scan_of(541, 5);
  std::vector<std::vector<float>> raw, fused;
  for (const float a : {0.01f, 0.05f, 0.1f, 0.5f, 0.9f}) {
    for (const Fusion f : {Fusion::raw, Fusion::conservative}) {
      Options o;
      o.fusion = f;
      o.risk = a;
      REQUIRE(rig.h->configure(s300(), o).ok());
      std::vector<float> out(541);
      rig.h->process(in.data(), out.data(), *rig.ws);
      (f == Fusion::raw ? raw : fused).push_back(out);
    }
  }
  int strictly = 0;
  for (std::size_t i = 1; i < raw.size(); ++i)
    for (std::size_t k = 0; k < 541; ++k) {
      CHECK(raw[i - 1][k] <= raw[i][k]);
      strictly += raw[i - 1][k] < raw[i][k];
    }
  CHECK(strictly > 541);  // the levels really differ
  for (const auto& out : fused)
    for (std::size_t k = 0; k < 541; ++k) CHECK(out[k] <= in[k]);
}

TEST_CASE_TEMPLATE("P(obstacle within d) is a probability that grows with d; spread is >= 0", S, LaplaceSpec,
                   MixtureSpec) {
  Rig<S> rig;
  const std::vector<float> in = scan_of(541, 9);
  std::vector<float> before(541, 0.0f), out(541);
  for (const float d : {0.5f, 1.0f, 2.0f, 5.0f, 25.0f}) {
    Options o;
    o.within_distance = d;
    REQUIRE(rig.h->configure(s300(), o).ok());
    rig.h->process(in.data(), out.data(), *rig.ws);
    for (int k = 0; k < 541; ++k) {
      const float p = rig.ws->probability_within()[k];
      CHECK(p >= 0.0f);
      CHECK(p <= 1.0f);
      CHECK(p >= before[std::size_t(k)]);
      before[std::size_t(k)] = p;
      CHECK(rig.ws->spread()[k] >= 0.0f);
    }
  }
  CHECK(*std::max_element(before.begin(), before.end()) > 0.5f);
}

// A second level beyond a distance: each beam is r_risk where that lies nearer than far_from, else
// r_far_risk, both the network's own quantiles at those levels (one window, so no blending).
TEST_CASE_TEMPLATE("far_risk: r_risk within far_from metres, r_far_risk where r_risk reaches it", S, LaplaceSpec,
                   MixtureSpec) {
  Rig<S> rig;
  const std::vector<float> in = scan_of(126, 17);
  using Net = Network<S>;
  auto ws = std::make_unique<typename Net::Workspace>();
  std::array<float, 126> near{}, far{};
  const float a = 0.2f, a_far = 0.6f;
  rig.net->hallucinate_at_risk(in.data(), a, near.data(), *ws);
  rig.net->hallucinate_at_risk(in.data(), a_far, far.data(), *ws);
  std::vector<float> sorted(near.begin(), near.end());
  std::sort(sorted.begin(), sorted.end());
  // far_from in the widest gap between the middle beams' r_risk: no beam lies at it, about half on each side.
  std::size_t split = 40;
  for (std::size_t i = 40; i < 86; ++i)
    if (sorted[i + 1] - sorted[i] > sorted[split + 1] - sorted[split]) split = i;
  const float from = 0.5f * (sorted[split] + sorted[split + 1]);
  REQUIRE(sorted[split + 1] - sorted[split] > 1e-4f * from);
  Options o;
  o.fusion = Fusion::raw;
  o.risk = a;
  o.far_risk = a_far;
  o.far_from = from;
  REQUIRE(rig.h->configure(window_laser(), o).ok());
  REQUIRE(rig.h->windows().count == 1);
  std::vector<float> out(126);
  rig.h->process(in.data(), out.data(), *rig.ws);
  int near_beams = 0, moved = 0;
  for (std::size_t k = 0; k < 126; ++k) {
    CAPTURE(k);
    if (near[k] < from) {
      ++near_beams;
      CHECK(out[k] == doctest::Approx(near[k]).epsilon(1e-5));
    } else {
      CHECK(out[k] == doctest::Approx(far[k]).epsilon(1e-5));
      moved += far[k] > near[k] * (1.0f + 1e-3f);
    }
  }
  CHECK(near_beams == int(split) + 1);
  CHECK(moved > 30);  // the far level really is farther on those beams
  // Without far_risk, the same settings give r_risk everywhere.
  o.far_risk = o.far_from = 0.0f;
  REQUIRE(rig.h->configure(window_laser(), o).ok());
  rig.h->process(in.data(), out.data(), *rig.ws);
  for (std::size_t k = 0; k < 126; ++k) CHECK(out[k] == doctest::Approx(near[k]).epsilon(1e-5));
}

// Over many windows (an S300) the choice is made after blending: every beam whose blended r_risk lies
// nearer than far_from is exactly the one-level output, every other one the far level's.
TEST_CASE_TEMPLATE("far_risk over blended windows: beams nearer than far_from are r_risk's, the rest r_far's", S,
                   LaplaceSpec, MixtureSpec) {
  Rig<S> rig;
  const std::vector<float> in = scan_of(541, 23);
  auto run = [&](float a, float a_far, float from) {
    Options o;
    o.fusion = Fusion::raw;
    o.risk = a;
    o.far_risk = a_far;
    o.far_from = from;
    REQUIRE(rig.h->configure(s300(), o).ok());
    REQUIRE(rig.h->windows().count > 1);
    std::vector<float> out(541);
    rig.h->process(in.data(), out.data(), *rig.ws);
    return out;
  };
  const std::vector<float> near = run(0.2f, 0.0f, 0.0f), far = run(0.6f, 0.0f, 0.0f);
  std::vector<float> sorted = near;
  std::sort(sorted.begin(), sorted.end());
  const float from = 0.5f * (sorted[270] + sorted[271]);
  const std::vector<float> both = run(0.2f, 0.6f, from);
  int near_beams = 0, moved = 0;
  for (std::size_t k = 0; k < 541; ++k) {
    CAPTURE(k);
    if (near[k] < from) {
      ++near_beams;
      CHECK(both[k] == near[k]);
    } else {
      CHECK(both[k] == far[k]);
      moved += far[k] > near[k];
    }
  }
  CHECK(near_beams >= 200);
  CHECK(moved > 100);
}

TEST_CASE("far_risk settings are checked at set-up: below risk, over 0.999, NaN, no distance, a point head") {
  Rig<MixtureSpec> rig;
  struct Bad {
    float risk, far_risk, far_from;
    const char* starts;  // the message's first word: which rule fired
  };
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (const Bad b : {Bad{0.3f, 0.2f, 3.0f, "far_risk"}, Bad{0.2f, 1.0f, 3.0f, "far_risk"},
                      Bad{0.2f, nan, 3.0f, "far_risk"}, Bad{0.2f, 0.5f, 0.0f, "far_from"},
                      Bad{0.2f, 0.5f, -1.0f, "far_from"}, Bad{0.2f, 0.5f, inf, "far_from"},
                      Bad{0.2f, 0.5f, nan, "far_from"}, Bad{0.2f, 0.0f, 3.0f, "far_from 3 m given without"}}) {
    CAPTURE(b.risk);
    CAPTURE(b.far_risk);
    CAPTURE(b.far_from);
    Options o;
    o.risk = b.risk;
    o.far_risk = b.far_risk;
    o.far_from = b.far_from;
    const Status s = rig.h->configure(s300(), o);
    CHECK_FALSE(s.ok());
    CHECK(std::string(s.message()).rfind(b.starts, 0) == 0);
  }
  Options ok;
  ok.risk = ok.far_risk = 0.3f;  // equal levels are allowed: the same range everywhere
  ok.far_from = 2.0f;
  CHECK(rig.h->configure(s300(), ok).ok());

  Rig<DefaultSpec> point;
  Options p;
  p.far_risk = 0.6f;
  p.far_from = 3.0f;
  const Status s = point.h->configure(s300(), p);
  CHECK_FALSE(s.ok());
  CHECK(std::string(s.message()).rfind("risk 0.5, far_risk 0.6", 0) == 0);
  CHECK(std::string(s.message()).find("distributional head") != std::string::npos);
}

TEST_CASE("risk settings are checked at set-up: out of range, NaN, or on a point head") {
  Rig<MixtureSpec> rig;
  for (const float a : {0.0f, 1.0f, -0.5f, std::numeric_limits<float>::quiet_NaN(), 0.0005f}) {
    Options o;
    o.risk = a;
    const Status s = rig.h->configure(s300(), o);
    CHECK_FALSE(s.ok());
    CHECK(std::string(s.message()).find("risk") != std::string::npos);
  }
  Options o;
  o.within_distance = -1.0f;
  CHECK_FALSE(rig.h->configure(s300(), o).ok());

  Rig<DefaultSpec> point;
  Options p;
  p.risk = 0.1f;
  const Status s = point.h->configure(s300(), p);
  CHECK_FALSE(s.ok());
  CHECK(std::string(s.message()).find("distributional head") != std::string::npos);
  CHECK(point.h->configure(s300(), Options{}).ok());  // the defaults stay valid for a point head
}

TEST_CASE("process() with a mixture head allocates nothing") {
  Rig<MixtureSpec> rig;
  Options o;
  o.risk = 0.05f;
  o.far_risk = 0.4f;
  o.far_from = 3.0f;
  o.within_distance = 1.0f;
  REQUIRE(rig.h->configure(s300(), o).ok());
  const std::vector<float> in = scan_of(541, 13);
  std::vector<float> out(541);
  const long before = test::allocations.load();
  for (int i = 0; i < 3; ++i) rig.h->process(in.data(), out.data(), *rig.ws);
  CHECK(test::allocations.load() == before);
}

// Weights with a risk calibration (risk_calibration.hpp): asking for a fuses the belief's r at the
// belief level the map gives, and P(within) reads through the inverse map; calibrated_risk = false
// gives the belief's own levels.
TEST_CASE_TEMPLATE("a calibrated network: risk a fuses r at the mapped level, P(within) the inverse", S, LaplaceSpec,
                   MixtureSpec) {
  Rig<S> rig;
  const double asked[] = {0.05, 0.2, 0.5}, model[] = {0.02, 0.12, 0.43};
  RiskCalibration<float> c;
  REQUIRE(RiskCalibration<float>::from_knots(asked, model, 3, c).ok());
  // The inverse map written out: belief level -> asked level through (0, 0), the knots, (1, 1).
  auto inverse_map = [&](double p) {
    const double x[] = {0.0, model[0], model[1], model[2], 1.0}, y[] = {0.0, asked[0], asked[1], asked[2], 1.0};
    for (int j = 0; j < 4; ++j)
      if (p <= x[j + 1]) return y[j] + (p - x[j]) / (x[j + 1] - x[j]) * (y[j + 1] - y[j]);
    return 1.0;
  };
  NetworkWriter::set_risk_calibration(*rig.net, c);
  const std::vector<float> in = scan_of(126, 21);
  using Net = Network<S>;
  auto ws = std::make_unique<typename Net::Workspace>();
  auto belief = std::make_unique<typename Net::Belief>();
  rig.net->hallucinate_belief(in.data(), *belief, *ws);
  const float d = 4.0f;
  std::array<float, 126> p_model{};
  probability_within(*belief, d, p_model.data());
  for (const float a : {0.05f, 0.1f, 0.5f}) {
    CAPTURE(a);
    // The mapped level, worked out from the knots: 0.05 -> 0.02, 0.1 between the first two knots, 0.5 -> 0.43.
    const float m = a == 0.05f ? 0.02f : a == 0.5f ? 0.43f : float(0.02 + (0.1 - 0.05) / (0.2 - 0.05) * (0.12 - 0.02));
    std::array<float, 126> at_m{}, at_a{};
    quantile(*belief, m, at_m.data());
    quantile(*belief, a, at_a.data());
    for (const bool calibrated : {true, false}) {
      CAPTURE(calibrated);
      Options o;
      o.fusion = Fusion::raw;
      o.risk = a;
      o.within_distance = d;
      o.calibrated_risk = calibrated;
      REQUIRE(rig.h->configure(window_laser(), o).ok());
      std::vector<float> out(126);
      rig.h->process(in.data(), out.data(), *rig.ws);
      const auto& expected = calibrated ? at_m : at_a;
      int moved = 0;
      for (std::size_t k = 0; k < 126; ++k) {
        CHECK(out[k] == doctest::Approx(expected[k]).epsilon(1e-5));
        moved += std::fabs(at_m[k] - at_a[k]) > 1e-3f;
        const float p = p_model[k];
        const float asked_p = calibrated ? float(inverse_map(double(p))) : p;
        CHECK(rig.ws->probability_within()[int(k)] == doctest::Approx(asked_p).epsilon(1e-5));
      }
      CHECK(moved > 0);  // the calibration changes the range
    }
    // The network's own hallucinate_at_risk reads a through the same map.
    std::array<float, 126> direct{};
    rig.net->hallucinate_at_risk(in.data(), a, direct.data(), *ws);
    for (std::size_t k = 0; k < 126; ++k) CHECK(direct[k] == doctest::Approx(at_m[k]).epsilon(1e-5));
  }
}
