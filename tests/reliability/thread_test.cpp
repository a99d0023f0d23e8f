// infer() from two threads at once on one shared, read-only Network, each thread with its own
// Workspace, gives bit for bit the single-threaded results. Built once more under ThreadSanitizer by
// scripts/stages/25-tsan.sh, which also catches any data race on the shared weights.
//
// Scan count: HALLUCINATE_THREAD_SCANS (default 20000, the CI figure; the once-off 10^6 run is
// recorded in docs/reliability.md).
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "scan_checks.hpp"
#include "support.hpp"

using namespace hallucinate;
using namespace hallucinate::reliability;

namespace {

constexpr std::size_t beams = static_cast<std::size_t>(Net::beams);
constexpr std::size_t distinct = 512;  // distinct scans, each with its single-threaded output

long scan_count() {
  const char* env = std::getenv("HALLUCINATE_THREAD_SCANS");
  const long n = env ? std::atol(env) : 0;
  return n > 0 ? n : 20000;
}

struct Reference {
  std::vector<Net::Scan> inputs, outputs;
};

// Half ordinary scans in [0, 1], a quarter with hostile values mixed in, a quarter raw bit patterns.
Reference make_reference(const Net& net) {
  Reference r;
  r.inputs.resize(distinct);
  r.outputs.resize(distinct);
  Bits bits(5);
  auto ws = std::make_unique<Net::Workspace>();
  for (std::size_t s = 0; s < distinct; ++s) {
    for (auto& x : r.inputs[s]) {
      if (s % 4 < 2) x = bits.uniform();
      else if (s % 4 == 2) x = bits.next() % 5 == 0 ? bits.any_float() : bits.uniform();
      else x = bits.any_float();
    }
    net.infer(r.inputs[s], r.outputs[s], *ws);
  }
  return r;
}

// Runs `total` scans split over `threads` threads; returns how many outputs differed from `ref`.
long run_threads(const Net& net, const Reference& ref, long total, int threads) {
  std::atomic<long> mismatches{0}, done{0};
  std::atomic<int> ready{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      auto ws = std::make_unique<Net::Workspace>();  // one per thread: the contract
      Net::Scan out;
      long bad = 0, count = 0;
      ++ready;
      while (ready.load() < threads) std::this_thread::yield();  // start together, so calls overlap
      for (long i = t; i < total; i += threads, ++count) {
        // Each thread walks the scans in its own order, so both often run different scans at once.
        const std::size_t s = static_cast<std::size_t>((static_cast<unsigned long>(i) * (t + 1) * 7919u) % distinct);
        net.infer(ref.inputs[s], out, *ws);
        bad += !same_bits(out.data(), ref.outputs[s].data(), beams);
      }
      mismatches += bad;
      done += count;
    });
  }
  for (auto& th : pool) th.join();
  REQUIRE(done.load() == total);
  return mismatches.load();
}

}  // namespace

TEST_CASE("two threads, shared weights, separate workspaces: bit-identical to one thread") {
  auto net = std::make_unique<Net>();
  REQUIRE(io::load_safetensors_file(default_weights_path().c_str(), *net).ok());
  const Net& shared = *net;
  const Reference ref = make_reference(shared);
  const long total = scan_count();
  MESSAGE(total << " scans on 2 threads (hardware threads: " << std::thread::hardware_concurrency() << ")");
  CHECK(run_threads(shared, ref, total, 2) == 0);
}

// The comparison can fail: against the outputs of a network with one weight changed, it reports.
TEST_CASE("the comparison sees a different network") {
  auto net = std::make_unique<Net>();
  REQUIRE(io::load_safetensors_file(default_weights_path().c_str(), *net).ok());
  const Reference ref = make_reference(*net);
  NetworkWriter::layer<0>(*net).bias[0] += 0.25f;
  CHECK(run_threads(*net, ref, 2000, 2) > 0);
}
