// The network's latency against this machine's FMA peak: single scan, data kinds, batches, and the
// plain reference implementation, all in one run. Efficiency = achieved GFLOP/s / measured peak, both
// over this thread's CPU time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>

#include "../tests/support/files.hpp"
#include "../tests/support/reference_network.hpp"
#include "default_build.hpp"
#include "peak.hpp"

namespace hallucinate::bench {
namespace {

using Net = Network<DefaultSpec>;
constexpr double flops_per_scan = 2.0 * static_cast<double>(DefaultSpec::multiply_adds());

const Net& network() {
  static const std::unique_ptr<Net> net = [] {
    auto n = std::make_unique<Net>();
    // Any weights time the same; the golden ones make the outputs realistic.
    (void)io::load_safetensors_file(test::golden("authors_add_g2.safetensors").c_str(), *n);
    return n;
  }();
  return *net;
}

enum class Input { walls, zeros, ones, nan_sanitised, denormal };

Net::Scan make_scan(Input kind) {
  Net::Scan s{};
  for (int i = 0; i < Net::beams; ++i) {
    const float wall = 0.1f + 0.05f * static_cast<float>(std::abs(std::sin(0.05 * i))) + (i > 80 ? 0.3f : 0.0f);
    switch (kind) {
      case Input::walls: s[static_cast<std::size_t>(i)] = wall; break;
      case Input::zeros: s[static_cast<std::size_t>(i)] = 0.0f; break;
      case Input::ones: s[static_cast<std::size_t>(i)] = 1.0f; break;
      case Input::nan_sanitised:  // every third beam a NaN, made safe by infer itself
        s[static_cast<std::size_t>(i)] = i % 3 == 0 ? std::numeric_limits<float>::quiet_NaN() : wall;
        break;
      case Input::denormal: s[static_cast<std::size_t>(i)] = std::numeric_limits<float>::denorm_min() * static_cast<float>(i + 1); break;
    }
  }
  return s;
}

void set_efficiency(benchmark::State& state, double scans, double seconds) {
  const double gflops = scans * flops_per_scan / seconds * 1e-9;
  state.counters["GFLOPs"] = gflops;
  state.counters["efficiency"] = gflops / measured_peak_gflops();
  state.counters["peak_GFLOPs"] = measured_peak_gflops();
}

void BM_FmaPeak(benchmark::State& state) {
  double best = 0;
  for (auto _ : state) best = std::max(best, fma_gflops(1 << 16));
  state.counters["GFLOPs"] = std::max(best, measured_peak_gflops());
}
BENCHMARK(BM_FmaPeak)->Unit(benchmark::kMicrosecond);

void BM_SingleScan(benchmark::State& state) {
  const Net& net = network();
  auto ws = std::make_unique<Net::Workspace>();
  const Net::Scan in = make_scan(static_cast<Input>(state.range(0)));
  Net::Scan out{};
  const double start = cpu_seconds();
  for (auto _ : state) {
    net.infer(in, out, *ws);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_efficiency(state, static_cast<double>(state.iterations()),
                 cpu_seconds() - start);
  state.SetLabel(state.range(0) == 0 ? "walls" : state.range(0) == 1 ? "zeros" : state.range(0) == 2 ? "ones"
                 : state.range(0) == 3 ? "nan-sanitised" : "denormal");
  state.counters["weights_bytes"] = sizeof(Net);
  state.counters["workspace_bytes"] = sizeof(Net::Workspace);
}
BENCHMARK(BM_SingleScan)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

void BM_Batch(benchmark::State& state) {
  const Net& net = network();
  auto ws = std::make_unique<Net::Workspace>();
  const int batch = static_cast<int>(state.range(0));
  std::vector<Net::Scan> in(static_cast<std::size_t>(batch)), out(static_cast<std::size_t>(batch));
  for (int b = 0; b < batch; ++b) {
    in[static_cast<std::size_t>(b)] = make_scan(Input::walls);
    in[static_cast<std::size_t>(b)][static_cast<std::size_t>(b % Net::beams)] = 0.9f;
  }
  const double start = cpu_seconds();
  for (auto _ : state) {
    for (int b = 0; b < batch; ++b) net.infer(in[static_cast<std::size_t>(b)], out[static_cast<std::size_t>(b)], *ws);
    benchmark::ClobberMemory();
  }
  const double seconds = cpu_seconds() - start;
  set_efficiency(state, static_cast<double>(state.iterations()) * batch, seconds);
  state.counters["scans_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * batch, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Batch)->Arg(32)->Unit(benchmark::kMicrosecond);

void BM_PlainReference(benchmark::State& state) {
  const auto bytes = test::read_file(test::golden("authors_add_g2.safetensors"));
  io::SafetensorsView file;
  if (!file.open(bytes.data(), bytes.size()).ok()) {
    state.SkipWithError("golden weights missing: build the hallucinate_goldens target");
    return;
  }
  const auto reference = test::ReferenceNetwork::from_file<DefaultSpec>(file);
  std::vector<double> x(DefaultSpec::beams);
  const Net::Scan s = make_scan(Input::walls);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = s[i];
  const double start = cpu_seconds();
  for (auto _ : state) benchmark::DoNotOptimize(reference.forward(x));
  set_efficiency(state, static_cast<double>(state.iterations()),
                 cpu_seconds() - start);
}
BENCHMARK(BM_PlainReference)->Unit(benchmark::kMicrosecond);

// BM_SingleScan/0 through the default-flags build (default_build.hpp): the dispatch's own choice,
// against this -march=native binary in the same run, and each x86 instruction set forced, its
// efficiency against its own FMA peak measured in this process.
void BM_DefaultBuild(benchmark::State& state, const char* isa) {
  namespace db = default_build;
  const std::unique_ptr<db::Scanner, void (*)(db::Scanner*)> scanner(
      db::make_scanner(test::golden("authors_add_g2.safetensors").c_str(), isa), db::destroy);
  if (!scanner) {
    state.SkipWithError("golden weights missing, or the CPU lacks this instruction set");
    return;
  }
  const Net::Scan in = make_scan(Input::walls);
  Net::Scan out{};
  const double start = cpu_seconds();
  for (auto _ : state) {
    db::infer(*scanner, in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double gflops = static_cast<double>(state.iterations()) * flops_per_scan / (cpu_seconds() - start) * 1e-9;
  const double peak = isa != nullptr ? db::peak_gflops(isa) : measured_peak_gflops();
  state.counters["GFLOPs"] = gflops;
  state.counters["efficiency"] = gflops / peak;
  state.counters["peak_GFLOPs"] = peak;
  state.SetLabel(std::string("default flags, ") + db::isa_name(*scanner));
}
BENCHMARK_CAPTURE(BM_DefaultBuild, dispatch, nullptr)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DefaultBuild, avx2, "avx2")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DefaultBuild, sse2, "sse2")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hallucinate::bench

BENCHMARK_MAIN();  // with ring_bench.cpp's benchmarks in the same binary
