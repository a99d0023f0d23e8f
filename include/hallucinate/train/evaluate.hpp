// The paper's test figure: RMSLE on scaled values, per batch of 32, averaged over the batches;
// the network in eval mode (BatchNorm folded with the running statistics, as deployed). Beside it
// the raw-laser baseline: predict y = x.
#pragma once

#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "../network.hpp"
#include "dataset.hpp"

namespace hallucinate::train {

struct Score {
  double rmsle = 0.0;     // the network
  double baseline = 0.0;  // y = x
  int samples = 0;
};

inline double batch_rmsle(const float* yhat, const float* y, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::log(static_cast<double>(yhat[i]) + 1.0) - std::log(static_cast<double>(y[i]) + 1.0);
    s += d * d;
  }
  return std::sqrt(s / static_cast<double>(n));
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
  for (int b = 0; b < batches; ++b) {
    const int first = b * batch, n = std::min(batch, data.count - first);
    const std::size_t at = static_cast<std::size_t>(first) * beams, len = static_cast<std::size_t>(n) * beams;
    s.rmsle += batch_rmsle(yhat.data() + at, data.y.data() + at, len);
    s.baseline += batch_rmsle(data.x.data() + at, data.y.data() + at, len);
  }
  s.rmsle /= batches;
  s.baseline /= batches;
  return s;
}

}  // namespace hallucinate::train
