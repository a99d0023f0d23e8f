// The learning rate of each epoch. A constant rate keeps Adam's steps as large at the end as at the
// start, so the last epochs' validation figures jump about and the best one is partly luck; a cosine
// decay (torch.optim.lr_scheduler.CosineAnnealingLR with T_max = the run's epochs, stepped once per
// epoch) lets the run settle. A hold keeps the rate at `initial` for the first epochs and lays the
// cosine over the rest (PyTorch's SequentialLR of a ConstantLR(factor 1) and that CosineAnnealingLR):
// a run whose data keeps it copying the laser for some epochs can leave that mode at the full rate
// before the decay sets in. A pure function of the epoch, so a resumed run follows the same curve.
#pragma once

#include <cmath>

#include "../numbers.hpp"

namespace hallucinate::train {

enum class LrSchedule { constant, cosine };

struct LearningRate {
  double initial = 1e-3;
  LrSchedule schedule = LrSchedule::constant;
  double final_rate = 0.0;  // cosine: the rate the curve tends to at the end (PyTorch's eta_min)
  int epochs = 1;           // cosine: the run's epochs; T_max = epochs - hold
  int hold = 0;             // cosine: epochs at `initial` before the decay starts

  // Epochs count from 1, as the trainer prints them; epoch 1 runs at `initial`.
  double at(int epoch) const noexcept {
    if (schedule == LrSchedule::constant || epochs - hold <= 0 || epoch <= hold) return initial;
    const double done = static_cast<double>(epoch - 1 - hold) / static_cast<double>(epochs - hold);
    return final_rate + (initial - final_rate) * 0.5 * (1.0 + std::cos(pi * done));
  }
};

inline const char* schedule_name(LrSchedule s) noexcept { return s == LrSchedule::cosine ? "cosine" : "constant"; }

}  // namespace hallucinate::train
