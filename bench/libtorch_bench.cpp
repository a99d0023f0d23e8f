// The same network through libtorch (Debian's libtorch-dev): the TorchScript model traced from the
// PyTorch reference with the same weights, batch 1 and batch 32, one thread. Its BLAS is whatever
// libblas.so.3 points to; the benchmark script installs OpenBLAS (libopenblas0-pthread) and sets
// OPENBLAS_NUM_THREADS=1, and the label says which library was loaded.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include <ATen/Parallel.h>
#include <torch/script.h>
#include <torch/version.h>

#include <hallucinate/spec.hpp>

#include "peak.hpp"

namespace hallucinate::bench {
namespace {

constexpr double flops_per_scan = 2.0 * static_cast<double>(DefaultSpec::multiply_adds());

void BM_Libtorch(benchmark::State& state) {
  static const bool one_thread = [] {  // interop threads may be set once per process
    at::set_num_threads(1);
    at::set_num_interop_threads(1);
    return true;
  }();
  (void)one_thread;
  torch::jit::script::Module model;
  try {
    model = torch::jit::load(HALLUCINATE_TORCHSCRIPT_MODEL);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("cannot load the TorchScript model: ") + e.what()).c_str());
    return;
  }
  const int batch = static_cast<int>(state.range(0));
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({batch, DefaultSpec::beams});
  std::vector<torch::jit::IValue> inputs{x};
  for (int i = 0; i < 10; ++i) model.forward(inputs);  // warm-up (the profiling executor optimises at first runs)
  const double start = cpu_seconds();
  for (auto _ : state) benchmark::DoNotOptimize(model.forward(inputs).toTensor().data_ptr<float>());
  const double seconds = cpu_seconds() - start;
  const double gflops = static_cast<double>(state.iterations()) * batch * flops_per_scan / seconds * 1e-9;
  state.counters["GFLOPs"] = gflops;
  state.counters["efficiency"] = gflops / measured_peak_gflops();
  state.counters["scans_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * batch, benchmark::Counter::kIsRate);
  const char* blas_threads = std::getenv("OPENBLAS_NUM_THREADS");
  state.SetLabel(std::string("libtorch ") + TORCH_VERSION + ", " + HALLUCINATE_BLAS_LABEL +
                 ", OPENBLAS_NUM_THREADS=" + (blas_threads ? blas_threads : "unset"));
}
BENCHMARK(BM_Libtorch)->Arg(1)->Arg(32)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hallucinate::bench
