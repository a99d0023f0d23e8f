// The training loop: PyTorch's default initialisation, epochs of shuffled, augmented mini-batches
// through Backprop and Adam, validation with the deployed (folded) network, checkpoints.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "../io/load.hpp"
#include "adam.hpp"
#include "augment.hpp"
#include "backprop.hpp"
#include "dataset.hpp"
#include "evaluate.hpp"
#include "parameters.hpp"
#include "schedule.hpp"
#include "state_dict.hpp"

namespace hallucinate::train {

struct TrainOptions {
  int batch = 32;
  int threads = 2;
  LearningRate lr;  // schedule.hpp: the rate of each epoch
  Augmentation augmentation;
  std::uint64_t seed = 0;
  Loss loss;  // losses.hpp; automatic: the head's own (RMSLE for the point head)
  // Fine-tuning: normalise by the BatchNorm running statistics and keep them (backprop.hpp).
  bool frozen_statistics = false;
};

// PyTorch's default initialisation (kaiming_uniform with a = sqrt(5), i.e. U(+-1/sqrt(fan_in)) for
// weights and biases; fan_in = in * k for Conv1d, out * k for ConvTranspose1d, whose weight is
// [in, out, k]); BatchNorm scale 1, shift 0, running mean 0, running variance 1.
template <class S>
void init_like_pytorch(Parameters<S>& p, std::uint64_t seed) {
  using T = typename S::scalar;
  p = Parameters<S>();
  for_each_layer<S>([&](auto li) {
    constexpr int l = decltype(li)::value;
    using G = Geometry<S, l>;
    Random r(seed, 0x696e6974, static_cast<std::uint64_t>(l));
    // PyTorch's default: uniform in +-1 / sqrt(fan_in), fan_in = weight.size(1) * kernel.
    const double bound = 1.0 / std::sqrt(static_cast<double>(G::layer.torch_weight_shape(1) * G::kernel));
    for (int i = 0; i < G::weights; ++i) p.weight(l)[i] = static_cast<T>((2.0 * r.uniform() - 1.0) * bound);
    for (int o = 0; o < G::out; ++o) {
      p.bias(l)[o] = static_cast<T>((2.0 * r.uniform() - 1.0) * bound);
      p.bn_weight(l)[o] = T(1);
      p.bn_bias(l)[o] = T(0);
    }
  });
}

template <class S>
class Trainer {
 public:
  using T = typename S::scalar;
  static_assert(std::is_same<T, float>::value, "the trainer program trains float networks");

  Trainer(Parameters<S>& p, const TrainOptions& o) : p_(p), options_(o), pool_(o.threads), backprop_(p, pool_, o.batch, 1e-5, o.loss, o.frozen_statistics) {
    adam_.lr = o.lr.at(1);
    adam_.resize(p.values.size());
  }

  Adam<T>& adam() noexcept { return adam_; }
  // After the parameters were replaced (resume, fine-tune start).
  void parameters_changed() { backprop_.refresh(); }

  // One pass over the training pairs in the order of (seed, epoch); returns the mean batch loss.
  double epoch(const Dataset<T>& train, int epoch) {
    const std::vector<int> order = epoch_order(train.count, options_.seed, epoch);
    adam_.lr = options_.lr.at(epoch);
    double total = 0.0, rmsle = 0.0;
    int batches = 0;
    for (int first = 0; first < train.count; first += options_.batch) {
      const int n = std::min(options_.batch, train.count - first);
      auto fill = [&](int i, T* x, T* y) {
        const int pair = order[static_cast<std::size_t>(first + i)];
        augment(train.scan(pair), train.truth(pair), train.beams, options_.augmentation, options_.seed, epoch,
                first + i, x, y);
      };
      adam_.begin_step();
      total += backprop_.step_filled(fill, n, [&](int, std::size_t b, std::size_t e) {
        adam_.update(p_.values.data(), backprop_.gradient().data(), b, e);
      });
      rmsle += backprop_.rmsle();
      ++batches;
    }
    epoch_rmsle_ = rmsle / batches;
    return total / batches;
  }
  // The last epoch's mean batch RMSLE of the point output or a single Laplace's median (train mode;
  // NaN for a mixture, whose median the validation gives).
  double epoch_rmsle() const noexcept { return epoch_rmsle_; }

  // The deployed network: these parameters written as a state_dict and read by the inference loader.
  Status deployed(Network<S>& net, double max_range) const {
    const auto bytes = state_dict_bytes(p_, spec_metadata<S>(max_range));
    return io::load_safetensors(bytes.data(), bytes.size(), net);
  }

  // The validation figures; Score::loss is the trained loss's (by which the best epoch is chosen):
  // the RMSLE itself, the NLL (truncated or not, as trained) or the pinball loss, mean over the beams.
  Score validate(const Dataset<T>& val, double max_range) const {
    auto net = std::make_unique<Network<S>>();
    const Status s = deployed(*net, max_range);
    if (!s) return Score{NAN, NAN, 0};  // non-finite weights (a diverged run): reported as nan
    Score score = evaluate(*net, val, options_.threads);
    const Loss& loss = backprop_.loss();
    if constexpr (is_distribution_head<typename S::head>) {
      score.loss = evaluate_belief(*net, val, {}, max_range, options_.threads, loss.kind == LossKind::truncated_nll).mean_loss();
    } else {
      score.loss = loss.kind == LossKind::pinball ? evaluate_point(*net, val, loss.quantile, max_range, options_.threads).mean_loss()
                                                  : score.rmsle;
    }
    return score;
  }
  const Loss& loss() const noexcept { return backprop_.loss(); }

 private:
  Parameters<S>& p_;
  TrainOptions options_;
  WorkerPool pool_;
  Backprop<S> backprop_;
  Adam<T> adam_;
  double epoch_rmsle_ = NAN;
};

// Checkpoint: the state_dict plus Adam's moments and step count, and the loop's position (metadata).
template <class S>
Status write_checkpoint(const std::string& path, const Parameters<S>& p, const Adam<typename S::scalar>& adam,
                        Metadata meta) {
  using T = typename S::scalar;
  auto tensors = state_dict_tensors(p);
  const std::uint64_t n = adam.m.size();
  tensors.push_back({"adam.exp_avg", detail::dtype_name<T>(), {n}, detail::raw_bytes(adam.m.data(), adam.m.size())});
  tensors.push_back({"adam.exp_avg_sq", detail::dtype_name<T>(), {n}, detail::raw_bytes(adam.v.data(), adam.v.size())});
  meta["adam_steps"] = std::to_string(adam.steps);
  return write_file_atomic(path, safetensors_bytes(tensors, meta));
}

}  // namespace hallucinate::train
