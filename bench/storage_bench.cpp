// Single-scan time with the weights kept as float, fp16 and int8 (layers/weight_storage.hpp), for
// the paper's configuration (DefaultSpec, BM_SingleScan's network) and the shipped model
// (DeepMixtureSpec), in the same run as core_bench's: the goldens of python/make_quant_goldens.py.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>

#include <hallucinate/hallucinate.hpp>

#include "../tests/support/files.hpp"

namespace hallucinate::bench {
namespace {

template <class S>
void BM_SingleScanStorage(benchmark::State& state, const char* file) {
  using Net = Network<S>;
  auto net = std::make_unique<Net>();
  const Status s = io::load_safetensors_file(test::golden(file).c_str(), *net);
  if (!s) {
    state.SkipWithError(s.message());
    return;
  }
  auto ws = std::make_unique<typename Net::Workspace>();
  typename Net::Scan in{}, out{};
  for (int i = 0; i < Net::beams; ++i)  // BM_SingleScan's walls
    in[std::size_t(i)] = 0.1f + 0.05f * static_cast<float>(std::abs(std::sin(0.05 * i))) + (i > 80 ? 0.3f : 0.0f);
  for (auto _ : state) {
    net->infer(in, out, *ws);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["weights_bytes"] = sizeof(Net);
  state.counters["workspace_bytes"] = sizeof(typename Net::Workspace);
}

using Paper = DefaultSpec;
using Shipped = DeepMixtureSpec;
template <class S>
void add(const char* name, const char* file) {
  benchmark::RegisterBenchmark(name, BM_SingleScanStorage<S>, file)->Unit(benchmark::kMicrosecond);
}
const bool registered = [] {
  add<Paper>("BM_SingleScanStorage/paper_float", "paper_config0_float.safetensors");
  add<Paper::with_weight_storage<Fp16>>("BM_SingleScanStorage/paper_fp16", "quant_paper_config0_fp16.safetensors");
  add<Paper::with_weight_storage<Int8>>("BM_SingleScanStorage/paper_int8", "quant_paper_config0_int8.safetensors");
  add<Shipped>("BM_SingleScanStorage/shipped_float", "default_float.safetensors");
  add<Shipped::with_weight_storage<Fp16>>("BM_SingleScanStorage/shipped_fp16", "quant_default_fp16.safetensors");
  add<Shipped::with_weight_storage<Int8>>("BM_SingleScanStorage/shipped_int8", "quant_default_int8.safetensors");
  return true;
}();

}  // namespace
}  // namespace hallucinate::bench
