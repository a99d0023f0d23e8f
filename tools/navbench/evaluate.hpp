// Running the rows of the benchmark (the raw laser, the ground truth, models) over the cases and
// adding up what the fixed planner (rules.hpp) made of each.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "cases.hpp"
#include "model.hpp"

namespace hallucinate::navbench {

// What one row plans on: the laser as it is, the ground truth, or a model's fused output
// min(laser, network) through the scan front end (cli::Model, any weights file the CLI loads).
struct Row {
  enum class Kind { laser, truth, model };
  std::string name;
  Kind kind = Kind::laser;
  std::unique_ptr<cli::Model> model;
  cli::RiskLevels levels;  // a distributional model's risk levels: it fuses r_a (head.hpp), r_far beyond far_from
};

struct Tally {
  int scenarios = 0, blocked = 0, blocked_collisions = 0, free = 0, free_collisions = 0;
  int reachable = 0, false_blocks = 0;  // scenarios whose truth plan reaches the goal, and this row's false blocks
  BeamTally beams;
  void add(const Tally& o) {
    scenarios += o.scenarios, blocked += o.blocked, blocked_collisions += o.blocked_collisions, free += o.free;
    free_collisions += o.free_collisions, reachable += o.reachable, false_blocks += o.false_blocks;
    beams.add(o.beams);
  }
};

// results[row][geometry][case]: one scenario's tally, kept per case so any grouping can be summed.
using Results = std::vector<std::array<std::vector<Tally>, geometries>>;

inline scan::ScanGeometry geometry_of(const sim::LaserSpec& l) {
  scan::ScanGeometry g;
  g.count = static_cast<int>(l.beams);
  g.angle_min = static_cast<float>(l.angle_min());
  g.angle_increment = static_cast<float>(l.angle_increment);
  g.angle_max = static_cast<float>(l.angle(l.beams - 1));
  g.range_min = 0;
  g.range_max = static_cast<float>(l.max_range);
  return g;
}

// One scenario in one geometry: the ranges `row` gives for its scan, planned on and tallied.
inline Tally run_case(Row& row, const Case& c, std::size_t g, std::vector<float>& out) {
  const Scan& scan = c.scans[g];
  const std::size_t n = scan.laser.beams;
  out.resize(n);
  switch (row.kind) {
    case Row::Kind::laser: out = scan.x; break;
    case Row::Kind::truth: out = scan.y; break;
    case Row::Kind::model: row.model->process(scan.x.data(), out.data()); break;
  }
  Tally t;
  const Verdict v = judge(c.scene, scan.laser, out.data(), c.obstacles);
  const Verdict& truth = c.truth[g];
  t.scenarios = 1;
  (c.family->blocked ? t.blocked : t.free) = 1;
  (c.family->blocked ? t.blocked_collisions : t.free_collisions) = v.collision;
  t.reachable = truth.reached;
  t.false_blocks = false_block(v, truth);
  t.beams = tally_beams(scan.x.data(), scan.y.data(), out.data(), n, scan.laser.max_range);
  return t;
}

// Every row over every case in both geometries. A model row is configured once per geometry.
inline Status evaluate(std::vector<Row>& rows, const std::vector<Case>& cases, Results& results) {
  results.assign(rows.size(), {});
  std::vector<float> out;
  for (std::size_t g = 0; g < geometries; ++g) {
    if (cases.empty()) break;
    scan::Options options;
    options.sanitising = scan::Sanitising::authors_training();  // the simulator writes the authors' NaN / inf
    for (std::size_t r = 0; r < rows.size(); ++r) {
      Row& row = rows[r];
      if (row.kind == Row::Kind::model) {
        row.levels.apply(options);
        if (const Status s = row.model->configure(geometry_of(cases.front().scans[g].laser), options); !s) return s;
      }
      results[r][g].reserve(cases.size());
      for (const Case& c : cases) results[r][g].push_back(run_case(row, c, g, out));
    }
  }
  return Status();
}

}  // namespace hallucinate::navbench
