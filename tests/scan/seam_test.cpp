// The seam: on a simulated 360 deg room, the blended output at window borders against window
// centres. Reference for beam j: the network's output for j near the middle of its own window (within
// 8 beams), that window starting on a multiple of 16 beams: four stride-2 layers make the network
// shift-equivariant by 16 beams and no less, so this is the seamless answer. Prints docs/scan.md's figures.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/scan/scan.hpp>

#include "../support/files.hpp"
#include "../support/golden_network.hpp"
#include "room.hpp"

using namespace hallucinate;
using namespace hallucinate::scan;

namespace {
using Net = Network<DefaultSpec>;
using H = Hallucinator<DefaultSpec, 2048, 3>;
constexpr int N = Net::beams;
constexpr int M = 720;

struct Seam {
  double border = 0, centre = 0, all = 0;  // mean |blended - reference| / s
  double border_max = 0;
  int windows = 0;
};

struct Scene {
  const Net& net = test::golden_network<DefaultSpec>();
  std::vector<float> ranges = std::vector<float>(M);
  std::vector<double> reference = std::vector<double>(M);  // scaled

  Scene(double x, double y) {
    const test::Room room = test::Room::office();
    for (int j = 0; j < M; ++j) {
      const double d = room.cast(x, y, -pi + j * 0.5 * degrees);
      ranges[std::size_t(j)] = d < 29.5 ? static_cast<float>(d) : std::numeric_limits<float>::infinity();
    }
    // The network itself on a window centred on each beam (its ring neighbours on both sides).
    auto ws = std::make_unique<Net::Workspace>();
    Net::Scan in{}, out{};
    for (int j = 0; j < M; ++j) {
      const int start = 16 * static_cast<int>(std::lround((j - N / 2) / 16.0));
      for (int t = 0; t < N; ++t) {
        const float r = ranges[std::size_t(((start + t) % M + M) % M)];
        in[std::size_t(t)] = std::isfinite(r) ? r / 30.0f : 1.0f;
      }
      net.infer(in, out, *ws);
      reference[std::size_t(j)] = out[std::size_t(j - start)];
    }
  }

  Seam measure(int overlap, bool aligned = true) const {
    auto h = std::make_unique<H>(net);
    auto ws = std::make_unique<H::Workspace>();
    Options o;
    o.ring = true;
    o.overlap = overlap;
    o.fusion = Fusion::raw;
    o.align_windows = aligned;
    const ScanGeometry g{static_cast<float>(-pi), static_cast<float>(-pi + (M - 1) * 0.5 * degrees),
                         static_cast<float>(0.5 * degrees), 0.05f, 29.5f, M};
    REQUIRE(h->configure(g, o).ok());
    std::vector<float> out(M);
    h->process(ranges.data(), out.data(), *ws);
    const auto& plan = h->windows();
    Seam seam;
    seam.windows = plan.count;
    int borders = 0, centres = 0;
    for (int j = 0; j < M; ++j) {
      const double e = std::fabs(double(ws->network_output()[j]) / 30.0 - reference[std::size_t(j)]);
      seam.all += e / M;
      bool border = false, centre = false;
      for (int w = 0; w < plan.count; ++w) {
        const int d = ((j - plan.start[std::size_t(w)]) % M + M) % M;  // position of j in window w
        border = border || d == 0 || d == N - 1;
        centre = centre || (d >= N / 2 - 2 && d <= N / 2 + 2);
      }
      if (border) {
        seam.border += e;
        ++borders;
        seam.border_max = std::max(seam.border_max, e);
      }
      if (centre && !border) {
        seam.centre += e;
        ++centres;
      }
    }
    seam.border /= borders;
    seam.centre /= centres;
    return seam;
  }
};
}  // namespace

TEST_CASE("blending hides the window borders of a 360 deg ring") {
  std::printf("seam on a 360 deg room: mean |blended - reference| / s, authors_add_g2 (random) weights\n");
  std::printf("%-10s %-8s %-8s %-8s %-12s %-12s %-12s %-12s\n", "robot", "aligned", "overlap", "windows",
              "border mean", "border max", "centre mean", "all mean");
  const double positions[][2] = {{0.3, -0.2}, {-2.0, 3.0}, {4.5, -1.0}};
  for (const auto& p : positions) {
    const Scene scene(p[0], p[1]);
    for (bool aligned : {false, true}) {
      for (int overlap : {0, 16, 31, 48, 63, 94}) {
        const Seam s = scene.measure(overlap, aligned);
        std::printf("%4.1f,%4.1f  %-8s %-8d %-8d %-12.5f %-12.5f %-12.5f %-12.5f\n", p[0], p[1], aligned ? "yes" : "no",
                    overlap, s.windows, s.border, s.border_max, s.centre, s.all);
      }
    }
    const Seam hard = scene.measure(0), blended = scene.measure(-1), out_of_phase = scene.measure(-1, false);
    // The metric sees a seam: hard window cuts make the border beams the worst.
    CHECK(hard.border > 2.0 * hard.all);
    // The default (half-window raised-cosine ramps, starts on the 16-beam lattice) has none: its border
    // beams are no worse than its average beam, and far better than the hard cut's.
    CHECK(blended.border < 1.5 * blended.all);
    CHECK(blended.border < 0.25 * hard.border);
    // Out-of-phase windows disagree wherever they overlap.
    CHECK(out_of_phase.all > 2.0 * blended.all);
  }
}
