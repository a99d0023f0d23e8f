// Two rows on the same scenarios: how much a rate differs (collisions of the blocked scenarios, false
// blocks of the goals the truth reaches) and how sure that difference is. Both rows meet the same
// scenarios, so each scenario's own difficulty cancels in its difference, and the standard error of
// the mean difference is smaller than that of two rates drawn apart (docs/navigation.md, "How precise
// the figures are").
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "evaluate.hpp"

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

// One row against another on the same cases (per-case tallies, results[row][geometry]), over the
// cases `counted` marks: collisions of the blocked scenarios and false blocks of the goals the truth
// reaches, row minus other. Both are properties of the scenario, the same in either row's tally.
struct PairedRates {
  PairedDifference collisions, false_blocks;
};
inline PairedRates paired_rates(const std::vector<Tally>& row, const std::vector<Tally>& other,
                                const std::vector<bool>& counted) {
  std::vector<int> ca, cb, fa, fb;
  for (std::size_t k = 0; k < row.size() && k < other.size() && k < counted.size(); ++k) {
    if (!counted[k]) continue;
    if (other[k].blocked) ca.push_back(row[k].blocked_collisions), cb.push_back(other[k].blocked_collisions);
    if (other[k].reachable) fa.push_back(row[k].false_blocks), fb.push_back(other[k].false_blocks);
  }
  return {paired_difference(ca, cb), paired_difference(fa, fb)};
}

}  // namespace hallucinate::navbench
