// Two rows on the same scenarios: how much a rate differs (collisions of the blocked scenarios, false
// blocks of the goals the truth reaches) and how sure that difference is. Both rows meet the same
// scenarios, so each scenario's own difficulty cancels in its difference, and the standard error of
// the mean difference is far smaller than that of two rates drawn apart (docs/navigation.md, "How
// precise the figures are").
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace hallucinate::navbench {

struct PairedDifference {
  int count = 0;           // scenarios compared
  int only_a = 0;          // scenarios where the event happens to a and not to b
  int only_b = 0;          // and the other way round
  double difference = 0;   // rate of a minus rate of b (a fraction)
  double standard_error = 0;  // of that difference, from the per-scenario differences (0 below two scenarios)
};

// a[i], b[i]: whether the event happened in scenario i to each row (0 or 1); the same scenarios, in
// the same order.
inline PairedDifference paired_difference(const std::vector<int>& a, const std::vector<int>& b) {
  PairedDifference p;
  const std::size_t n = a.size() < b.size() ? a.size() : b.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.only_a += a[i] != 0 && b[i] == 0;
    p.only_b += b[i] != 0 && a[i] == 0;
  }
  p.count = static_cast<int>(n);
  if (n == 0) return p;
  const double mean = double(p.only_a - p.only_b) / double(n);
  p.difference = mean;
  if (n < 2) return p;
  // Each difference is -1, 0 or 1: the mean of their squares is the share that differ at all.
  const double mean_square = double(p.only_a + p.only_b) / double(n);
  const double sample_variance = (mean_square - mean * mean) * double(n) / double(n - 1);
  p.standard_error = std::sqrt((sample_variance > 0 ? sample_variance : 0) / double(n));
  return p;
}

}  // namespace hallucinate::navbench
