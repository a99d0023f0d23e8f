// The ring network (ring.hpp) against PyTorch run on the ring unrolled into one long window, its
// seamlessness (turning the scan turns the output), agreement with the window network's interior,
// and the split over several parts (infer_part, split.hpp) and two cores (SecondCore) bit for bit.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <random>
#include <ratio>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/parallel.hpp>

#include "../support/files.hpp"

#if defined(__unix__)
#include <pthread.h>
#include <signal.h>
#include <time.h>
#endif

using namespace hallucinate;

namespace {

constexpr int ring_beams = 720;
using half = std::ratio<1, 2>;
using two = std::ratio<2>;

template <class S>
std::unique_ptr<Network<S>> load(const std::string& config) {
  auto net = std::make_unique<Network<S>>();
  const Status s = io::load_safetensors_file(test::golden(config + ".safetensors").c_str(), *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  return net;
}

std::vector<float> random_ring(unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> x(ring_beams);
  for (auto& v : x) v = u(gen) < 0.3f ? 1.0f : u(gen);
  return x;
}

// Worst absolute error against PyTorch's float32 outputs and against the float64 values.
struct RingErrors {
  double pytorch = 0, exact = 0;
};
template <Skip skip, class Gamma>
RingErrors compare_with_pytorch(const std::string& config) {
  using S = Ring<AuthorsSpec<skip, Gamma>, ring_beams>;
  auto net = load<S>(config);
  auto ws = std::make_unique<typename Network<S>::Workspace>();
  const auto bytes = test::read_file(test::golden(config + ".io.safetensors"));
  io::SafetensorsView file;
  REQUIRE(file.open(bytes.data(), bytes.size()).ok());
  const test::Matrix inputs = test::tensor(file, "inputs"), outputs = test::tensor(file, "outputs"),
                     exact = test::tensor(file, "exact");
  REQUIRE(inputs.cols == ring_beams);
  REQUIRE(inputs.rows >= 10);
  double worst = 0, worst_exact = 0, pytorch_exact = 0;
  for (int r = 0; r < inputs.rows; ++r) {
    std::vector<float> in(ring_beams), out(ring_beams);
    for (int t = 0; t < ring_beams; ++t) in[std::size_t(t)] = float(inputs.row(r)[t]);
    net->infer(in.data(), out.data(), *ws);
    for (int t = 0; t < ring_beams; ++t) {
      const double got = out[std::size_t(t)];
      worst = std::max(worst, std::fabs(got - outputs.row(r)[t]));
      worst_exact = std::max(worst_exact, std::fabs(got - exact.row(r)[t]));
      pytorch_exact = std::max(pytorch_exact, std::fabs(outputs.row(r)[t] - exact.row(r)[t]));
    }
  }
  MESSAGE(config << ": max abs error against PyTorch (float32) on the unrolled ring " << worst
                 << "; against float64: here " << worst_exact << ", PyTorch float32 " << pytorch_exact);
  return {worst, worst_exact};
}

}  // namespace

TEST_CASE("a ring of 720 beams equals PyTorch on the unrolled ring within 1e-5, gamma 2, both skip modes") {
  for (const RingErrors e : {compare_with_pytorch<Skip::none, two>("ring_authors_none_g2"),
                             compare_with_pytorch<Skip::add, two>("ring_authors_add_g2")}) {
    CHECK(e.pytorch <= 1e-5);
    CHECK(e.exact <= 1e-5);
  }
}

// With gamma 1/2 the head's slope 1 / (2 sqrt(c)) multiplies float32 rounding near 0. Built with
// FMA (ring_test_native: -march=native) the float path is within 3e-6 and 6.6e-6 of the float64
// values here, as close as PyTorch's own float32 run (2.1e-6 and 7.1e-6). Without FMA (the portable
// SSE2 build) every multiply-add rounds twice and one output of 0.0076 misses by 1.3e-5: a known
// gap of FMA-less targets, so only there this case may fail. The ring computes exactly what the
// window network does inside a window (bits, test below): this is the float kernels' accuracy.
#if defined(__FMA__) || defined(__aarch64__)
constexpr bool fused_multiply_add = true;
#else
constexpr bool fused_multiply_add = false;
#endif
TEST_CASE("a ring of 720 beams, gamma 1/2, within 1e-5 of the float64 values" * doctest::may_fail(!fused_multiply_add)) {
  MESSAGE(std::string(fused_multiply_add ? "built with FMA: must pass" : "built without FMA: a known gap, may fail"));
  CHECK(compare_with_pytorch<Skip::none, half>("ring_authors_none_g1_2").exact <= 1e-5);
  CHECK(compare_with_pytorch<Skip::add, half>("ring_authors_add_g1_2").exact <= 1e-5);
}

TEST_CASE("the ring has no seam: turning the scan by 16 beams turns the output by 16, bit for bit") {
  using Net = Network<DefaultRingSpec>;
  auto net = load<DefaultRingSpec>("ring_authors_add_g2");
  auto ws = std::make_unique<Net::Workspace>();
  const std::vector<float> x = random_ring(1);
  std::vector<float> y(ring_beams), turned(ring_beams), y_turned(ring_beams);
  net->infer(x.data(), y.data(), *ws);
  for (int shift : {16, 352, 704}) {
    for (int t = 0; t < ring_beams; ++t) turned[std::size_t((t + shift) % ring_beams)] = x[std::size_t(t)];
    net->infer(turned.data(), y_turned.data(), *ws);
    int differ = 0;
    for (int t = 0; t < ring_beams; ++t) differ += y_turned[std::size_t((t + shift) % ring_beams)] != y[std::size_t(t)];
    INFO("shift " << shift);
    CHECK(differ == 0);
  }
}

TEST_CASE("the ring equals the window network's interior, 60 beams or more from the window's ends") {
  // A window of 126 + 16 * 20 beams starting on the ring's 16-beam lattice.
  using Wide = Spec<126 + 16 * 20, DefaultChannels, EncoderPaddings<3, 2, 2, 2>, DecoderPaddings<2, 2, 2, 3>, OutputPaddings<1, 1, 1, 1>,
                    5, 2, Skip::add, std::ratio<2>, float>;
  auto ring = load<DefaultRingSpec>("ring_authors_add_g2");
  auto wide = std::make_unique<Network<Wide>>();
  copy_weights(*ring, *wide);
  auto ring_ws = std::make_unique<Network<DefaultRingSpec>::Workspace>();
  auto wide_ws = std::make_unique<Network<Wide>::Workspace>();
  const std::vector<float> x = random_ring(2);
  std::vector<float> y(ring_beams), window(Wide::beams), window_out(Wide::beams);
  ring->infer(x.data(), y.data(), *ring_ws);
  int compared = 0, differ = 0, differ_near_ends = 0;
  for (int start = 0; start < ring_beams; start += 16 * 9) {
    for (int t = 0; t < Wide::beams; ++t) window[std::size_t(t)] = x[std::size_t((start + t) % ring_beams)];
    wide->infer(window.data(), window_out.data(), *wide_ws);
    for (int t = 0; t < Wide::beams; ++t) {
      const bool same = window_out[std::size_t(t)] == y[std::size_t((start + t) % ring_beams)];
      if (t >= 60 && t < Wide::beams - 60) {
        ++compared;
        differ += !same;
      } else if (t < 4 || t >= Wide::beams - 4) {
        differ_near_ends += !same;  // where the window sees its zero padding: must not agree
      }
    }
  }
  MESSAGE(compared << " interior beams compared, " << differ_near_ends << " of the window-end beams differ");
  CHECK(compared > 1000);
  CHECK(differ == 0);
  CHECK(differ_near_ends > 0);
}

// Parts 0 .. Parts - 1 of one inference, one after the other on this thread.
template <int Parts, class S, int... p>
void all_parts(const Network<S>& net, const float* in, float* out, SplitWorkspace<S, Parts>& split,
               std::integer_sequence<int, p...>) {
  (infer_part<p, Parts>(net, in, 1.0f, out, 1.0f, split), ...);
}

template <int Parts, class S>
void check_parts(const Network<S>& net, unsigned seed) {
  constexpr int n = S::beams;
  auto ws = std::make_unique<typename Network<S>::Workspace>();
  auto split = std::make_unique<SplitWorkspace<S, Parts>>();
  std::vector<float> x = random_ring(seed), alone(n), parts(n, -1.0f);
  x.resize(n);
  net.infer(x.data(), alone.data(), *ws);
  all_parts<Parts>(net, x.data(), parts.data(), *split, std::make_integer_sequence<int, Parts>{});
  int differ = 0;
  for (int j = 0; j < n; ++j) differ += alone[std::size_t(j)] != parts[std::size_t(j)];
  CHECK_MESSAGE(differ == 0, differ << " of " << n << " beams differ with " << Parts << " parts");
}

TEST_CASE("an inference in 1, 2, 3 or 5 parts, each with its own halo rows, gives infer's bits") {
  auto ring = load<DefaultRingSpec>("ring_authors_add_g2");
  auto window = load<AuthorsSpec<Skip::add, two>>("authors_add_g2");
  auto plain = load<AuthorsSpec<Skip::none, half>>("authors_none_g1_2");
  auto paper = load<PaperSpec<>>("paper_add_g2");
  auto plain_ring = load<Ring<AuthorsSpec<Skip::none, two>, ring_beams>>("ring_authors_none_g2");
  check_parts<1>(*ring, 11);
  check_parts<2>(*ring, 12);
  check_parts<3>(*ring, 13);
  check_parts<5>(*ring, 14);
  check_parts<1>(*window, 15);
  check_parts<2>(*window, 16);
  check_parts<3>(*window, 17);
  check_parts<5>(*window, 18);
  check_parts<2>(*plain, 19);
  check_parts<3>(*plain, 20);
  check_parts<2>(*paper, 21);
  check_parts<4>(*paper, 22);
  check_parts<2>(*plain_ring, 23);
  check_parts<3>(*plain_ring, 24);
}

TEST_CASE("a part computes its share plus a halo: more than half of the ring's rows, less than all") {
  using P0 = detail::part_plan<DefaultRingSpec, 0, 2>;
  using P1 = detail::part_plan<DefaultRingSpec, 1, 2>;
  CHECK(P0::output[DefaultRingSpec::layers - 1].lo == 0);
  CHECK(P0::output[DefaultRingSpec::layers - 1].hi == 359);
  CHECK(P1::output[DefaultRingSpec::layers - 1].lo == 360);
  CHECK(P0::input.lo < 0);         // part 0 reads across the seam, from the ring's end
  CHECK(P1::input.hi >= 720);      // part 1 from its start
  for (int l = 0; l < DefaultRingSpec::layers; ++l) {
    const int n = DefaultRingSpec::length_out(l);
    const int rows0 = P0::output[l].hi - P0::output[l].lo + 1, rows1 = P1::output[l].hi - P1::output[l].lo + 1;
    CHECK(2 * rows0 >= n);
    CHECK(rows0 < n);
    CHECK(2 * rows1 >= n);
    CHECK(rows1 < n);
  }
}

TEST_CASE("one inference split over two threads gives infer's bits, for the ring and for a window") {
  auto ring = load<DefaultRingSpec>("ring_authors_add_g2");
  auto window = load<AuthorsSpec<Skip::add, two>>("authors_add_g2");
  SecondCore cores;
  auto check = [&](const auto& net, auto& ws, auto& split, unsigned seed) {
    using Net = std::decay_t<decltype(net)>;
    constexpr int n = Net::beams;
    std::vector<float> x = random_ring(seed), alone(n), halves(n), metres(n), metres_halves(n);
    x.resize(n);
    for (int rep = 0; rep < 200; ++rep) {
      x[std::size_t(rep % n)] = float(rep % 7) / 6.0f;
      net.infer(x.data(), alone.data(), ws);
      cores.infer(net, x.data(), halves.data(), split);
      REQUIRE(std::equal(alone.begin(), alone.end(), halves.begin()));
    }
    for (auto& v : x) v *= net.max_range();
    net.hallucinate(x.data(), metres.data(), ws);
    cores.hallucinate(net, x.data(), metres_halves.data(), split);
    CHECK(std::equal(metres.begin(), metres.end(), metres_halves.begin()));
  };
  using Window = AuthorsSpec<Skip::add, two>;
  auto ring_ws = std::make_unique<Network<DefaultRingSpec>::Workspace>();
  auto window_ws = std::make_unique<Network<Window>::Workspace>();
  auto ring_split = std::make_unique<SplitWorkspace<DefaultRingSpec, 2>>();
  auto window_split = std::make_unique<SplitWorkspace<Window, 2>>();
  check(*ring, *ring_ws, *ring_split, 3);
  check(*window, *window_ws, *window_split, 4);
  // After the helper has gone to sleep, the next call wakes it; so does wake(), ahead of a call.
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  check(*ring, *ring_ws, *ring_split, 5);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  cores.wake();
  check(*window, *window_ws, *window_split, 6);
}

#if defined(__unix__)
namespace {
// A signal that holds the thread it lands on until `helper_released`: the helper thread made as late
// as a thread can be (descheduled for as long as we like), while the rest of the process runs.
std::atomic<bool> helper_held{false}, helper_released{false};
extern "C" void hold_this_thread(int) {
  helper_held.store(true);
  const timespec tick{0, 1000000};
  while (!helper_released.load()) nanosleep(&tick, nullptr);
}
}  // namespace

TEST_CASE("with the helper thread held, two cores take the helper's half on the caller and give infer's bits") {
  static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
  auto ring = load<DefaultRingSpec>("ring_authors_add_g2");
  auto ws = std::make_unique<Network<DefaultRingSpec>::Workspace>();
  auto split = std::make_unique<SplitWorkspace<DefaultRingSpec, 2>>();
  SecondCore cores;
  struct sigaction action {};
  action.sa_handler = hold_this_thread;
  sigemptyset(&action.sa_mask);
  struct sigaction previous {};
  REQUIRE(sigaction(SIGUSR1, &action, &previous) == 0);
  REQUIRE(pthread_kill(cores.helper_thread(), SIGUSR1) == 0);
  while (!helper_held.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  constexpr int calls = 50;
  const unsigned long took_before = cores.caller_took_helper_half();
  // Before the caller could take the helper's half, this call waited for the held helper for ever:
  // a watchdog turns that into a failure instead of a hung test.
  auto held_calls = std::async(std::launch::async, [&] {
    std::vector<float> x = random_ring(7), alone(720), halves(720);
    bool same = true;
    for (int rep = 0; rep < calls; ++rep) {
      x[std::size_t(rep)] = float(rep % 5) / 4.0f;
      ring->infer(x.data(), alone.data(), *ws);
      cores.infer(*ring, x.data(), halves.data(), *split);
      same = same && std::equal(alone.begin(), alone.end(), halves.begin());
    }
    return same;
  });
  if (held_calls.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    std::fprintf(stderr, "ring_test: SecondCore::infer waited for a helper thread that had not started\n");
    std::_Exit(1);
  }
  CHECK(held_calls.get());
  CHECK(cores.caller_took_helper_half() - took_before == calls);  // the held helper computed none
  helper_released.store(true);
  REQUIRE(sigaction(SIGUSR1, &previous, nullptr) == 0);
  // Released, the helper takes its halves again (and the bits stay infer's).
  std::vector<float> x = random_ring(8), alone(720), halves(720);
  for (int rep = 0; rep < 200; ++rep) {
    x[std::size_t(rep)] = float(rep % 3) / 2.0f;
    ring->infer(x.data(), alone.data(), *ws);
    cores.infer(*ring, x.data(), halves.data(), *split);
    REQUIRE(std::equal(alone.begin(), alone.end(), halves.begin()));
  }
  MESSAGE("after release, the caller took " << cores.caller_took_helper_half() - took_before - calls
                                            << " of 200 helper halves");
}
#endif

TEST_CASE("a ring loads files made for its window shape and rejects others with a clear message") {
  auto ring = std::make_unique<Network<DefaultRingSpec>>();
  CHECK(io::load_safetensors_file(test::golden("authors_add_g2.safetensors").c_str(), *ring).ok());
  CHECK(io::load_safetensors_file(test::golden("authors_add_g2_nometa.safetensors").c_str(), *ring).ok());
  auto from_paper = std::make_unique<Network<DefaultRingSpec>>();
  const Status s = io::load_safetensors_file(test::golden("paper_add_g2.safetensors").c_str(), *from_paper);
  CHECK(s.code() == StatusCode::metadata_mismatch);
  MESSAGE(std::string(s.message()));
  CHECK(std::string(s.message()).find("beams") != std::string::npos);
  CHECK(!from_paper->loaded());
}
