// Training speed: seconds per epoch of the C++ trainer (batch 32, the paper's recipe, float, both
// cores) on the training pairs of HALLUCINATE_TRAIN_DATA (a folder with train_x.npy, train_y.npy),
// or, without it, on 27,904 synthetic pairs (the paper's training-set size; the time per epoch
// depends on the shapes only). bench/train_vs_pytorch.sh runs this and PyTorch in one go.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include <hallucinate/train/trainer.hpp>

namespace {
using namespace hallucinate;

const train::Dataset<float>& training_pairs() {
  static const train::Dataset<float> data = [] {
    train::Dataset<float> d;
    if (const char* dir = std::getenv("HALLUCINATE_TRAIN_DATA")) {
      const Status s = train::load_dataset(std::string(dir) + "/train_x.npy", std::string(dir) + "/train_y.npy", 30.0, d);
      if (!s) {
        std::fprintf(stderr, "train_bench: %s\n", s.message());
        std::exit(1);
      }
      return d;
    }
    d.count = 27904;
    d.beams = DefaultSpec::beams;
    d.x.resize(static_cast<std::size_t>(d.count) * d.beams);
    d.y.resize(d.x.size());
    train::Random r(7);
    for (std::size_t i = 0; i < d.x.size(); ++i) {
      d.x[i] = static_cast<float>(r.uniform());
      d.y[i] = d.x[i] * static_cast<float>(r.uniform() < 0.3 ? r.uniform() : 1.0);
    }
    return d;
  }();
  return data;
}

template <class S>
void train_epoch(benchmark::State& state) {
  const auto& data = training_pairs();
  train::Parameters<S> p;
  train::init_like_pytorch(p, 1);
  train::TrainOptions o;
  o.threads = static_cast<int>(state.range(0));
  train::Trainer<S> trainer(p, o);
  int epoch = 1;
  for (auto _ : state) benchmark::DoNotOptimize(trainer.epoch(data, epoch++));
  state.counters["samples"] = data.count;
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(data.count), benchmark::Counter::kIsIterationInvariantRate);
}

// One optimiser step on a batch of 32 (forward, backward, Adam).
void train_step(benchmark::State& state) {
  using S = DefaultSpec;
  const auto& data = training_pairs();
  train::Parameters<S> p;
  train::init_like_pytorch(p, 1);
  train::WorkerPool pool(static_cast<int>(state.range(0)));
  train::Backprop<S> bp(p, pool, 32);
  train::Adam<float> adam;
  adam.resize(p.values.size());
  int first = 0;
  for (auto _ : state) {
    adam.begin_step();
    benchmark::DoNotOptimize(bp.step(data.scan(first), data.truth(first), 32, [&](int, std::size_t b, std::size_t e) {
      adam.update(p.values.data(), bp.gradient().data(), b, e);
    }));
    first = (first + 32) % (data.count - 32);
  }
}
}  // namespace

BENCHMARK(train_step)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(train_epoch, DefaultSpec)->Name("train_epoch/config0")->Arg(1)->Arg(2)->Iterations(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
