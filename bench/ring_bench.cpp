// A full 360 degree scan through the scan front end: three 270 degree lasers of 541 beams (0.5 deg)
// at yaws 0, 120 and 240 deg, sanitised, merged into a ring of 720 beams, hallucinated and fused back
// into the three lasers' scans. Three ways, in the same run as the single scan:
//   BM_Ring360/cores:1  the ring network (ring.hpp), one pass round the circle, this thread only;
//   BM_Ring360/cores:2  the same split over two cores (SecondCore); its time is wall time;
//   BM_Ring360Busy      both again with another process spinning all the while (the second core
//                       is not ours): two cores must not be slower than one;
//   BM_Ring360Windows   126-beam windows with half-window overlap and blending (the window spec);
//   BM_RingNetwork      the ring network alone, on one core and on two;
//   BM_WindowNetwork    one 126-beam window on two cores (BM_SingleScan is the same on one).
#include <benchmark/benchmark.h>

#include <csignal>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/parallel.hpp>
#include <hallucinate/scan/scan.hpp>

#include "../tests/support/files.hpp"
#include "peak.hpp"

#if defined(__unix__)
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

namespace hallucinate::bench {
namespace {

constexpr int lasers = 3, beams_per_laser = 541;

struct Robot {
  scan::Laser laser[lasers];
  std::vector<float> ranges[lasers], out[lasers];
  const float* in_ptr[lasers];
  float* out_ptr[lasers];
  Robot() {
    for (int l = 0; l < lasers; ++l) {
      scan::ScanGeometry& g = laser[l].geometry;
      g.angle_min = float(-135 * scan::degrees);
      g.angle_increment = float(0.5 * scan::degrees);
      g.angle_max = float(g.angle_min + (beams_per_laser - 1) * double(g.angle_increment));
      g.range_min = 0.05f;
      g.range_max = 29.0f;
      g.count = beams_per_laser;
      laser[l].yaw = l * 120 * scan::degrees;
      ranges[l].resize(beams_per_laser);
      out[l].resize(beams_per_laser);
      for (int k = 0; k < beams_per_laser; ++k) {  // a room, table legs, and the usual invalid readings
        float r = 2.0f + 1.5f * float(std::fabs(std::sin(0.013 * (k + 200 * l))));
        if (k % 37 == 0) r = 0.8f;
        if (k % 53 == 0) r = std::numeric_limits<float>::quiet_NaN();
        if (k % 71 == 0) r = std::numeric_limits<float>::infinity();
        ranges[l][std::size_t(k)] = r;
      }
      in_ptr[l] = ranges[l].data();
      out_ptr[l] = out[l].data();
    }
  }
};

template <class S>
const Network<S>& network() {
  static const std::unique_ptr<Network<S>> net = [] {
    auto n = std::make_unique<Network<S>>();
    (void)io::load_safetensors_file(test::golden("authors_add_g2.safetensors").c_str(), *n);
    return n;
  }();
  return *net;
}

// Another process that keeps one core busy while it lives (a planner, a driver, a compiler).
class BusyProcess {
 public:
  BusyProcess() {
#if defined(__unix__)
    pid_ = fork();
    if (pid_ == 0) {
      volatile unsigned long spin = 0;
      for (;;) spin = spin + 1;
    }
#endif
  }
  ~BusyProcess() {
#if defined(__unix__)
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
#endif
  }
  bool running() const { return pid_ > 0; }

 private:
  long pid_ = -1;
};

template <class S>
void run(benchmark::State& state, bool two_cores, bool busy = false) {
  using H = scan::Hallucinator<S, 2048, lasers, 2>;
  auto robot = std::make_unique<Robot>();
  auto h = std::make_unique<H>(network<S>());
  auto ws = std::make_unique<typename H::Workspace>();
  scan::Options options;
  options.ring = true;
  const Status s = h->configure(robot->laser, lasers, options);
  if (!s) {
    state.SkipWithError(s.message());
    return;
  }
  std::unique_ptr<SecondCore> second = two_cores ? std::make_unique<SecondCore>() : nullptr;
  scan::OneCore here;
  std::unique_ptr<BusyProcess> other = busy ? std::make_unique<BusyProcess>() : nullptr;
  if (other && !other->running()) {
    state.SkipWithError("could not start the competing process");
    return;
  }
  const unsigned long took_before = second ? second->caller_took_helper_half() : 0;
  const double start = cpu_seconds();
  for (auto _ : state) {
    if (second) {
      h->process(robot->in_ptr, robot->out_ptr, *ws, *second);
    } else {
      h->process(robot->in_ptr, robot->out_ptr, *ws, here);
    }
    benchmark::DoNotOptimize(robot->out[0].data());
    benchmark::ClobberMemory();
  }
  const double cpu = cpu_seconds() - start;
  const double passes = S::ring ? 1.0 : double(h->windows().count);
  state.counters["network_passes"] = passes;
  state.counters["ring_beams"] = h->grid().beams;
  if (second) {  // the share of scans whose helper half the caller computed (the helper not started)
    state.counters["caller_took"] =
        double(second->caller_took_helper_half() - took_before) / double(state.iterations());
  }
  if (!two_cores && !busy) {
    const double gflops = double(state.iterations()) * passes * 2.0 * double(S::multiply_adds()) / cpu * 1e-9;
    state.counters["GFLOPs"] = gflops;
    state.counters["efficiency"] = gflops / measured_peak_gflops();
  }
}

void BM_Ring360(benchmark::State& state) { run<DefaultRingSpec>(state, state.range(0) == 2); }
BENCHMARK(BM_Ring360)->ArgName("cores")->Arg(1)->Unit(benchmark::kMicrosecond);
// Two threads: the latency is wall time (the caller's CPU time would hide a late helper).
BENCHMARK(BM_Ring360)->ArgName("cores")->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_Ring360Busy(benchmark::State& state) { run<DefaultRingSpec>(state, state.range(0) == 2, true); }
BENCHMARK(BM_Ring360Busy)->ArgName("cores")->Arg(1)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Ring360Busy)->ArgName("cores")->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_Ring360Windows(benchmark::State& state) { run<DefaultSpec>(state, false); }
BENCHMARK(BM_Ring360Windows)->Unit(benchmark::kMicrosecond);

// The ring network alone (no front end), on one core and on two: what the front end costs is the
// difference to BM_Ring360 in the same run.
void BM_RingNetwork(benchmark::State& state) {
  using Net = Network<DefaultRingSpec>;
  const Net& net = network<DefaultRingSpec>();
  auto ws = std::make_unique<Net::Workspace>();
  auto split = std::make_unique<SplitWorkspace<DefaultRingSpec, 2>>();
  std::vector<float> in(720), out(720);
  for (std::size_t j = 0; j < in.size(); ++j) in[j] = 0.1f + 0.05f * float(std::fabs(std::sin(0.05 * double(j))));
  std::unique_ptr<SecondCore> second = state.range(0) == 2 ? std::make_unique<SecondCore>() : nullptr;
  const double start = cpu_seconds();
  for (auto _ : state) {
    if (second) {
      second->infer(net, in.data(), out.data(), *split);
    } else {
      net.infer(in.data(), out.data(), *ws);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  if (!second) {
    const double gflops = double(state.iterations()) * 2.0 * double(DefaultRingSpec::multiply_adds()) /
                          (cpu_seconds() - start) * 1e-9;
    state.counters["GFLOPs"] = gflops;
    state.counters["efficiency"] = gflops / measured_peak_gflops();
  }
}
BENCHMARK(BM_RingNetwork)->ArgName("cores")->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RingNetwork)->ArgName("cores")->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_WindowNetwork(benchmark::State& state) {
  const Network<DefaultSpec>& net = network<DefaultSpec>();
  auto split = std::make_unique<SplitWorkspace<DefaultSpec, 2>>();
  std::vector<float> in(DefaultSpec::beams), out(DefaultSpec::beams);
  for (std::size_t j = 0; j < in.size(); ++j) in[j] = 0.1f + 0.05f * float(std::fabs(std::sin(0.05 * double(j))));
  SecondCore second;
  for (auto _ : state) {
    second.infer(net, in.data(), out.data(), *split);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_WindowNetwork)->ArgName("cores")->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hallucinate::bench
