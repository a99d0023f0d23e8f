// The whole path on synthetic scans: set-up errors, one window = the network itself, the fusion
// invariants, special values, the 360 degree merge of three S300 and the ring's wrap-around.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/parallel.hpp>
#include <hallucinate/scan/scan.hpp>

#include "../support/files.hpp"
#include "../support/golden_network.hpp"
#include "../support/lasers.hpp"
#include "room.hpp"

using namespace hallucinate;
using namespace hallucinate::scan;

namespace {
using Net = Network<DefaultSpec>;
using H = Hallucinator<DefaultSpec, 2048, 3>;
constexpr float inf = std::numeric_limits<float>::infinity();
constexpr float not_a_number = std::numeric_limits<float>::quiet_NaN();

const Net& network() { return test::golden_network<DefaultSpec>(); }

struct Rig {
  std::unique_ptr<H> h = std::make_unique<H>(network());
  std::unique_ptr<H::Workspace> ws = std::make_unique<H::Workspace>();
};

using test::laser;

// The room seen by a laser at (x, y) with yaw, with every kind of special reading mixed in.
std::vector<float> room_scan(const ScanGeometry& g, double yaw, unsigned seed, double x = 0.3, double y = -0.2) {
  const test::Room room = test::Room::office();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, 19);
  std::vector<float> r(std::size_t(g.count));
  for (int k = 0; k < g.count; ++k) {
    const double d = room.cast(x, y, yaw + g.angle(k));
    float v = d < double(g.range_max) ? static_cast<float>(d) : inf;
    switch (pick(rng)) {
      case 0: v = not_a_number; break;
      case 1: v = -inf; break;
      case 2: v = g.range_max; break;          // a driver's no-return encoding
      case 3: v = 0.5f * g.range_min; break;   // under range_min
      default: break;
    }
    r[std::size_t(k)] = v;
  }
  return r;
}

bool same_reading(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The invariants every processed scan must keep (issue 3's "done when" list).
void check_invariants(const H& h, const H::Workspace& ws, int l, const float* in, const float* out) {
  const ScanGeometry& g = h.geometry(l);
  const float s = network().max_range();
  for (int j = 0; j < h.grid().beams; ++j) {
    const float v = ws.network_input()[j];
    REQUIRE(std::isfinite(v));  // no NaN, no inf into the network
    REQUIRE(v >= 0.0f);
    REQUIRE(v <= 1.0f);
  }
  for (int k = 0; k < g.count; ++k) {
    const float raw = ws.hallucinated(l)[k];
    REQUIRE(std::isfinite(raw));
    REQUIRE(raw >= 0.0f);
    REQUIRE(raw <= s);
    const BeamState st = ws.states(l)[k];
    if (st == BeamState::valid) {
      REQUIRE(out[k] <= in[k]);  // never farther than the laser
      REQUIRE(out[k] >= std::min(in[k], g.range_min));
    } else {
      // a flagged beam keeps its reading, or shows a hallucinated obstacle a costmap accepts
      const bool kept = same_reading(out[k], in[k]);
      const bool obstacle = std::isfinite(out[k]) && out[k] >= g.range_min && out[k] < g.range_max;
      const bool replaced = std::isfinite(out[k]) && out[k] >= g.range_min && out[k] <= g.range_max;
      if (h.options().invalid_beams == InvalidBeams::keep_input) {
        REQUIRE((kept || obstacle));
      } else {
        REQUIRE(replaced);  // InvalidBeams::finite: a range a costmap takes at face value
      }
    }
  }
}
}  // namespace

TEST_CASE("one window at the training resolution is exactly the network") {
  Rig rig;
  const ScanGeometry g = laser(126, 0.5, -31.25);
  Options o;
  o.fusion = Fusion::raw;
  REQUIRE(rig.h->configure(g, o).ok());
  CHECK(rig.h->windows().count == 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> r(0.1f, 29.0f);
  Net::Scan in{}, direct{};
  for (float& v : in) v = r(rng);
  std::vector<float> out(126);
  rig.h->process(in.data(), out.data(), *rig.ws);
  auto ws = std::make_unique<Net::Workspace>();
  network().hallucinate(in, direct, *ws);
  for (std::size_t k = 0; k < 126; ++k) CHECK(out[k] == doctest::Approx(direct[k]).epsilon(1e-5));
}

TEST_CASE("the output has the input's geometry and length; fused never exceeds a valid reading") {
  struct Setup {
    ScanGeometry g;
    const char* what;
  };
  const Setup setups[] = {{laser(541, 0.5, -135.0), "S300, 541 beams at 0.5 deg"},
                          {laser(1081, 0.25, -135.0), "270 deg at 0.25 deg"},
                          {laser(181, 1.0, -90.0), "180 deg at 1 deg"},
                          {laser(360, 0.5, -90.0, 0.0f, 81.91f), "CARMEN 360 beams"},
                          {laser(270, 1.0, -135.0, 0.1f, 5.6f), "short-range laser"}};
  for (const Setup& setup : setups) {
    INFO(setup.what);
    for (InvalidBeams mode : {InvalidBeams::keep_input, InvalidBeams::finite}) {
      Rig rig;
      Options o;
      o.invalid_beams = mode;
      REQUIRE(rig.h->configure(setup.g, o).ok());
      CHECK(same_beams(rig.h->geometry(), setup.g));
      for (unsigned seed = 0; seed < 4; ++seed) {
        const std::vector<float> in = room_scan(setup.g, 0.1 * seed, seed);
        std::vector<float> out(in.size() + 8, -7.0f);  // canaries past the end
        const Report report = rig.h->process(in.data(), out.data(), *rig.ws);
        CHECK(report.input.total() == setup.g.count);
        for (std::size_t k = in.size(); k < out.size(); ++k) CHECK(out[k] == -7.0f);
        check_invariants(*rig.h, *rig.ws, 0, in.data(), out.data());
        if (mode == InvalidBeams::finite)
          for (std::size_t k = 0; k < in.size(); ++k) CHECK(std::isfinite(out[k]));
      }
    }
  }
}

TEST_CASE("all-NaN and all-inf scans give a finite, defined output") {
  const ScanGeometry g = laser(541, 0.5, -135.0);
  for (float value : {not_a_number, inf, -inf}) {
    INFO("every beam " << value);
    const std::vector<float> in(541, value);
    for (InvalidBeams mode : {InvalidBeams::keep_input, InvalidBeams::finite}) {
      Rig rig;
      Options o;
      o.invalid_beams = mode;
      REQUIRE(rig.h->configure(g, o).ok());
      std::vector<float> out(541, 123.0f);
      const Report rep = rig.h->process(in.data(), out.data(), *rig.ws);
      CHECK(rep.input.valid == 0);
      check_invariants(*rig.h, *rig.ws, 0, in.data(), out.data());
      for (int j = 0; j < rig.h->grid().beams; ++j)  // NaN and +inf are "no return", -inf "too close"
        CHECK(rig.ws->network_input()[j] == (value == -inf ? 0.0f : 1.0f));
      for (std::size_t k = 0; k < 541; ++k) {
        if (mode == InvalidBeams::finite) {
          CHECK(std::isfinite(out[k]));
          CHECK(out[k] >= g.range_min);
          CHECK(out[k] <= g.range_max);
        }
        CHECK(out[k] != 123.0f);  // every beam written
      }
    }
  }
}

TEST_CASE("a scan that is not one window wide, and other bad geometry, is a one-line error at set-up") {
  Rig rig;
  auto message = [&](const ScanGeometry& g, const Options& o = Options{}) {
    const Status s = rig.h->configure(g, o);
    CHECK(!s.ok());
    CHECK(!rig.h->configured());
    return std::string(s.message());
  };
  CHECK(message(laser(100, 0.5, -25.0)).find("fewer than one window of 126") != std::string::npos);
  CHECK(message(laser(63, 1.0, -31.0)).find("125 beams") != std::string::npos);  // 62 deg = 125 grid beams
  CHECK(rig.h->configure(laser(64, 1.0, -31.5)).ok());                          // 63 deg = 127: enough
  CHECK(message(laser(0, 0.5, 0.0)).find("0 beams") != std::string::npos);
  CHECK(message(laser(541, 0.0, -135.0)).find("angle_increment is 0") != std::string::npos);
  ScanGeometry deg = laser(541, 0.5, -135.0);
  deg.angle_max = 135.0f;  // degrees where radians belong
  CHECK(message(deg).find("angle_max") != std::string::npos);
  ScanGeometry nan_angle = laser(541, 0.5, -135.0);
  nan_angle.angle_min = not_a_number;
  CHECK(message(nan_angle).find("finite") != std::string::npos);
  CHECK(message(laser(541, 0.5, -135.0, 30.0f, 29.5f)).find("range_min") != std::string::npos);
  CHECK(message(laser(541, 0.5, -135.0, 0.05f, inf)).find("range_max") != std::string::npos);
  Options bad_overlap;
  bad_overlap.overlap = 126;
  CHECK(message(laser(541, 0.5, -135.0), bad_overlap).find("overlap") != std::string::npos);
  Options odd_ring;
  odd_ring.ring = true;
  odd_ring.model_increment = 0.7 * degrees;
  CHECK(message(laser(541, 0.5, -135.0), odd_ring).find("whole number") != std::string::npos);
  CHECK(message(laser(3000, 0.1, -150.0)).find("MaxBeams") != std::string::npos);
  const Laser two[2] = {{laser(541, 0.5, -135.0), 0.0}, {laser(541, 0.5, -135.0), pi}};
  CHECK(std::string(rig.h->configure(two, 2, Options{}).message()).find("ring") != std::string::npos);
  CHECK(!rig.h->configure(two, 0, Options{}).ok());

  // After a failed configure, process writes nothing.
  std::vector<float> in(541, 5.0f), out(541, -1.0f);
  const Report rep = rig.h->process(in.data(), out.data(), *rig.ws);
  CHECK(rep.input.total() == 0);
  CHECK(std::count(out.begin(), out.end(), -1.0f) == 541);
}

TEST_CASE("fusion per beam, as documented in docs/scan.md") {
  const float rmin = 0.05f, rmax = 29.5f, horizon = 29.5f;
  const auto keep = InvalidBeams::keep_input, finite = InvalidBeams::finite;
  // valid: min(laser, hallucinated), but not below range_min, and only for hallucinations within the horizon
  CHECK(fuse_beam(4.0f, BeamState::valid, Reading::no_return, 2.5f, rmin, rmax, horizon, keep) == 2.5f);
  CHECK(fuse_beam(4.0f, BeamState::valid, Reading::no_return, 6.0f, rmin, rmax, horizon, keep) == 4.0f);
  CHECK(fuse_beam(4.0f, BeamState::valid, Reading::no_return, 0.01f, rmin, rmax, horizon, keep) == rmin);
  CHECK(fuse_beam(29.4f, BeamState::valid, Reading::no_return, 29.6f, rmin, rmax, horizon, keep) == 29.4f);
  // no return: the hallucinated obstacle if any, else the reading as it came (or range_max)
  CHECK(fuse_beam(inf, BeamState::too_far, Reading::no_return, 3.0f, rmin, rmax, horizon, keep) == 3.0f);
  CHECK(fuse_beam(inf, BeamState::too_far, Reading::no_return, 29.9f, rmin, rmax, horizon, keep) == inf);
  CHECK(fuse_beam(inf, BeamState::too_far, Reading::no_return, 29.9f, rmin, rmax, horizon, finite) == rmax);
  CHECK(std::isnan(fuse_beam(not_a_number, BeamState::invalid, Reading::no_return, 29.9f, rmin, rmax, horizon, keep)));
  CHECK(fuse_beam(not_a_number, BeamState::invalid, Reading::no_return, 1.0f, rmin, rmax, horizon, keep) == 1.0f);
  CHECK(fuse_beam(81.91f, BeamState::sentinel, Reading::no_return, 29.9f, rmin, rmax, horizon, keep) == 81.91f);
  // too close stays the closest statement
  CHECK(fuse_beam(-inf, BeamState::too_close, Reading::no_return, 3.0f, rmin, rmax, horizon, keep) == -inf);
  CHECK(fuse_beam(-inf, BeamState::too_close, Reading::no_return, 3.0f, rmin, rmax, horizon, finite) == rmin);
  CHECK(fuse_beam(not_a_number, BeamState::invalid, Reading::too_close, 3.0f, rmin, rmax, horizon, finite) == rmin);
}

TEST_CASE("Care-O-bot: three S300 at yaw 0, +-120 deg merge into the same ring as one 360 deg laser") {
  // All three at the robot centre, so the merge is purely angular and the single laser is the truth.
  const ScanGeometry s300 = laser(541, 0.5, -135.0);
  const Laser cob[3] = {{s300, 0.0}, {s300, 120.0 * degrees}, {s300, -120.0 * degrees}};
  const ScanGeometry full = laser(720, 0.5, -180.0);
  Options o;
  o.ring = true;
  Rig three, one;
  REQUIRE(three.h->configure(cob, 3, o).ok());
  REQUIRE(one.h->configure(full, o).ok());
  REQUIRE(three.h->grid().beams == 720);
  for (int j = 0; j < 720; ++j) CHECK(three.h->covered(j));

  const test::Room room = test::Room::office();
  auto clean = [&](const ScanGeometry& g, double yaw) {
    std::vector<float> r(std::size_t(g.count));
    for (int k = 0; k < g.count; ++k) {
      const double d = room.cast(0.3, -0.2, yaw + g.angle(k));
      r[std::size_t(k)] = d < 29.5 ? static_cast<float>(d) : inf;
    }
    return r;
  };
  std::vector<std::vector<float>> in, out;
  for (const Laser& l : cob) {
    in.push_back(clean(l.geometry, l.yaw));
    out.emplace_back(541);
  }
  const std::vector<float> in_full = clean(full, 0.0);
  std::vector<float> out_full(720);
  const float* ins[3] = {in[0].data(), in[1].data(), in[2].data()};
  float* outs[3] = {out[0].data(), out[1].data(), out[2].data()};
  three.h->process(ins, outs, *three.ws);
  one.h->process(in_full.data(), out_full.data(), *one.ws);
  // equal up to the float rounding of the beams' angles (the lasers' yaws are added in the room cast)
  for (int j = 0; j < 720; ++j) CHECK(three.ws->network_input()[j] == doctest::Approx(one.ws->network_input()[j]).epsilon(1e-5));
  // each S300 beam gets the hallucination of the 360 laser's beam at the same robot-frame angle
  for (int l = 0; l < 3; ++l) {
    for (int k = 0; k < 541; ++k) {
      const double a = cob[l].yaw + s300.angle(k);
      const int j = int(((std::lround((a + pi) / (0.5 * degrees)) % 720) + 720) % 720);
      CHECK(three.ws->hallucinated(l)[k] == doctest::Approx(one.ws->hallucinated()[j]).epsilon(1e-6));
    }
    check_invariants(*three.h, *three.ws, l, ins[l], outs[l]);
  }
}

TEST_CASE("the ring wraps: turning the scene by one window step turns the output, across beam 0 too") {
  // 720 beams = 45 steps of 16; overlap 63 gives windows every 48 beams (on the 16-beam lattice): a turn
  // by 48 maps every window onto its neighbour, including the last one, which continues into the first.
  const ScanGeometry full = laser(720, 0.5, -180.0);
  Options o;
  o.ring = true;
  o.overlap = 63;
  o.fusion = Fusion::raw;
  Rig rig;
  REQUIRE(rig.h->configure(full, o).ok());
  const auto& plan = rig.h->windows();
  REQUIRE(plan.count == 15);
  for (int w = 0; w < plan.count; ++w) REQUIRE(plan.start[std::size_t(w)] == 48 * w);
  const std::vector<float> in = room_scan(full, 0.0, 11);
  std::vector<float> turned(720), out(720), out_turned(720);
  for (std::size_t k = 0; k < 720; ++k) turned[(k + 48) % 720] = in[k];
  rig.h->process(in.data(), out.data(), *rig.ws);
  rig.h->process(turned.data(), out_turned.data(), *rig.ws);
  for (std::size_t k = 0; k < 720; ++k) CHECK(out_turned[(k + 48) % 720] == doctest::Approx(out[k]).epsilon(1e-6));
}

TEST_CASE("ring beams no laser sees are filled as configured and flagged uncovered") {
  const ScanGeometry front = laser(361, 0.5, -90.0);  // a 180 deg laser in a 360 ring
  Options o;
  o.ring = true;
  Rig rig;
  REQUIRE(rig.h->configure(front, o).ok());
  std::vector<float> in(361, 2.0f), out(361);
  for (Reading unseen : {Reading::no_return, Reading::too_close}) {
    o.unseen = unseen;
    REQUIRE(rig.h->configure(front, o).ok());
    rig.h->process(in.data(), out.data(), *rig.ws);
    int uncovered = 0;
    for (int j = 0; j < 720; ++j) {
      if (rig.h->covered(j)) {
        CHECK(rig.ws->network_input()[j] == doctest::Approx(2.0f / 30.0f));
      } else {
        ++uncovered;
        CHECK(rig.ws->network_input()[j] == (unseen == Reading::no_return ? 1.0f : 0.0f));
      }
    }
    CHECK(uncovered == 720 - 361);
  }
}

TEST_CASE("windows on two cores: each window split over a SecondCore gives the one-core output bit for bit") {
  using H2 = Hallucinator<DefaultSpec, 2048, 3, 2>;
  Rig one;
  struct {
    std::unique_ptr<H2> h = std::make_unique<H2>(network());
    std::unique_ptr<H2::Workspace> ws = std::make_unique<H2::Workspace>();
  } two;
  const ScanGeometry g = laser(541, 0.5, -135.0);
  REQUIRE(one.h->configure(g).ok());
  REQUIRE(two.h->configure(g).ok());
  SecondCore cores;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<float> in = room_scan(g, 0.1 * seed, seed);
    std::vector<float> a(in.size()), b(in.size());
    const Report ra = one.h->process(in.data(), a.data(), *one.ws);
    const Report rb = two.h->process(in.data(), b.data(), *two.ws, cores);
    CHECK(ra.closer == rb.closer);
    CHECK(std::equal(a.begin(), a.end(), b.begin(), same_reading));
    for (int j = 0; j < one.h->grid().beams; ++j) REQUIRE(one.ws->network_output()[j] == two.ws->network_output()[j]);
  }
}
