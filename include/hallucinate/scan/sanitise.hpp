// Sanitising: what each raw reading (NaN, +-inf, sentinels, out of limits) means, per REP 117, and
// the network's scaled input for it. Presets: rep117() (default) and authors_training().
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "../select.hpp"
#include "../status.hpp"
#include "view.hpp"

namespace hallucinate::scan {

// What the laser said about one beam.
enum class BeamState : std::uint8_t {
  valid,      // a range the laser measured
  too_far,    // +inf or >= range_max: no return within range
  too_close,  // -inf or < range_min: something is right here
  invalid,    // NaN
  sentinel,   // a driver's "no return" code the user named (81.91, 50.0, ...)
};

// How the network is told about a beam without a usable range.
enum class Reading : std::uint8_t {
  no_return,  // free up to the model's max range s (scaled 1), as the training data had it
  too_close,  // an obstacle at the robot (scaled 0)
};

struct SanitiseCounts {
  int valid = 0, too_far = 0, too_close = 0, invalid = 0, sentinel = 0;

  int total() const noexcept { return valid + too_far + too_close + invalid + sentinel; }
  void add(BeamState s) noexcept {
    valid += s == BeamState::valid;
    too_far += s == BeamState::too_far;
    too_close += s == BeamState::too_close;
    invalid += s == BeamState::invalid;
    sentinel += s == BeamState::sentinel;
  }
  SanitiseCounts& operator+=(const SanitiseCounts& o) noexcept {
    valid += o.valid, too_far += o.too_far, too_close += o.too_close, invalid += o.invalid,
        sentinel += o.sentinel;
    return *this;
  }
};

struct Sanitising {
  static constexpr int max_sentinels = 8;

  Reading nan = Reading::no_return;              // NaN: REP 117 "invalid"; default: no return
  Reading below_range_min = Reading::too_close;  // -inf and r < range_min
  bool range_limits = true;                      // false: range_min / range_max are not applied
  std::array<float, max_sentinels> sentinels{};  // readings that mean "no return" for this driver
  int sentinel_count = 0;
  float sentinel_tolerance = 5e-4f;  // [m] logs print ranges with 2-3 decimals

  // Names a sentinel; past max_sentinels the count still grows so that check() reports it.
  Sanitising& no_return_at(float value) noexcept {
    if (sentinel_count >= 0 && sentinel_count < max_sentinels)
      sentinels[static_cast<std::size_t>(sentinel_count)] = value;
    ++sentinel_count;
    return *this;
  }

  // REP 117: NaN -> no return, +inf and >= range_max -> no return, -inf and < range_min -> too close.
  static Sanitising rep117() noexcept { return Sanitising{}; }
  // The authors' training data: only NaN and +inf were replaced (by s = 30 m); every finite value
  // went in as it was (clamped to [0, s] by the network), -inf as 0. The shipped model saw exactly this.
  static Sanitising authors_training() noexcept {
    Sanitising s;
    s.range_limits = false;
    return s;
  }

  Status check() const noexcept {
    if (sentinel_count < 0 || sentinel_count > max_sentinels)
      return Status::error(StatusCode::bad_argument, "sanitising: %d sentinels named, at most %d", sentinel_count,
                           max_sentinels);
    for (int i = 0; i < sentinel_count; ++i) {
      if (!std::isfinite(sentinels[static_cast<std::size_t>(i)]))
        return Status::error(StatusCode::bad_argument,
                             "sanitising: sentinel %d is not finite (NaN and inf have their own rules)", i);
    }
    if (!(sentinel_tolerance >= 0.0f) || !std::isfinite(sentinel_tolerance))
      return Status::error(StatusCode::bad_argument, "sanitising: sentinel_tolerance must be finite and >= 0");
    return Status::success();
  }

  bool is_sentinel(double r) const noexcept {
    bool hit = false;
    for (int i = 0; i < sentinel_count && i < max_sentinels; ++i)
      hit = hit | (std::fabs(r - double(sentinels[static_cast<std::size_t>(i)])) <= double(sentinel_tolerance));  // no short circuit
    return hit;
  }
};

namespace detail {
// The rules for `count` readings, without a branch on the data: every rule is evaluated for every
// beam and the first that applies (NaN, sentinel, too close, too far, valid) picks the state and the
// value, so the loop vectorises and a scan full of NaN costs what a clean one does. Every value
// assigned is finite: no NaN reaches the network.
template <bool Sentinels, class R, class T>
SanitiseCounts sanitise_all(const R* ranges, int count, const Sanitising& s, double range_min, double range_max,
                            T inv_max_range, T* scaled, BeamState* states) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double largest = static_cast<double>(std::numeric_limits<T>::max());
  const double lo = s.range_limits ? range_min : -inf, hi = s.range_limits ? range_max : inf;
  const T nan_value = s.nan == Reading::no_return ? T(1) : T(0);
  const T near_value = s.below_range_min == Reading::too_close ? T(0) : T(1);
  int valid = 0, too_far = 0, too_close = 0, invalid = 0, sentinel = 0;
  for (int k = 0; k < count; ++k) {
    const double d = static_cast<double>(ranges[k]);
    // Bitwise operators, not || and &&: no short circuit, so no branch.
    const bool is_nan = d != d;
    const bool is_sentinel = (!is_nan) & (Sentinels && s.is_sentinel(d));
    const bool special = is_nan | is_sentinel;
    const bool below = (!special) & ((d < lo) | (d == -inf));  // NaN compares false everywhere
    const bool far = (!special) & (!below) & (d >= hi);          // +inf is >= any limit
    // Every beam is converted, so huge doubles are first held at T's largest value (the conversion of
    // a value beyond it is undefined); such beams end up at 1 (or as too far) either way.
    // select (select.hpp), not ternaries: GCC made some of these jumps, and a scan of too-close
    // readings took other instructions than a clean one (front_end_..._instruction_count test).
    using hallucinate::detail::select;
    const double held = select(d < -largest, -largest, select(d < largest, d, largest));  // NaN -> largest
    T v = static_cast<T>(held) * inv_max_range;
    v = select(v < T(0), T(0), v);
    v = select(v > T(1), T(1), v);
    v = select(far, T(1), v);
    v = select(below, near_value, v);
    v = select(is_sentinel, T(1), v);
    scaled[k] = select(is_nan, nan_value, v);
    const int state = far * int(BeamState::too_far) + below * int(BeamState::too_close) +
                      is_nan * int(BeamState::invalid) + is_sentinel * int(BeamState::sentinel);
    states[k] = static_cast<BeamState>(state);
    valid += !(special | below | far);
    too_far += far;
    too_close += below;
    invalid += is_nan;
    sentinel += is_sentinel;
  }
  SanitiseCounts c;
  c.valid = valid, c.too_far = too_far, c.too_close = too_close, c.invalid = invalid, c.sentinel = sentinel;
  return c;
}

// Without named sentinels the sentinel test compiles away.
template <class R, class T>
SanitiseCounts sanitise_n(const R* ranges, int count, const Sanitising& s, double range_min, double range_max,
                          T inv_max_range, T* scaled, BeamState* states) noexcept {
  if (s.sentinel_count == 0)
    return sanitise_all<false>(ranges, count, s, range_min, range_max, inv_max_range, scaled, states);
  return sanitise_all<true>(ranges, count, s, range_min, range_max, inv_max_range, scaled, states);
}
}  // namespace detail

// One reading: its state, and in `scaled` the network input in [0, 1] (range / max_range).
template <class R, class T>
BeamState sanitise_beam(R r, const Sanitising& s, double range_min, double range_max, T inv_max_range,
                        T& scaled) noexcept {
  BeamState state = BeamState::valid;
  detail::sanitise_n(&r, 1, s, range_min, range_max, inv_max_range, &scaled, &state);
  return state;
}

// A whole scan: scaled[k] and states[k] for every beam, and the counts.
template <class R, class T>
SanitiseCounts sanitise(const R* ranges, const ScanGeometry& g, const Sanitising& s, T max_range, T* scaled,
                        BeamState* states) noexcept {
  return detail::sanitise_n(ranges, g.count, s, double(g.range_min), double(g.range_max), T(1) / max_range, scaled,
                            states);
}

}  // namespace hallucinate::scan
