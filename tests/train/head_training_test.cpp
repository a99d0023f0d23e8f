// Training the distributional heads end to end, in C++ only: 500 NLL steps on a small synthetic
// dataset lower the (eval-mode) NLL and move the calibration of r_a toward nominal (a Laplace head
// from a too narrow start, a mixture from a too wide one); a model started from a point model (train/init.hpp) gives
// the point model's output as its median; evaluate_belief's count of "truth nearer than r_a" (by the
// CDF at the truth) equals the count against hallucinate::quantile's r_a.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <vector>

#include <hallucinate/io/load.hpp>
#include <hallucinate/train/adam.hpp>
#include <hallucinate/train/augment.hpp>
#include <hallucinate/train/backprop.hpp>
#include <hallucinate/train/evaluate.hpp>
#include <hallucinate/train/init.hpp>
#include <hallucinate/train/state_dict.hpp>
#include <hallucinate/train/trainer.hpp>

namespace {
using namespace hallucinate;
constexpr int N = 126;

// Rooms as scaled scans: a few walls, some open (1), and 30 % of the beams' truth shortened by a
// hidden obstacle to U(0.3, 1) of the laser's range: a spread a calibrated belief must learn.
train::Dataset<float> rooms(int count, std::uint64_t seed) {
  train::Dataset<float> d;
  d.count = count;
  d.beams = N;
  d.x.resize(static_cast<std::size_t>(count) * N);
  d.y.resize(d.x.size());
  train::Random r(seed);
  for (int s = 0; s < count; ++s) {
    float* x = d.x.data() + static_cast<std::size_t>(s) * N;
    float* y = d.y.data() + static_cast<std::size_t>(s) * N;
    int at = 0;
    while (at < N) {
      const int len = 8 + static_cast<int>(r.below(40));
      const double u = r.uniform();
      const float level = u > 0.85 ? 1.0f : static_cast<float>(0.03 + 0.4 * u);
      for (int i = at; i < std::min(N, at + len); ++i) x[i] = level;
      at += len;
    }
    for (int i = 0; i < N; ++i) y[i] = r.uniform() < 0.3 ? static_cast<float>(x[i] * (0.3 + 0.7 * r.uniform())) : x[i];
  }
  return d;
}

template <class S>
std::unique_ptr<Network<S>> deployed(const train::Parameters<S>& p) {
  auto net = std::make_unique<Network<S>>();
  const auto bytes = train::state_dict_bytes(p, train::spec_metadata<S>(30.0));
  const Status s = io::load_safetensors(bytes.data(), bytes.size(), *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  return net;
}

const std::vector<double> levels = {0.05, 0.1, 0.5};
double calibration_error(const train::Calibration& c) {
  double e = 0;
  for (std::size_t j = 0; j < levels.size(); ++j) e += std::fabs(c.fraction(train::all_beams, j) - levels[j]);
  return e;
}

// NLL steps with Adam from p; returns (NLL, calibration error) before and after, on held-out rooms.
template <class S>
void train_and_compare(train::Parameters<S>& p, int steps, double& nll0, double& nll1, double& err0, double& err1) {
  const auto data = rooms(640, 7), held_out = rooms(320, 8);
  const auto before = train::evaluate_belief(*deployed(p), held_out, levels, 30.0, 1);
  train::WorkerPool pool(1);
  train::Backprop<S> bp(p, pool, 32);
  train::Adam<float> adam;
  adam.lr = 3e-3;
  adam.resize(p.values.size());
  for (int s = 0; s < steps; ++s) {
    const int first = (s * 32) % data.count;
    adam.begin_step();
    const double loss = bp.step(data.scan(first), data.truth(first), 32, [&](int, std::size_t b, std::size_t e) {
      adam.update(p.values.data(), bp.gradient().data(), b, e);
    });
    REQUIRE(std::isfinite(loss));
  }
  const auto after = train::evaluate_belief(*deployed(p), held_out, levels, 30.0, 1);
  nll0 = before.mean_loss();
  nll1 = after.mean_loss();
  err0 = calibration_error(before);
  err1 = calibration_error(after);
  MESSAGE("NLL " << nll0 << " -> " << nll1 << ", calibration error (sum over a = 0.05, 0.1, 0.5) " << err0 << " -> " << err1);
}

// The last layer's scale channels' BatchNorm shift: softplus(shift) is the starting scale.
template <class S>
void set_scale_shift(train::Parameters<S>& p, float shift) {
  constexpr int K = S::head::components;
  for (int k = 0; k < K; ++k) p.bn_bias(S::layers - 1)[K + k] = shift;
}
}  // namespace

TEST_CASE("NLL training of the Laplace head lowers the NLL and calibrates, from a too narrow start") {
  train::Parameters<LaplaceSpec> p;
  train::init_like_pytorch(p, 4);
  set_scale_shift(p, -5.0f);  // scale about 0.007 (0.2 m): the truth misses r_a on both sides
  double nll0, nll1, err0, err1;
  train_and_compare(p, 500, nll0, nll1, err0, err1);
  CHECK(nll1 < nll0 - 0.5);
  CHECK(err1 < 0.75 * err0);
}

TEST_CASE("NLL training of the mixture head lowers the NLL and calibrates, from a too wide start") {
  train::Parameters<MixtureSpec> p;
  train::init_like_pytorch(p, 5);
  set_scale_shift(p, 1.0f);  // scales about 1.3: r_0.05 far below every truth
  double nll0, nll1, err0, err1;
  train_and_compare(p, 500, nll0, nll1, err0, err1);
  CHECK(nll1 < nll0 - 0.5);
  CHECK(err1 < 0.75 * err0);
}

// Every component starts at the point model's output. (Its median is that output only where the
// truncation to [0, 1] removes as much mass on both sides, so the locations are what is checked.)
TEST_CASE("a mixture started from a point model starts every hypothesis at the point model's output") {
  train::Parameters<DefaultSpec> point;
  train::init_like_pytorch(point, 9);
  // Train the point model a little so its running statistics and BatchNorm are not the defaults.
  const auto data = rooms(320, 11);
  {
    train::WorkerPool pool(1);
    train::Backprop<DefaultSpec> bp(point, pool, 32);
    train::Adam<float> adam;
    adam.resize(point.values.size());
    for (int s = 0; s < 10; ++s) {
      adam.begin_step();
      bp.step(data.scan(32 * s), data.truth(32 * s), 32, [&](int, std::size_t b, std::size_t e) {
        adam.update(point.values.data(), bp.gradient().data(), b, e);
      });
    }
  }
  static_assert(std::is_same<train::point_spec_t<MixtureSpec>::head, PointHead<std::ratio<2>>>::value, "");
  train::Parameters<train::point_spec_t<MixtureSpec>> as_point;
  as_point.values = point.values;
  as_point.running_mean = point.running_mean;
  as_point.running_var = point.running_var;
  as_point.batches_tracked = point.batches_tracked;
  train::Parameters<MixtureSpec> mix;
  train::init_from_point(as_point, mix);
  const auto pn = deployed(point);
  const auto mn = deployed(mix);
  auto pws = std::make_unique<Network<DefaultSpec>::Workspace>();
  auto mws = std::make_unique<Network<MixtureSpec>::Workspace>();
  auto belief = std::make_unique<Network<MixtureSpec>::Belief>();
  double worst = 0, worst_scale = 0, worst_weight = 0;
  for (int s = 0; s < 20; ++s) {
    float a[N];
    pn->infer(data.scan(s), a, *pws);
    mn->infer_belief(data.scan(s), *belief, *mws);
    for (int i = 0; i < N; ++i) {
      for (int k = 0; k < 2; ++k) {
        worst = std::max(worst, double(std::fabs(belief->location[k][i] - a[i])));
        worst_scale = std::max(worst_scale, std::fabs(belief->scale[k][i] - train::start_scale(k)));
        worst_weight = std::max(worst_weight, std::fabs(belief->weight[k][i] - 0.5));
      }
    }
  }
  CHECK(worst <= 1e-6);
  CHECK(worst_scale <= 1e-6);
  CHECK(worst_weight <= 1e-6);
}

TEST_CASE("evaluate_belief counts the beams whose truth is nearer than hallucinate::quantile's r_a") {
  train::Parameters<MixtureSpec> p;
  train::init_like_pytorch(p, 12);
  set_scale_shift(p, -3.0f);  // scales about 0.05 around locations 0.5 +- 0.3 squared: every level met
  for (int k = 0; k < 2; ++k) {
    p.bn_weight(MixtureSpec::layers - 1)[k] = 0.3f;
    p.bn_bias(MixtureSpec::layers - 1)[k] = 0.5f;
  }
  const auto data = rooms(64, 13);
  const auto net = deployed(p);
  const std::vector<double> a = {0.01, 0.05, 0.1, 0.5, 0.9};
  const auto c = train::evaluate_belief(*net, data, a, 30.0, 2);
  auto ws = std::make_unique<Network<MixtureSpec>::Workspace>();
  auto belief = std::make_unique<Network<MixtureSpec>::Belief>();
  for (std::size_t j = 0; j < a.size(); ++j) {
    long long below = 0, hidden_below = 0;
    for (int s = 0; s < data.count; ++s) {
      net->infer_belief(data.scan(s), *belief, *ws);
      float r[N];
      quantile(*belief, static_cast<float>(a[j]), r);
      for (int i = 0; i < N; ++i) {
        const bool nearer = data.truth(s)[i] < r[i];
        below += nearer;
        hidden_below += nearer && (data.scan(s)[i] - data.truth(s)[i]) * 30.0 > train::hidden_margin_m;
      }
    }
    CAPTURE(a[j]);
    CHECK(below > 0);
    // The bisection's r_a and the CDF can disagree only on a beam whose truth lies within a rounding
    // error of r_a.
    CHECK(std::llabs(below - c.below[train::all_beams][j]) <= 2);
    CHECK(std::llabs(hidden_below - c.below[train::hidden_beams][j]) <= 2);
  }
  CHECK(c.beams[train::all_beams] == 64LL * N);
}
