// Fusion of a laser reading and the network's hallucinated range for the same beam: the output stays
// a LaserScan a costmap accepts, and (conservative mode) is never farther than what the laser measured.
#pragma once

#include <cstdint>

#include "../select.hpp"
#include "sanitise.hpp"

namespace hallucinate::scan {

enum class Fusion : std::uint8_t {
  conservative,  // min(laser, hallucinated) on valid beams; obstacles added on beams without a range
  raw,           // the network's output on every beam, in metres
};

// What the output holds on a beam whose input had no valid range and where the network sees nothing
// nearer than its horizon.
enum class InvalidBeams : std::uint8_t {
  keep_input,  // the reading as it came (+inf, NaN, -inf, the sentinel): nav2 keeps its own rules for it
  finite,      // no return -> range_max, too close -> range_min: every output beam is a finite range
};

// One beam. `laser` the input reading, `state` its sanitised meaning, `reading` what the network was
// told for a NaN beam, `hallucinated` the network's range [m]. Hallucinations at or beyond `horizon`
// (the model saturates at s; beyond range_max a costmap discards them) add nothing.
template <class R>
R fuse_beam(R laser, BeamState state, Reading nan_reading, R hallucinated, R range_min, R range_max, R horizon,
            InvalidBeams invalid) noexcept {
  // Every case is computed and one is selected (select.hpp), with no branch on the data: GCC made
  // the ternaries jumps, and a scan of too-close readings took other instructions than a clean one.
  using hallucinate::detail::select;
  const bool obstacle = hallucinated < horizon;
  const bool finite = invalid == InvalidBeams::finite;
  const R at_least_min = select(hallucinated > range_min, hallucinated, range_min);  // a costmap drops < range_min
  const R nearer = select(at_least_min < laser, at_least_min, laser);                 // never farther than the laser
  const bool near = (state == BeamState::too_close) | ((state == BeamState::invalid) & (nan_reading == Reading::too_close));
  const R if_valid = select(obstacle, nearer, laser);
  const R if_near = select(finite, range_min, laser);  // already the closest statement
  const R if_other = select(obstacle, at_least_min, select(finite, range_max, laser));
  return select(state == BeamState::valid, if_valid, select(near, if_near, if_other));
}

}  // namespace hallucinate::scan
