// The distributional heads (head.hpp) against PyTorch's (python/hallucinate_ref/heads.py), beam by
// beam: the decoded belief (location, scale, weight per component), the median infer gives, the
// quantiles, probability_within and spread; in metres; through infer_part (split.hpp) and the ring.
// Goldens from python/make_head_goldens.py.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ratio>
#include <string>
#include <utility>
#include <vector>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"

using namespace hallucinate;

namespace {

using half = std::ratio<1, 2>;
using one = std::ratio<1>;
using two = std::ratio<2>;

// A head golden: the io file's tensors by name, and its levels and distances.
struct HeadGolden {
  std::vector<unsigned char> bytes;
  io::SafetensorsView file;
  std::vector<double> levels, distances;
  test::Matrix get(const std::string& name) const { return test::tensor(file, name.c_str()); }
};

std::vector<double> numbers(const io::SafetensorsView& file, const char* key) {
  char text[256];
  std::size_t length = 0;
  REQUIRE(file.metadata(key, text, sizeof text, length));
  std::vector<double> v;
  const std::string s(text, length);
  for (std::size_t at = 0; at <= s.size();) {
    std::size_t end = s.find(',', at);
    if (end == std::string::npos) end = s.size();
    v.push_back(std::stod(s.substr(at, end - at)));
    at = end + 1;
  }
  return v;
}

std::unique_ptr<HeadGolden> load_golden(const std::string& config) {
  auto g = std::make_unique<HeadGolden>();
  g->bytes = test::read_file(test::golden(config + ".io.safetensors"));
  REQUIRE(g->file.open(g->bytes.data(), g->bytes.size()).ok());
  g->levels = numbers(g->file, "levels");
  g->distances = numbers(g->file, "distances");
  REQUIRE(g->levels.size() == 5);
  REQUIRE(g->distances.size() == 4);
  return g;
}

template <class S>
std::unique_ptr<Network<S>> load_net(const std::string& config) {
  auto net = std::make_unique<Network<S>>();
  const Status s = io::load_safetensors_file(test::golden(config + ".safetensors").c_str(), *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  return net;
}

// PyTorch's belief of one scan, from the golden (float32 values, held in double).
struct GoldenBelief {
  std::vector<test::Matrix> location, scale, weight;
  int row = 0;
  // The least and the most mixture CDF F(r) on beam t of any belief whose every location, scale and
  // weight is within tau of this one's (each component's cdf is monotone in its location and, for a
  // fixed location, in its scale, so the extremes are at the corners).
  std::pair<double, double> mixture_cdf_bounds(int t, double r, double tau) const {
    double lo = 0, hi = 0;
    for (std::size_t k = 0; k < location.size(); ++k) {
      const double mu = location[k].row(row)[t], b = scale[k].row(row)[t], w = weight[k].row(row)[t];
      double f_lo = 1, f_hi = 0;
      for (const double m : {mu - tau, mu + tau})
        for (const double c : {std::max(b - tau, 1e-300), b + tau}) {
          const double z = (r - m) / c, f = z < 0 ? 0.5 * std::exp(z) : 1 - 0.5 * std::exp(-z);
          f_lo = std::min(f_lo, f);
          f_hi = std::max(f_hi, f);
        }
      lo += std::max(w - tau, 0.0) * f_lo;
      hi += std::min(w + tau, 1.0) * f_hi;
    }
    return {lo, hi};
  }
  // The same for the belief's P(true range < r), the mixture conditioned on [0, 1] (scaled):
  // (F(r) - F(0)) / (F(1) - F(0)), each mass bounded by the bounds of its two ends.
  std::pair<double, double> cdf_bounds(int t, double r, double tau) const {
    const auto f0 = mixture_cdf_bounds(t, 0.0, tau), fr = mixture_cdf_bounds(t, r, tau), f1 = mixture_cdf_bounds(t, 1.0, tau);
    const double below_lo = std::max(fr.first - f0.second, 0.0), below_hi = fr.second - f0.first;
    const double all_lo = f1.first - f0.second, all_hi = f1.second - f0.first;
    if (!(all_lo > 0)) return {0.0, 1.0};
    return {below_lo / all_hi, std::min(below_hi / all_lo, 1.0)};
  }
};

// The belief is checked within 1e-5 of PyTorch's, and so is every value derived from it (quantile,
// probability_within) on all but the rare ill-conditioned beam. There the value is checked to be
// what PyTorch's function gives for SOME belief within 1e-5 of PyTorch's: a mixture's median between
// two far hypotheses of almost equal weight moves by dw / density for a weight change dw of float32
// rounding, a steep cdf's probability by density * dmu, and PyTorch's own float32 run is then as far
// from its float64 run (reported).
constexpr double tolerance = 1e-5;
struct Dual {
  double worst = 0;  // max abs difference from PyTorch, every beam
  int count = 0;     // beams compared
  int other = 0;     // of them, checked through the belief
  int failed = 0;    // within the tolerance neither directly nor through the belief
  // On the beams checked through the belief: PyTorch float32 and this float32 against float64.
  double pytorch_far = 0, ours_far = 0;
  bool close(double got, double want, double exact) {
    const double d = std::fabs(got - want);
    worst = std::max(worst, d);
    ++count;
    if (d <= tolerance) return true;
    ++other;
    pytorch_far = std::max(pytorch_far, std::fabs(want - exact));
    ours_far = std::max(ours_far, std::fabs(got - exact));
    return false;
  }
  void quantile(const GoldenBelief& g, int t, double a, double got, double want, double exact) {
    if (close(got, want, exact)) return;
    const auto [lo, hi] = g.cdf_bounds(t, got, tolerance);
    failed += !(lo <= a && a <= hi);
  }
  void within(const GoldenBelief& g, int t, double distance, double got, double want, double exact) {
    if (close(got, want, exact)) return;
    const auto [lo, hi] = g.cdf_bounds(t, distance, tolerance);
    failed += !(lo <= got && got <= hi);
  }
};

struct Errors {
  double belief = 0, spread = 0, split = 0;
  Dual median, quantile, within, metres;
  double head_only = 0;  // head.hpp's functions on PyTorch's own belief against PyTorch's
  int beams = 0;
};

void worse(double& e, double got, double want) { e = std::max(e, std::fabs(got - want)); }

template <class T, std::size_t N>
void copy_row(const test::Matrix& m, int r, std::array<T, N>& out) {
  REQUIRE(m.cols == int(N));
  for (std::size_t t = 0; t < N; ++t) out[t] = static_cast<T>(m.row(r)[t]);
}

// Parts 0 .. Parts - 1 of one inference on this thread.
template <int Parts, class S, int... p>
void all_parts(const Network<S>& net, const typename S::scalar* in, typename S::scalar* out,
               SplitWorkspace<S, Parts>& split, std::integer_sequence<int, p...>) {
  (infer_part<p, Parts>(net, in, typename S::scalar(1), out, typename S::scalar(1), split), ...);
}

std::string describe(const char* what, const Dual& d) {
  char text[240];
  std::snprintf(text, sizeof text, "%s %.3g (%d of %d through the belief; there vs float64: PyTorch %.3g, ours %.3g)",
                what, d.worst, d.other, d.count, d.pytorch_far, d.ours_far);
  return text;
}

template <class S>
Errors compare_with_pytorch(const std::string& config, int min_rows = 20) {
  using Net = Network<S>;
  using T = typename S::scalar;
  constexpr int N = S::beams, K = S::head::components;
  static_assert(Net::distribution, "a head golden needs a distributional spec");
  auto net = load_net<S>(config);
  auto ws = std::make_unique<typename Net::Workspace>();
  auto split = std::make_unique<SplitWorkspace<S, 2>>();
  auto belief = std::make_unique<typename Net::Belief>();
  auto metres = std::make_unique<typename Net::Belief>();
  auto theirs = std::make_unique<typename Net::Belief>();  // PyTorch's belief, in the scalar type
  const auto g = load_golden(config);
  const test::Matrix inputs = g->get("inputs"), median = g->get("outputs"), median_exact = g->get("outputs_exact"),
                     spread_want = g->get("spread");
  GoldenBelief gb;
  for (int k = 0; k < K; ++k) {
    gb.location.push_back(g->get("location_" + std::to_string(k)));
    gb.scale.push_back(g->get("scale_" + std::to_string(k)));
    gb.weight.push_back(g->get("weight_" + std::to_string(k)));
  }
  std::vector<test::Matrix> q_want, q_exact, w_want, w_exact;
  for (std::size_t j = 0; j < g->levels.size(); ++j) {
    q_want.push_back(g->get("quantile_" + std::to_string(j)));
    q_exact.push_back(g->get("quantile_" + std::to_string(j) + "_exact"));
  }
  for (std::size_t j = 0; j < g->distances.size(); ++j) {
    w_want.push_back(g->get("within_" + std::to_string(j)));
    w_exact.push_back(g->get("within_" + std::to_string(j) + "_exact"));
  }
  REQUIRE(inputs.rows >= min_rows);
  const T s = net->max_range();
  Errors e;
  for (int r = 0; r < inputs.rows; ++r) {
    gb.row = r;
    typename Net::Scan in{}, in_metres{}, out{}, parts{}, got{};
    copy_row(inputs, r, in);
    for (int t = 0; t < N; ++t) in_metres[std::size_t(t)] = in[std::size_t(t)] * s;
    net->infer_belief(in.data(), *belief, *ws);
    for (std::size_t k = 0; k < std::size_t(K); ++k) {
      copy_row(gb.location[k], r, theirs->location[k]);
      copy_row(gb.scale[k], r, theirs->scale[k]);
      copy_row(gb.weight[k], r, theirs->weight[k]);
      for (int t = 0; t < N; ++t) {
        const std::size_t i = std::size_t(t);
        worse(e.belief, belief->location[k][i], theirs->location[k][i]);
        worse(e.belief, belief->scale[k][i], theirs->scale[k][i]);
        worse(e.belief, belief->weight[k][i], theirs->weight[k][i]);
      }
    }
    net->infer(in, out, *ws);
    all_parts<2>(*net, in.data(), parts.data(), *split, std::make_integer_sequence<int, 2>{});
    for (int t = 0; t < N; ++t) {
      const std::size_t i = std::size_t(t);
      e.median.quantile(gb, t, 0.5, out[i], median.row(r)[t], median_exact.row(r)[t]);
      worse(e.split, parts[i], out[i]);  // bits: 0 unless the parts differ from infer
    }
    net->hallucinate_belief(in_metres.data(), *metres, *ws);
    for (std::size_t j = 0; j < g->levels.size(); ++j) {
      const T a = T(g->levels[j]);
      quantile(*belief, a, got.data());
      for (int t = 0; t < N; ++t)
        e.quantile.quantile(gb, t, double(a), got[std::size_t(t)], q_want[j].row(r)[t], q_exact[j].row(r)[t]);
      quantile(*theirs, a, got.data());
      for (int t = 0; t < N; ++t) worse(e.head_only, got[std::size_t(t)], q_want[j].row(r)[t]);
      net->hallucinate_at_risk(in_metres.data(), a, got.data(), *ws);
      for (int t = 0; t < N; ++t)
        e.metres.quantile(gb, t, double(a), got[std::size_t(t)] / s, q_want[j].row(r)[t], q_exact[j].row(r)[t]);
    }
    for (std::size_t j = 0; j < g->distances.size(); ++j) {
      const T d = T(g->distances[j]);
      probability_within(*belief, d, got.data());
      for (int t = 0; t < N; ++t)
        e.within.within(gb, t, double(d), got[std::size_t(t)], w_want[j].row(r)[t], w_exact[j].row(r)[t]);
      probability_within(*theirs, d, got.data());
      for (int t = 0; t < N; ++t) worse(e.head_only, got[std::size_t(t)], w_want[j].row(r)[t]);
      probability_within(*metres, d * s, got.data());
      for (int t = 0; t < N; ++t)
        e.metres.within(gb, t, double(d), got[std::size_t(t)], w_want[j].row(r)[t], w_exact[j].row(r)[t]);
    }
    spread(*belief, got.data());
    for (int t = 0; t < N; ++t) worse(e.spread, got[std::size_t(t)], spread_want.row(r)[t]);
    spread(*theirs, got.data());
    for (int t = 0; t < N; ++t) worse(e.head_only, got[std::size_t(t)], spread_want.row(r)[t]);
    spread(*metres, got.data());
    for (int t = 0; t < N; ++t) worse(e.spread, got[std::size_t(t)] / s, spread_want.row(r)[t]);
    e.beams += N;
  }
  MESSAGE(config << " (" << e.beams << " beams), max abs diff from PyTorch: belief " << e.belief << "; "
                 << describe("median", e.median) << "; " << describe("quantiles", e.quantile) << "; "
                 << describe("probability_within", e.within) << "; spread " << e.spread << "; "
                 << describe("in metres (scaled back)", e.metres) << "; head.hpp on PyTorch's belief "
                 << e.head_only << "; 2 parts vs infer " << e.split);
  return e;
}

template <class S>
void check_float(const std::string& config, int min_rows = 20) {
  const Errors e = compare_with_pytorch<S>(config, min_rows);
  CHECK(e.belief <= tolerance);
  CHECK(e.spread <= tolerance);
  CHECK(e.head_only <= tolerance);
  CHECK(e.split == 0);
  for (const Dual* d : {&e.median, &e.quantile, &e.within, &e.metres}) {
    CHECK(d->failed == 0);
    // Through the belief is for the rare ill-conditioned beam, not a way round a systematic error.
    CHECK(d->other * 100 <= d->count);
  }
  // One Laplace has one mode and no weights: its quantile is well conditioned on every beam.
  if (S::head::components == 1) CHECK(e.quantile.other + e.median.other == 0);
}

}  // namespace

TEST_CASE("a Laplace head matches PyTorch within 1e-5: belief, median, quantiles, probability_within, spread") {
  check_float<LaplaceSpec>("head_laplace_authors_add_g2");
  check_float<AuthorsSpec<Skip::none, LaplaceHead<half>>>("head_laplace_authors_none_g1_2");
}

TEST_CASE("a mixture of 2 and of 3 Laplace components matches PyTorch within 1e-5") {
  check_float<MixtureSpec>("head_mixture2_authors_add_g2");
  check_float<PaperSpec<Skip::add, LaplaceMixtureHead<3, one>>>("head_mixture3_paper_add_g1");
}

TEST_CASE("a mixture in double precision matches PyTorch float64 within 1e-10 (53 bisection steps)") {
  const Errors e = compare_with_pytorch<AuthorsSpec<Skip::add, LaplaceMixtureHead<2, two>, double>>(
      "head_mixture2_authors_add_g2_f64");
  for (const double d : {e.belief, e.spread, e.head_only, e.median.worst, e.quantile.worst, e.within.worst,
                         e.metres.worst})
    CHECK(d <= 1e-10);
}

TEST_CASE("a ring of 720 beams with a mixture head matches PyTorch on the unrolled ring within 1e-5") {
  check_float<Ring<MixtureSpec, 720>>("ring_head_mixture2", 6);
}

TEST_CASE("a bare state_dict of a Laplace model loads into the user's spec and matches PyTorch") {
  check_float<LaplaceSpec>("head_laplace_nometa");
}

TEST_CASE("the wrong head exponent gives a different belief (the test can fail)") {
  // The same bare weights read with gamma 1 instead of 2: the locations differ far above the tolerance.
  const Errors wrong_gamma = compare_with_pytorch<AuthorsSpec<Skip::add, LaplaceHead<one>>>("head_laplace_nometa");
  CHECK(wrong_gamma.belief > 1e-2);
  CHECK(wrong_gamma.quantile.worst > 1e-2);
  CHECK(wrong_gamma.quantile.failed > 100);
}
