// The paper's test figure: RMSLE on scaled values, per batch of 32, averaged over the batches;
// the network in eval mode (BatchNorm folded with the running statistics, as deployed). Beside it
// the raw-laser baseline: predict y = x. A distributional head's figure is its median's (what
// Network::infer outputs). Then the figures of the other losses and the calibration of the ranges
// r_a a robot would use (evaluate_belief, evaluate_point).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "../head.hpp"
#include "../network.hpp"
#include "dataset.hpp"
#include "losses.hpp"

namespace hallucinate::train {

struct Score {
  double rmsle = 0.0;     // the network
  double baseline = 0.0;  // y = x
  int samples = 0;
  double loss = NAN;      // the trained loss's figure in eval mode (Trainer::validate): rmsle, nll or pinball
};

// Over the labelled beams (y not NaN, dataset.hpp's label mask); NaN when there is none.
inline double batch_rmsle(const float* yhat, const float* y, std::size_t n) {
  double s = 0.0;
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(y[i])) continue;
    const double d = std::log(static_cast<double>(yhat[i]) + 1.0) - std::log(static_cast<double>(y[i]) + 1.0);
    s += d * d;
    ++labelled;
  }
  return labelled ? std::sqrt(s / static_cast<double>(labelled)) : NAN;
}

template <class S>
Score evaluate(const Network<S>& net, const Dataset<float>& data, int threads = 2, int batch = 32) {
  static_assert(std::is_same<typename S::scalar, float>::value, "evaluate: float networks");
  const int beams = S::beams;
  const int batches = (data.count + batch - 1) / batch;
  std::vector<float> yhat(static_cast<std::size_t>(data.count) * beams);
  auto work = [&](int t) {
    auto ws = std::make_unique<typename Network<S>::Workspace>();
    for (int i = t; i < data.count; i += threads)
      net.infer(data.scan(i), yhat.data() + static_cast<std::size_t>(i) * beams, *ws);
  };
  std::vector<std::thread> team;
  for (int t = 1; t < threads; ++t) team.emplace_back(work, t);
  work(0);
  for (auto& th : team) th.join();
  Score s;
  s.samples = data.count;
  int scored = 0;  // batches with a labelled beam
  for (int b = 0; b < batches; ++b) {
    const int first = b * batch, n = std::min(batch, data.count - first);
    const std::size_t at = static_cast<std::size_t>(first) * beams, len = static_cast<std::size_t>(n) * beams;
    const float* y = data.y.data() + at;
    if (std::none_of(y, y + len, [](float v) { return !std::isnan(v); })) continue;  // no labelled beam
    s.rmsle += batch_rmsle(yhat.data() + at, y, len);
    s.baseline += batch_rmsle(data.x.data() + at, data.y.data() + at, len);
    ++scored;
  }
  s.rmsle /= scored;  // NaN when no beam is labelled
  s.baseline /= scored;
  return s;
}

// Calibration: for each level, the fraction of beams whose true range is nearer than the range the
// network gives for it (a distributional head's quantile at that belief level: a caller reading a
// file's risk calibration passes the levels it maps the asked ones to; a point model's output, whose
// level is the pinball q it was trained at). A calibrated model has
// fraction a. Counted over all beams, over the beams with a hidden obstacle (the laser reads more
// than hidden_margin_m beyond the truth: the navigation benchmark's near_miss_margin,
// tools/navbench/rules.hpp) and over the hidden beams whose truth is within near_range_m (its
// near_miss_range: the beams its near-miss rate counts).
inline constexpr double hidden_margin_m = 0.2, near_range_m = 1.5;
enum BeamGroup { all_beams = 0, hidden_beams = 1, near_hidden_beams = 2, beam_groups = 3 };
inline const char* group_name(int g) noexcept { return g == 0 ? "all" : g == 1 ? "hidden" : "near_hidden"; }

struct Calibration {
  std::vector<double> levels;
  std::array<std::vector<long long>, beam_groups> below;  // [group][level]: truth nearer than r_a
  std::array<long long, beam_groups> beams{};
  double loss_sum = 0.0;  // NLL (distributional) or pinball at levels[0] (point), summed over all beams

  explicit Calibration(std::vector<double> a = {}) : levels(std::move(a)) {
    for (auto& b : below) b.assign(levels.size(), 0);
  }
  double fraction(int group, std::size_t level) const {
    return beams[group] ? double(below[group][level]) / double(beams[group]) : NAN;
  }
  double mean_loss() const { return beams[all_beams] ? loss_sum / double(beams[all_beams]) : NAN; }
  void add(const Calibration& o) {
    for (int g = 0; g < beam_groups; ++g) {
      beams[g] += o.beams[g];
      for (std::size_t j = 0; j < levels.size(); ++j) below[g][j] += o.below[g][j];
    }
    loss_sum += o.loss_sum;
  }
};

// The levels 0.001, 0.002, ..., 0.009, then 0.01, 0.02, ..., 0.99: the finer start lets a
// recalibration read which model level covers 1 % (tools/train/recalibration_study.py).
inline std::vector<double> calibration_grid() {
  std::vector<double> a;
  for (int j = 1; j <= 9; ++j) a.push_back(j / 1000.0);
  for (int j = 1; j <= 99; ++j) a.push_back(j / 100.0);
  return a;
}

namespace detail {
// Which groups beam (x, y) (scaled) belongs to.
inline std::array<bool, beam_groups> groups_of(double x, double y, double max_range) {
  const bool hidden = (x - y) * max_range > hidden_margin_m;
  return {true, hidden, hidden && y * max_range < near_range_m};
}
template <class Work>
Calibration over_samples(const std::vector<double>& levels, int threads, Work&& work) {
  std::vector<Calibration> parts(static_cast<std::size_t>(threads), Calibration(levels));
  std::vector<std::thread> team;
  for (int t = 1; t < threads; ++t) team.emplace_back([&, t] { work(t, parts[std::size_t(t)]); });
  work(0, parts[0]);
  for (auto& th : team) th.join();
  Calibration c(levels);
  for (const Calibration& p : parts) c.add(p);  // thread order: the same sums for a given thread count
  return c;
}
}  // namespace detail

// A distributional head: NLL (loss_sum; with truncated_nll, under the belief conditioned on [0, 1])
// and, for each level a, the beams whose truth y is nearer than r_a. y < r_a is counted as F(y) < a (F
// the belief's CDF, increasing), one CDF per beam instead of a quantile bisection per level; r_a is
// clamped to [0, 1], so a truth at the maximum range (y = 1) is never nearer. train_calibration_test
// checks this count against hallucinate::quantile's r_a.
template <class S>
Calibration evaluate_belief(const Network<S>& net, const Dataset<float>& data, const std::vector<double>& levels,
                            double max_range, int threads = 2, bool truncated_nll = false) {
  static_assert(is_distribution_head<typename S::head>, "evaluate_belief: a distributional head");
  const int beams = S::beams;
  return detail::over_samples(levels, threads, [&](int t, Calibration& c) {
    auto ws = std::make_unique<typename Network<S>::Workspace>();
    auto belief = std::make_unique<typename Network<S>::Belief>();
    for (int s = t; s < data.count; s += threads) {
      net.infer_belief(data.scan(s), *belief, *ws);
      const float* x = data.scan(s);
      const float* y = data.truth(s);
      for (int i = 0; i < beams; ++i) {
        if (std::isnan(y[i])) continue;  // unlabelled
        const auto in = detail::groups_of(x[i], y[i], max_range);
        const double u = static_cast<double>(cumulative(*belief, i, y[i]));
        c.loss_sum += belief_nll(*belief, i, static_cast<double>(y[i]), truncated_nll);
        for (int g = 0; g < beam_groups; ++g) {
          if (!in[g]) continue;
          ++c.beams[g];
          if (!(y[i] < 1.0f)) continue;
          for (std::size_t j = 0; j < levels.size(); ++j) c.below[g][j] += u < levels[j];
        }
      }
    }
  });
}

// A point model: the one level q it was trained at (pinball; 0.5 for an RMSLE model is only a
// label): beams whose truth is nearer than the output, and the pinball loss at q (loss_sum).
template <class S>
Calibration evaluate_point(const Network<S>& net, const Dataset<float>& data, double q, double max_range,
                           int threads = 2) {
  const int beams = S::beams;
  return detail::over_samples({q}, threads, [&](int t, Calibration& c) {
    auto ws = std::make_unique<typename Network<S>::Workspace>();
    std::vector<float> out(static_cast<std::size_t>(beams));
    for (int s = t; s < data.count; s += threads) {
      net.infer(data.scan(s), out.data(), *ws);
      const float* x = data.scan(s);
      const float* y = data.truth(s);
      for (int i = 0; i < beams; ++i) {
        if (std::isnan(y[i])) continue;  // unlabelled
        const auto in = detail::groups_of(x[i], y[i], max_range);
        c.loss_sum += static_cast<double>(pinball(y[i], out[std::size_t(i)], static_cast<float>(q), static_cast<float*>(nullptr)));
        for (int g = 0; g < beam_groups; ++g) {
          if (!in[g]) continue;
          ++c.beams[g];
          c.below[g][0] += y[i] < out[std::size_t(i)];
        }
      }
    }
  });
}

}  // namespace hallucinate::train
