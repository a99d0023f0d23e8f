// The benchmark's cases: each scenario of tools/sim's families (hallucinate_sim/scenarios.hpp), its
// scans in both geometries (the network's 126-beam window and the S300's 541 beams), and the
// verdicts the ground truth gets. A drawn scenario is kept only when it is what its family claims
// (docs/navigation.md, "What makes a scenario valid"); otherwise it is redrawn from a derived seed.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <hallucinate_sim/rng.hpp>
#include <hallucinate_sim/scan_pair.hpp>
#include <hallucinate_sim/scenarios.hpp>

#include "rules.hpp"

namespace hallucinate::navbench {

// The two scan geometries every case is scanned in.
constexpr std::array<std::size_t, 2> geometry_beams{126, 541};
constexpr std::size_t geometries = geometry_beams.size();

struct Scan {
  sim::LaserSpec laser;
  std::vector<float> x, y;  // the laser (NaN dropouts, +inf no return) and the ground truth [m]
};

struct Case {
  const sim::ScenarioFamily* family = nullptr;
  bool held_out = false;
  std::uint64_t seed = 0;
  sim::Scene scene;
  std::vector<sim::Footprint> obstacles;  // the true footprints the verdicts are judged against
  std::array<Scan, geometries> scans;
  std::array<Verdict, geometries> truth;  // the ground truth's own plans
};

// The sensor and truth of every case: the default recipe's S300 (docs/dataset.md). A laser_range
// (0: the S300's own 30 m) shortens its reach, as a 5.6 m or 10 m laser's: the same scenes then show
// runs of no-return beams, as real buildings' open doors, corridors and windows do.
inline sim::LaserSpec benchmark_laser(std::size_t beams, double laser_range = 0) {
  sim::LaserSpec l = sim::LaserSpec::s300(beams);
  l.glass_return_probability = 0.01;
  l.reach = laser_range;
  return l;
}

struct CaseCounts {
  int blocked = 40, free = 64;                    // per family, in the seen styles
  int held_out_blocked = 30, held_out_free = 50;  // per family that has a held-out version
};

// Why a candidate was redrawn, counted per reason.
struct Rejections {
  long long no_fit = 0, pose_too_close = 0, not_blocked = 0, path_not_free = 0, truth_collides = 0, truth_unreached = 0;
  long long total() const { return no_fit + pose_too_close + not_blocked + path_not_free + truth_collides + truth_unreached; }
};

namespace detail {

// A part the 2D laser cannot see: outside the laser's plane, or glass.
inline bool hidden_from_laser(const sim::Part& p, const sim::LaserSpec& laser) {
  const bool at_laser = p.z_min <= laser.height && laser.height <= p.z_max;
  return !at_laser || !sim::laser_visible(p.material);
}

// Whether the scene is what its family says; counts the reason when it is not.
inline bool valid(const sim::Scene& s, bool blocked, const sim::TruthSpec& truth, const sim::LaserSpec& laser,
                  Rejections& why) {
  const sim::Vec2 robot{s.robot->x, s.robot->y}, goal = *s.goal;
  bool hidden_on_path = false;
  for (const sim::Part& p : s.parts) {
    if (p.z_max < truth.eps || p.z_min > truth.robot_height) continue;
    if (sim::distance_to(p.footprint, robot) < Rules::inflation || sim::distance_to(p.footprint, goal) < Rules::inflation + 0.05) {
      ++why.pose_too_close;
      return false;
    }
    const double c = segment_clearance(robot, goal, p.footprint);
    if (!blocked && c < Rules::inflation) {
      ++why.path_not_free;
      return false;
    }
    hidden_on_path |= hidden_from_laser(p, laser) && c < Rules::robot_radius;
  }
  if (blocked && !hidden_on_path) {
    ++why.not_blocked;
    return false;
  }
  return true;
}

}  // namespace detail

// Draws, scans and validates `count` cases of one family in one style. Deterministic in `seed`.
// `seen` is the style of the not-held-out cases: Styles::varied only for training scenes
// (--scenarios-only --train-styles varied), never for the benchmark's own. laser_range changes the
// laser scans x only: the scenes, the noise draws, the truth y and its verdicts (so which scenes are
// kept) are those of the full-reach laser.
inline void draw_cases(const sim::ScenarioFamily& family, bool held_out, int count, std::uint64_t seed,
                       std::vector<Case>& out, Rejections& why, sim::Styles seen = sim::Styles::seen,
                       double laser_range = 0) {
  const sim::TruthSpec truth;
  const std::string stream = std::string(family.name) + (held_out ? "/held_out" : seen == sim::Styles::varied ? "/varied" : "/seen");
  for (int k = 0; k < count; ++k) {
    std::uint64_t s = sim::scene_seed(seed, stream, static_cast<std::uint64_t>(k));
    for (int attempt = 0;; ++attempt) {
      if (attempt > 500) throw std::runtime_error(std::string("navbench: no valid scenario of ") + family.name + " in 500 draws");
      if (attempt > 0) s = sim::mix64(s + 0x9E3779B97F4A7C15ULL);
      sim::Rng rng(s);
      auto scene = family.make(rng, held_out ? sim::Styles::held_out : seen);
      if (!scene) {
        ++why.no_fit;
        continue;
      }
      if (!detail::valid(*scene, family.blocked, truth, benchmark_laser(126), why)) continue;
      Case c;
      c.family = &family;
      c.held_out = held_out;
      c.seed = s;
      c.scene = std::move(*scene);
      c.scene.name = stream + "/" + std::to_string(k);
      c.obstacles = true_obstacles(c.scene, truth);
      bool ok = true;
      for (std::size_t g = 0; g < geometries && ok; ++g) {
        Scan& scan = c.scans[g];
        const std::uint64_t noise_seed = sim::mix64(s ^ (0xB0A7ULL + g));
        scan.laser = benchmark_laser(geometry_beams[g]);
        sim::Rng noise(noise_seed);
        const sim::ScanPair pair = sim::PairSimulator(c.scene, scan.laser, truth).simulate(*c.scene.robot, noise);
        scan.x = pair.x;
        scan.y = pair.y;  // the full laser's truth (y = min(x, truth)), whatever laser_range is
        if (laser_range > 0) {
          scan.laser = benchmark_laser(geometry_beams[g], laser_range);
          sim::Rng same_noise(noise_seed);
          scan.x = sim::PairSimulator(c.scene, scan.laser, truth).simulate(*c.scene.robot, same_noise).x;
        }
        c.truth[g] = judge(c.scene, scan.laser, scan.y.data(), c.obstacles);
        // The planner's floor: on the truth it never collides, and a free goal is reached.
        if (c.truth[g].collision) ++why.truth_collides, ok = false;
        else if (!family.blocked && !c.truth[g].reached) ++why.truth_unreached, ok = false;
      }
      if (!ok) continue;
      out.push_back(std::move(c));
      break;
    }
  }
}

inline std::vector<Case> make_cases(const CaseCounts& counts, std::uint64_t seed, Rejections& why,
                                    sim::Styles seen = sim::Styles::seen, double laser_range = 0) {
  std::vector<Case> cases;
  for (const sim::ScenarioFamily& f : sim::scenario_families()) {
    draw_cases(f, false, f.blocked ? counts.blocked : counts.free, seed, cases, why, seen, laser_range);
    if (f.has_held_out)
      draw_cases(f, true, f.blocked ? counts.held_out_blocked : counts.held_out_free, seed, cases, why, sim::Styles::seen,
                 laser_range);
  }
  return cases;
}

}  // namespace hallucinate::navbench
