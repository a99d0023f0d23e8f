// The scan front end with the ring network (DefaultRingSpec): three S300 merged into 720 beams go
// through one circular pass; the result is the ring network's own output on the merged grid, the
// same bits on one core or two, and the set-up refuses a grid the ring does not fit.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <type_traits>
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
using RingNet = Network<DefaultRingSpec>;
using H = Hallucinator<DefaultRingSpec, 2048, 3, 2>;
// The ring covers 360 degrees in one inference: no window plan, no window buffers to carry.
static_assert(std::is_empty_v<H::Windows>, "a ring Hallucinator must not hold a window plan");

const RingNet& ring_network() { return test::golden_network<DefaultRingSpec>(); }

ScanGeometry s300() { return test::laser(541, 0.5, -135.0); }

struct Robot {
  Laser lasers[3] = {{s300(), 0.0}, {s300(), 120.0 * degrees}, {s300(), -120.0 * degrees}};
  std::vector<float> in[3], out[3];
  const float* ins[3];
  float* outs[3];
  explicit Robot(unsigned seed) {
    const test::Room room = test::Room::office();
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> pick(0, 24);
    for (int l = 0; l < 3; ++l) {
      const ScanGeometry& g = lasers[l].geometry;
      in[l].resize(std::size_t(g.count));
      out[l].resize(std::size_t(g.count));
      for (int k = 0; k < g.count; ++k) {
        const double d = room.cast(0.3, -0.2, lasers[l].yaw + g.angle(k));
        float v = d < 29.5 ? static_cast<float>(d) : std::numeric_limits<float>::infinity();
        if (pick(rng) == 0) v = std::numeric_limits<float>::quiet_NaN();
        in[l][std::size_t(k)] = v;
      }
      ins[l] = in[l].data();
      outs[l] = out[l].data();
    }
  }
};
}  // namespace

TEST_CASE("three S300 through the ring network: one circular pass over the merged grid, one core or two") {
  Options o;
  o.ring = true;
  auto h = std::make_unique<H>(ring_network());
  auto ws = std::make_unique<H::Workspace>();
  Robot robot(7);
  REQUIRE(h->configure(robot.lasers, 3, o).ok());
  REQUIRE(h->grid().beams == 720);
  h->process(robot.ins, robot.outs, *ws);

  // The grid output is the ring network on the grid input, in metres.
  std::vector<float> direct(720);
  auto net_ws = std::make_unique<RingNet::Workspace>();
  ring_network().infer(ws->network_input(), direct.data(), *net_ws);
  for (int j = 0; j < 720; ++j) REQUIRE(ws->network_output()[j] == direct[std::size_t(j)] * ring_network().max_range());

  // Fused output: finite where the input was, never farther than a valid reading.
  int closer = 0;
  for (int l = 0; l < 3; ++l)
    for (std::size_t k = 0; k < 541; ++k) {
      const float in = robot.in[l][k], out = robot.out[l][k];
      if (std::isfinite(in) && in >= 0.05f && in < 29.5f) REQUIRE(out <= in);
      closer += out < in;
    }
  MESSAGE(closer << " of 1623 beams came back nearer than the lasers said");

  // Two cores: the same bits.
  SecondCore cores;
  Robot again(7);
  auto ws2 = std::make_unique<H::Workspace>();
  for (int rep = 0; rep < 50; ++rep) h->process(again.ins, again.outs, *ws2, cores);
  for (int l = 0; l < 3; ++l) CHECK(std::equal(robot.out[l].begin(), robot.out[l].end(), again.out[l].begin()));
  for (int j = 0; j < 720; ++j) REQUIRE(ws2->network_output()[j] == ws->network_output()[j]);
}

TEST_CASE("a ring network refuses a sector or a ring of another beam count, with a one-line error") {
  auto h = std::make_unique<H>(ring_network());
  Options o;
  const Status sector = h->configure(s300(), o);
  CHECK(sector.code() == StatusCode::bad_argument);
  MESSAGE(std::string(sector.message()));
  CHECK(std::string(sector.message()).find("720") != std::string::npos);
  o.ring = true;
  o.model_increment = 0.25 * degrees;  // 1440 beams
  const Status finer = h->configure(s300(), o);
  CHECK(finer.code() == StatusCode::bad_argument);
  MESSAGE(std::string(finer.message()));
  CHECK(!h->configured());
  o.model_increment = 0.5 * degrees;
  CHECK(h->configure(s300(), o).ok());
}
