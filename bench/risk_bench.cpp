// The shipped model through the scan front end on an S300 (541 beams, 270 deg: 15 blended windows),
// at one risk level and with the far level its file names (default_far: a second quantile per
// beam, blended and chosen after the windows), in the same run: what the far level costs a scan.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/scan/scan.hpp>

namespace hallucinate::bench {
namespace {

void BM_ShippedS300(benchmark::State& state) {
  using S = DeepMixtureSpec;
  using H = scan::Hallucinator<S>;
  auto net = std::make_unique<Network<S>>();
  if (const Status s = io::load_safetensors_file(HALLUCINATE_SHIPPED_WEIGHTS, *net); !s) {
    state.SkipWithError(s.message());
    return;
  }
  scan::ScanGeometry g;
  g.count = 541;
  g.angle_min = float(-135 * scan::degrees);
  g.angle_increment = float(0.5 * scan::degrees);
  g.angle_max = float(135 * scan::degrees);
  g.range_min = 0.05f;
  g.range_max = 29.5f;
  scan::Options o;
  o.risk = 0.2f;
  if (state.range(0) == 1) o.far_risk = 0.5f, o.far_from = 3.0f;  // the shipped default_far
  auto h = std::make_unique<H>(*net);
  if (const Status s = h->configure(g, o); !s) {
    state.SkipWithError(s.message());
    return;
  }
  auto ws = std::make_unique<H::Workspace>();
  std::vector<float> in(541), out(541);
  for (int i = 0; i < 541; ++i)  // a room: walls 2-6 m away, a gap of no return
    in[std::size_t(i)] = i > 300 && i < 330 ? INFINITY : 2.0f + 4.0f * float(std::abs(std::sin(0.01 * i)));
  for (auto _ : state) {
    h->process(in.data(), out.data(), *ws);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(state.range(0) == 1 ? "a = 0.2 within 3 m, 0.5 beyond" : "a = 0.2 everywhere");
}
BENCHMARK(BM_ShippedS300)->ArgName("far")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hallucinate::bench
