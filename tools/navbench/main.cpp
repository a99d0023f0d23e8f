// hallucinate-navbench: does the robot hit what the laser misses, and is it blocked by what is not
// there? Draws the navigation scenarios, plans on each row's output with the fixed planner and
// prints the collision and false-block rates, the near misses and near phantoms, and the RMSLE of
// every row, per scan geometry and for the seen and the held-out styles (docs/navigation.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <hallucinate_sim/npy_writer.hpp>
#include <hallucinate_sim/output_files.hpp>

#include <hallucinate/train/dataset.hpp>

#include "evaluate.hpp"
#include "paired.hpp"
#include "real_logs.hpp"
#include "weights.hpp"

using namespace hallucinate;
using namespace hallucinate::navbench;

namespace {

const char* usage =
    "usage: hallucinate-navbench [--weights FILE [--name NAME] [--risk A,B,...] [--far D:B,...]]... [--no-default-models]\n"
    "                            [--seed N] [--per-family N] [--markdown FILE] [--scenarios DIR] [--draw DIR]\n"
    "                            [--real-logs DIR] [--csv FILE] [--scenarios-only [--train-styles varied]]\n"
    "                            [--pairs DIR/SPLIT]... [--laser-range METRES]\n"
    "Rows: the raw laser, the ground truth, the shipped model, the point model that shipped before it\n"
    "(weights/point.safetensors) and the paper's configuration (weights/paper_config0.safetensors), then\n"
    "every --weights FILE (named NAME or by the file); a\n"
    "distributional model gives one row per --risk level a (it fuses r_a; default: the file's default_risk,\n"
    "else the median) and --far level (D:B, beyond D metres the level B; off: none; default: the file's\n"
    "default_far when no --risk is given, else none): every pair of the two lists.\n"
    "--per-family N draws N scenarios of every family and style (default: 40 / 64 seen blocked / free,\n"
    "30 / 50 held out). --markdown FILE also writes the tables there; --scenarios DIR writes the scenarios\n"
    "(scans, robot poses, goals, true footprints) into DIR; --draw DIR draws the first scenario of every\n"
    "family and style, planned on the raw laser and on the first model's output, as DIR/FAMILY_BEAMS.svg.\n"
    "--real-logs DIR: every model on the CARMEN logs in DIR (aces, csail, freiburg-101, orebro .log.gz):\n"
    "how many of the laser's beams the output pulls in, by range (no ground truth there).\n"
    "--csv FILE: the summary figures, one line per row, scan geometry and style (for tradeoff.py).\n"
    "Every model row after the first is also set against it scenario by scenario: the difference of its\n"
    "collision and false-block rates in points, +- one standard error (docs/navigation.md).\n"
    "--scenarios-only: write --scenarios DIR and stop (training data for tools/train/train_mixture.sh);\n"
    "with --train-styles varied the not-held-out scenarios use the varied tables and chairs (families.hpp)\n"
    "instead of the seen styles (training scenes only: the benchmark itself never draws them).\n"
    "--pairs DIR/SPLIT: instead of the scenarios, every row's per-beam figures (RMSLE, near miss, near\n"
    "phantom, as above) on the simulator's pairs DIR/SPLIT_x.npy, DIR/SPLIT_y.npy (0.5 degree beams,\n"
    "centred ahead, 30 m), e.g. a building's unseen scans (docs/finetune.md).\n"
    "--laser-range R: the same scenarios scanned by a laser that reaches R metres (default: the S300's\n"
    "30 m): beyond R no return, as a 5.6 m or 10 m laser reports an open door or a far wall; the truth\n"
    "and the planner's verdicts on it are unchanged.\n";

// "a,b,,c" -> {"a", "b", "", "c"}: every item, empty ones too (each caller refuses those).
std::vector<std::string> comma_list(const std::string& list) {
  std::vector<std::string> items;
  std::size_t at = 0;
  while (at <= list.size()) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    items.push_back(list.substr(at, comma - at));
    at = comma + 1;
  }
  return items;
}

// The whole of `text` as a number; NaN when it is empty or has more after the number.
double real_of(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return text.empty() || *end != '\0' ? NAN : v;
}

std::string pct(int num, int den) {
  if (den == 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * num / den);
  return b;
}
std::string frac(long long num, long long den) {
  if (den == 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", double(num) / double(den));
  return b;
}
std::string rmsle(const BeamTally& t) {
  if (t.beams == 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", std::sqrt(t.squared_log_error / double(t.beams)));
  return b;
}

Tally sum(const std::vector<Tally>& per_case, const std::vector<Case>& cases, bool held_out, const sim::ScenarioFamily* family) {
  Tally t;
  for (std::size_t k = 0; k < cases.size(); ++k)
    if (cases[k].held_out == held_out && (family == nullptr || cases[k].family == family)) t.add(per_case[k]);
  return t;
}

// One line per row and geometry: each figure for the seen and the held-out styles side by side.
std::string summary(const std::vector<Row>& rows, const std::vector<Case>& cases, const Results& results) {
  std::ostringstream o;
  o << "#### Summary: seen styles / held-out styles\n\n"
    << "| row | scan | collisions, blocked | false blocks | near miss | near phantom |\n"
    << "| --- | --- | ---: | ---: | ---: | ---: |\n";
  for (std::size_t g = 0; g < geometries; ++g)
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const Tally a = sum(results[r][g], cases, false, nullptr), b = sum(results[r][g], cases, true, nullptr);
      o << "| " << rows[r].name << " | " << geometry_beams[g] << " beams | " << pct(a.blocked_collisions, a.blocked) << " / "
        << pct(b.blocked_collisions, b.blocked) << " | " << pct(a.false_blocks, a.reachable) << " / " << pct(b.false_blocks, b.reachable)
        << " | " << frac(a.beams.missed, a.beams.hidden) << " / " << frac(b.beams.missed, b.beams.hidden) << " | "
        << frac(a.beams.phantoms, a.beams.right) << " / " << frac(b.beams.phantoms, b.beams.right) << " |\n";
    }
  o << "\n";
  return o.str();
}

// Every model row against the first, scenario by scenario (paired.hpp): the difference of its
// collision and false-block rates in points (row minus the first), one standard error of it, and how
// many scenarios only the row and only the first had it in. Nothing with fewer than two model rows.
std::string paired(const std::vector<Row>& rows, const std::vector<Case>& cases, const Results& results) {
  std::size_t ref = rows.size();
  for (std::size_t r = 0; r < rows.size() && ref == rows.size(); ++r)
    if (rows[r].kind == Row::Kind::model) ref = r;
  std::ostringstream o;
  bool any = false;
  auto points = [](const PairedDifference& d) {
    if (d.count == 0) return std::string("-");
    char b[64];
    std::snprintf(b, sizeof b, "%+.1f ± %.1f (%d/%d)", 100.0 * d.difference, 100.0 * d.standard_error, d.only_a, d.only_b);
    return std::string(b);
  };
  for (std::size_t g = 0; g < geometries; ++g)
    for (std::size_t r = ref + 1; r < rows.size(); ++r) {
      if (rows[r].kind != Row::Kind::model) continue;
      if (!any) {
        o << "#### Against " << rows[ref].name
          << ", scenario by scenario: the row minus it in points ± one standard error (scenarios only the row / only "
          << rows[ref].name << " had it)\n\n"
          << "| row | scan | collisions, blocked: seen / held-out | false blocks: seen / held-out |\n"
          << "| --- | --- | ---: | ---: |\n";
        any = true;
      }
      PairedRates d[2];  // seen, held out
      for (int held = 0; held < 2; ++held) {
        std::vector<bool> counted(cases.size());
        for (std::size_t k = 0; k < cases.size(); ++k) counted[k] = cases[k].held_out == (held == 1);
        d[held] = paired_rates(results[r][g], results[ref][g], counted);
      }
      o << "| " << rows[r].name << " | " << geometry_beams[g] << " beams | " << points(d[0].collisions) << " / "
        << points(d[1].collisions) << " | " << points(d[0].false_blocks) << " / " << points(d[1].false_blocks) << " |\n";
    }
  if (any) o << "\n";
  return o.str();
}

std::string tables(const std::vector<Row>& rows, const std::vector<Case>& cases, const Results& results) {
  std::ostringstream o;
  o << summary(rows, cases, results);
  o << paired(rows, cases, results);
  for (std::size_t g = 0; g < geometries; ++g) {
    for (bool held_out : {false, true}) {
      const Tally all = sum(results[0][g], cases, held_out, nullptr);
      if (all.scenarios == 0) continue;
      o << "#### " << (g == 0 ? "126-beam window (0.5 deg, 63 deg ahead)" : "S300, 541 beams (270 deg) through the scan front end")
        << ", " << (held_out ? "held-out styles" : "seen styles") << ": " << all.blocked << " blocked, " << all.free
        << " free scenarios\n\n"
        << "| row | collisions, blocked | collisions, free | false blocks | near miss | near phantom | RMSLE |\n"
        << "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const Tally t = sum(results[r][g], cases, held_out, nullptr);
        o << "| " << rows[r].name << " | " << pct(t.blocked_collisions, t.blocked) << " | " << pct(t.free_collisions, t.free)
          << " | " << pct(t.false_blocks, t.reachable) << " | " << frac(t.beams.missed, t.beams.hidden) << " | "
          << frac(t.beams.phantoms, t.beams.right) << " | " << rmsle(t.beams) << " |\n";
      }
      o << "\n";
    }
  }
  // Per family: collisions (C) and false blocks (F) of the scenarios, near misses (m) and near phantoms (p).
  for (std::size_t g = 0; g < geometries; ++g) {
    o << "#### Per family, " << (g == 0 ? "126-beam window" : "S300, 541 beams")
      << ": C collisions, F false blocks (of the goals the truth reaches), m near miss, p near phantom\n\n| family | n |";
    for (const Row& r : rows) o << " " << r.name << " |";
    o << "\n| --- | ---: |";
    for (std::size_t r = 0; r < rows.size(); ++r) o << " --- |";
    o << "\n";
    for (bool held_out : {false, true}) {
      for (const sim::ScenarioFamily& f : sim::scenario_families()) {
        const Tally n = sum(results[0][g], cases, held_out, &f);
        if (n.scenarios == 0) continue;
        o << "| " << f.name << (held_out ? " (held out)" : "") << (f.blocked ? ", blocked" : ", free") << " | " << n.scenarios << " |";
        for (std::size_t r = 0; r < rows.size(); ++r) {
          const Tally t = sum(results[r][g], cases, held_out, &f);
          o << " C " << pct(t.blocked_collisions + t.free_collisions, t.scenarios) << " F " << pct(t.false_blocks, t.reachable)
            << " m " << frac(t.beams.missed, t.beams.hidden) << " p " << frac(t.beams.phantoms, t.beams.right) << " |";
        }
        o << "\n";
      }
    }
    o << "\n";
  }
  return o.str();
}

// One line per row, geometry and style, for plots (tools/navbench/tradeoff.py): rates as fractions.
std::string csv(const std::vector<Row>& rows, const std::vector<Case>& cases, const Results& results) {
  std::ostringstream o;
  o << "row,risk,beams,styles,blocked,collision_rate,reachable,false_block_rate,near_miss,near_phantom,rmsle,far_from,far_risk\n";
  auto ratio = [](long long a, long long b) { return b == 0 ? std::string("") : std::to_string(double(a) / double(b)); };
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t g = 0; g < geometries; ++g)
      for (bool held_out : {false, true}) {
        const Tally t = sum(results[r][g], cases, held_out, nullptr);
        if (t.scenarios == 0) continue;
        const bool model = rows[r].kind == Row::Kind::model, far = model && rows[r].levels.far();
        o << '"' << rows[r].name << "\"," << (model ? std::to_string(rows[r].levels.risk) : "") << ","
          << geometry_beams[g] << "," << (held_out ? "held_out" : "seen") << "," << t.blocked << ","
          << ratio(t.blocked_collisions, t.blocked) << "," << t.reachable << "," << ratio(t.false_blocks, t.reachable) << ","
          << ratio(t.beams.missed, t.beams.hidden) << "," << ratio(t.beams.phantoms, t.beams.right) << ","
          << (t.beams.beams ? std::to_string(std::sqrt(t.beams.squared_log_error / double(t.beams.beams))) : "") << ","
          << (far ? std::to_string(rows[r].levels.far_from) : "") << "," << (far ? std::to_string(rows[r].levels.far_risk) : "")
          << "\n";
      }
  return o.str();
}

// Each model row on every known CARMEN log found in `dir`: the share of the validly read beams that
// the fused output pulls in by more than each margin, by the laser's range.
std::string real_log_table(std::vector<Row>& rows, const std::string& dir) {
  std::ostringstream o;
  o << "#### Real logs, no ground truth: the share of the laser's valid beams pulled in by more than";
  for (std::size_t m = 0; m < pull_margins.size(); ++m) o << (m ? " / " : " ") << pull_margins[m];
  o << " m, by the laser's range; and the scans with a contact phantom (a beam the laser read beyond " << contact_laser_min
    << " m, or saw no return on, fused nearer than " << contact_range << " m)\n\n| log | row | scans |";
  for (std::size_t b = 0; b + 1 < pull_band_edges.size(); ++b) {
    o << " " << pull_band_edges[b];
    if (b + 2 < pull_band_edges.size()) o << "-" << pull_band_edges[b + 1] << " m |";
    else o << " m and beyond |";
  }
  o << " contact phantoms |\n| --- | --- | ---: |";
  for (std::size_t b = 0; b + 1 < pull_band_edges.size(); ++b) o << " ---: |";
  o << " ---: |\n";
  int found = 0;
  for (const formats::CarmenLog& log : formats::carmen_logs) {
    const std::string path = dir + "/" + log.name + ".log.gz";
    if (!std::ifstream(path).good()) continue;
    ++found;
    for (Row& r : rows) {
      if (r.kind != Row::Kind::model) continue;
      PullTally t;
      std::string error;
      if (!pull_in(*r.model, path, t, error, r.levels)) throw std::runtime_error(error);
      o << "| " << log.name << " | " << r.name << " | " << t.scans << " |";
      for (std::size_t b = 0; b + 1 < pull_band_edges.size(); ++b) {
        o << " ";
        for (std::size_t m = 0; m < pull_margins.size(); ++m) {
          char cell[32];
          std::snprintf(cell, sizeof cell, "%s%.1f", m ? " / " : "", t.beams[b] ? 100.0 * double(t.pulled[b][m]) / double(t.beams[b]) : 0.0);
          o << cell;
        }
        o << " % |";
      }
      char cell[48];
      std::snprintf(cell, sizeof cell, " %.1f %% |", t.scans ? 100.0 * double(t.contact_scans) / double(t.scans) : 0.0);
      o << cell << "\n";
    }
  }
  if (found == 0) return "(no CARMEN logs in " + dir + ": the real-log table is skipped)\n";
  return o.str() + "\n";
}

// The first scenario of every family and style in both geometries: the plan on the raw laser beside
// the plan on the first model row's output (the planner figure's two panels).
void draw(const std::string& dir, std::vector<Row>& rows, const std::vector<Case>& cases) {
  Row* model = nullptr;
  for (Row& r : rows) model = model ? model : r.kind == Row::Kind::model ? &r : nullptr;
  sim::OutputFiles files(dir);
  std::vector<float> out;
  for (std::size_t g = 0; g < geometries; ++g) {
    if (model) {
      scan::Options options;
      options.sanitising = scan::Sanitising::authors_training();
      model->levels.apply(options);
      if (const Status s = model->model->configure(geometry_of(cases.front().scans[g].laser), options); !s)
        throw std::runtime_error(s.message());
    }
    std::map<std::string, bool> drawn;
    for (const Case& c : cases) {
      const std::string name = std::string(c.family->name) + (c.held_out ? "_held_out" : "") + "_" + std::to_string(geometry_beams[g]);
      if (drawn[name]) continue;
      drawn[name] = true;
      planner::Figure fig;
      fig.scene = c.scene;
      fig.laser = c.scans[g].laser;
      fig.raw = c.scans[g].x;
      Row& second = model ? *model : rows[1];
      run_case(second, c, g, out);
      fig.hallucinated = out;
      fig.from_raw = plan_scan(c.scene, fig.laser, fig.raw.data());
      fig.from_hallucinated = plan_scan(c.scene, fig.laser, fig.hallucinated.data());
      auto f = files.open(name + ".svg");
      f << planner::figure_svg(fig, second.name);
      sim::OutputFiles::close(f, name + ".svg");
    }
  }
  files.commit();
}

// --pairs: every row on the pairs of one split, per beam (the benchmark's near miss and near phantom).
std::string pairs_table(std::vector<Row>& rows, const std::vector<std::string>& sets) {
  std::ostringstream o;
  o << "| pairs | row | beams | RMSLE | near miss (hidden beams) | near phantom (right beams) |\n"
    << "| --- | --- | ---: | ---: | ---: | ---: |\n";
  for (const std::string& set : sets) {
    train::NpyArray x, y;
    Status st = train::read_npy(set + "_x.npy", x);
    if (st) st = train::read_npy(set + "_y.npy", y);
    if (!st) throw std::runtime_error(st.message());
    if (x.rows != y.rows || x.cols != y.cols) throw std::runtime_error(set + ": _x.npy and _y.npy differ in shape");
    const sim::LaserSpec laser = sim::LaserSpec::s300(x.cols);
    if (laser.field_of_view() > two_pi + 1e-9) throw std::runtime_error(set + ": more than 720 beams of 0.5 degree");
    const std::vector<float> xs(x.values.begin(), x.values.end()), ys(y.values.begin(), y.values.end());
    std::vector<float> out(x.cols);
    for (Row& row : rows) {
      if (row.kind == Row::Kind::model) {
        scan::Options options;
        options.sanitising = scan::Sanitising::authors_training();
        row.levels.apply(options);
        if (const Status s = row.model->configure(geometry_of(laser), options); !s) throw std::runtime_error(s.message());
      }
      BeamTally t;
      for (std::size_t k = 0; k < x.rows; ++k) {
        const float* scan = xs.data() + k * x.cols;
        const float* truth = ys.data() + k * x.cols;
        if (row.kind == Row::Kind::laser) out.assign(scan, scan + x.cols);
        else if (row.kind == Row::Kind::truth) out.assign(truth, truth + x.cols);
        else row.model->process(scan, out.data());
        t.add(tally_beams(scan, truth, out.data(), x.cols, laser.max_range));
      }
      char line[512];
      std::snprintf(line, sizeof line, "| %s | %s | %lld | %.5f | %.3f (%lld) | %.3f (%lld) |\n", set.c_str(), row.name.c_str(),
                    t.beams, std::sqrt(t.squared_log_error / double(std::max(1LL, t.beams))),
                    t.hidden ? double(t.missed) / double(t.hidden) : 0.0, t.hidden,
                    t.right ? double(t.phantoms) / double(t.right) : 0.0, t.right);
      o << line;
    }
  }
  return o.str();
}

void write_scenarios(const std::string& dir, const std::vector<Case>& cases) {
  sim::OutputFiles files(dir);
  {
    auto out = files.open("scenarios.txt");
    out << "# index family blocked held_out seed robot_x robot_y robot_yaw goal_x goal_y truth_reached_126 truth_reached_541\n";
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      char b[320];
      std::snprintf(b, sizeof b, "%zu %s %d %d %llu %.4f %.4f %.5f %.4f %.4f %d %d\n", k, c.family->name, c.family->blocked,
                    c.held_out, static_cast<unsigned long long>(c.seed), c.scene.robot->x, c.scene.robot->y,
                    c.scene.robot->yaw, c.scene.goal->x, c.scene.goal->y, c.truth[0].reached, c.truth[1].reached);
      out << b;
    }
    sim::OutputFiles::close(out, "scenarios.txt");
  }
  {
    auto out = files.open("footprints.txt");
    out << "# index circle cx cy r | index polygon x1 y1 x2 y2 ...: the true obstacles (parts in [eps, robot height])\n";
    for (std::size_t k = 0; k < cases.size(); ++k)
      for (const sim::Footprint& f : cases[k].obstacles) {
        out << k;
        if (f.kind == sim::Footprint::Kind::circle) {
          out << " circle " << f.centre.x << " " << f.centre.y << " " << f.radius;
        } else {
          out << " polygon";
          for (std::size_t v = 0; v < f.vertex_count; ++v) out << " " << f.vertices[v].x << " " << f.vertices[v].y;
        }
        out << "\n";
      }
    sim::OutputFiles::close(out, "footprints.txt");
  }
  for (std::size_t g = 0; g < geometries; ++g) {
    for (const char* axis : {"x", "y"}) {
      std::vector<float> all;
      for (const Case& c : cases) {
        const auto& v = axis[0] == 'x' ? c.scans[g].x : c.scans[g].y;
        all.insert(all.end(), v.begin(), v.end());
      }
      const std::string name = "scans" + std::to_string(geometry_beams[g]) + "_" + axis + ".npy";
      auto out = files.open(name);
      sim::write_npy(out, "<f4", all, cases.size(), geometry_beams[g]);
      sim::OutputFiles::close(out, name);
    }
  }
  files.commit();
}

int run(int argc, char** argv) {
  struct Weights {
    std::string name, file;
    std::vector<float> risks;  // empty: the model's default (the median for a distributional head)
    std::vector<std::string> fars;  // "D:B" or "off"; empty: the file's default_far unless risks are given
  };
  std::vector<Weights> models;
  bool defaults = true;
  std::uint64_t seed = 2026;
  int per_family = 0;
  std::string markdown, scenarios, drawings, logs, csv_file;
  bool scenarios_only = false;
  sim::Styles train_styles = sim::Styles::seen;
  std::vector<std::string> pair_sets;
  double laser_range = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs " + what);
      return argv[++i];
    };
    auto number = [&](const char* what, long long lo, long long hi) {
      const std::string v = value(what);
      char* end = nullptr;
      const long long n = std::strtoll(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < lo || n > hi)
        throw std::runtime_error(a + " '" + v + "' is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return n;
    };
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return 0;
    } else if (a == "--weights") {
      const std::string f = value("a weights file");
      models.push_back({f.substr(f.find_last_of('/') + 1), f, {}, {}});
    } else if (a == "--name") {
      if (models.empty() || i + 1 >= argc) throw std::runtime_error("--name NAME follows the --weights FILE it names");
      models.back().name = value("a name");
    } else if (a == "--risk") {
      if (models.empty() || i + 1 >= argc) throw std::runtime_error("--risk A[,B...] follows the --weights FILE it applies to");
      for (const std::string& one : comma_list(value("risk levels"))) {
        const double r = real_of(one);
        if (!(r >= 0.001 && r <= 0.999))
          throw std::runtime_error("--risk '" + one + "' is not a probability in [0.001, 0.999]");
        models.back().risks.push_back(static_cast<float>(r));
      }
    } else if (a == "--far") {
      if (models.empty() || i + 1 >= argc) throw std::runtime_error("--far D:B[,...] follows the --weights FILE it applies to");
      for (const std::string& one : comma_list(value("far levels"))) {
        cli::RiskLevels checked;
        std::string error;
        if (!cli::parse_far(one, "--far", checked, error)) throw std::runtime_error(error);
        models.back().fars.push_back(one);
      }
    } else if (a == "--no-default-models") {
      defaults = false;
    } else if (a == "--seed") {
      seed = static_cast<std::uint64_t>(number("a seed", 0, 9007199254740991LL));
    } else if (a == "--per-family") {
      per_family = static_cast<int>(number("a count", 1, 100000));
    } else if (a == "--markdown") {
      markdown = value("a file");
    } else if (a == "--scenarios") {
      scenarios = value("a folder");
    } else if (a == "--draw") {
      drawings = value("a folder");
    } else if (a == "--scenarios-only") {
      scenarios_only = true;
    } else if (a == "--train-styles") {
      const std::string v = value("seen or varied");
      if (v != "seen" && v != "varied") throw std::runtime_error("--train-styles '" + v + "' is not seen or varied");
      train_styles = v == "varied" ? sim::Styles::varied : sim::Styles::seen;
    } else if (a == "--csv") {
      csv_file = value("a file");
    } else if (a == "--real-logs") {
      logs = value("a folder");
    } else if (a == "--pairs") {
      pair_sets.push_back(value("DIR/SPLIT"));
    } else if (a == "--laser-range") {
      const std::string v = value("a range in metres");
      laser_range = real_of(v);
      if (!(laser_range >= 0.5 && laser_range <= benchmark_laser(126).max_range))
        throw std::runtime_error("--laser-range '" + v + "' is not a range in metres in [0.5, " +
                                 std::to_string(static_cast<int>(benchmark_laser(126).max_range)) + "]");
    } else {
      throw std::runtime_error("unknown argument '" + a + "' (see --help)");
    }
  }
  if (scenarios_only && scenarios.empty()) throw std::runtime_error("--scenarios-only needs --scenarios DIR");
  if (train_styles != sim::Styles::seen && !scenarios_only)
    throw std::runtime_error("--train-styles is for training scenes: it needs --scenarios-only");
  std::vector<Row> rows;
  rows.push_back({"raw laser", Row::Kind::laser, nullptr, {}});
  rows.push_back({"ground truth", Row::Kind::truth, nullptr, {}});
  std::vector<Weights> all = models;
  if (defaults) {
    all.insert(all.begin(), {"paper's configuration", HALLUCINATE_PAPER_WEIGHTS, {}, {}});
    all.insert(all.begin(), {"point model", HALLUCINATE_POINT_WEIGHTS, {}, {}});
    all.insert(all.begin(), {"shipped model", cli::default_weights_path(argv[0]), {}, {}});
  }
  for (const Weights& w : all) {
    // -1 and "": the file's default; the rows are every pair of the two lists.
    const std::vector<float> risks = w.risks.empty() ? std::vector<float>{-1.0f} : w.risks;
    const std::vector<std::string> fars = w.fars.empty() ? std::vector<std::string>{""} : w.fars;
    for (float risk : risks)
      for (const std::string& far : fars) {
        std::string error;
        auto model = cli::load_model(w.file, {}, error);
        if (!model) throw std::runtime_error(error);
        if ((!w.risks.empty() || !w.fars.empty()) && model->shape().head == HeadKind::point)
          throw std::runtime_error(std::string(w.risks.empty() ? "--far" : "--risk") +
                                   " needs a distributional head; '" + w.file + "' is a point model");
        // The file's levels as a whole unless asked: --risk alone is one level everywhere.
        cli::RiskLevels levels = model->default_levels();
        if (risk >= 0.0f) levels = cli::RiskLevels{risk};
        if (!far.empty() && !cli::parse_far(far, "--far", levels, error)) throw std::runtime_error(error);
        if (levels.far() && levels.far_risk < levels.risk)
          throw std::runtime_error("--far " + far + " with risk " + cli::RiskLevels{levels.risk}.describe() + " for '" +
                                   w.file + "': the far level must be at least the risk level");
        std::string name = w.name;
        if (!w.risks.empty() || !w.fars.empty()) name += " a=" + cli::RiskLevels{levels.risk}.describe();
        if (!w.fars.empty() && levels.far()) name += " far=" + levels.far_text();
        rows.push_back({name, Row::Kind::model, std::move(model), levels});
      }
  }

  if (!pair_sets.empty()) {
    if (scenarios_only || !scenarios.empty() || !drawings.empty() || !csv_file.empty() || laser_range > 0)
      throw std::runtime_error("--pairs replaces the scenarios: give it without --scenarios, --draw, --csv or --laser-range");
    std::string text = pairs_table(rows, pair_sets);
    if (!logs.empty()) text += "\n" + real_log_table(rows, logs);
    std::fputs(text.c_str(), stdout);
    if (!markdown.empty()) {
      std::ofstream f(markdown);
      if (!(f << text)) throw std::runtime_error("cannot write '" + markdown + "'");
    }
    return 0;
  }
  CaseCounts counts;
  if (per_family > 0) counts = {per_family, per_family, per_family, per_family};
  const auto t0 = std::chrono::steady_clock::now();
  Rejections why;
  const std::vector<Case> cases = make_cases(counts, seed, why, train_styles, laser_range);
  const auto t1 = std::chrono::steady_clock::now();
  if (!scenarios.empty()) write_scenarios(scenarios, cases);
  if (scenarios_only) {
    std::printf("hallucinate-navbench: %zu scenarios (seed %llu) written to %s\n", cases.size(),
                static_cast<unsigned long long>(seed), scenarios.c_str());
    return 0;
  }
  Results results;
  if (const Status s = evaluate(rows, cases, results); !s) throw std::runtime_error(s.message());
  if (!drawings.empty()) draw(drawings, rows, cases);
  const auto t2 = std::chrono::steady_clock::now();

  std::ostringstream head;
  head << "hallucinate-navbench: " << cases.size() << " scenarios (seed " << seed << ") drawn in "
       << std::chrono::duration<double>(t1 - t0).count() << " s; " << why.total() << " draws redrawn (" << why.no_fit
       << " did not fit, " << why.pose_too_close << " robot or goal too close, " << why.not_blocked << " not blocked, "
       << why.path_not_free << " path not free, " << why.truth_collides << " truth collides, " << why.truth_unreached
       << " truth unreached); " << rows.size() << " rows evaluated in " << std::chrono::duration<double>(t2 - t1).count()
       << " s\n\n";
  std::string text = tables(rows, cases, results);
  if (laser_range > 0) {
    long long beams = 0, no_return = 0;
    for (const Case& c : cases)
      for (const Scan& scan : c.scans)
        for (float r : scan.x) ++beams, no_return += r == std::numeric_limits<float>::infinity();
    char line[160];
    std::snprintf(line, sizeof line, "Laser range %g m: %.1f %% of the beams have no return.\n\n", laser_range,
                  beams ? 100.0 * double(no_return) / double(beams) : 0.0);
    text = line + text;
  }
  if (!logs.empty()) text += real_log_table(rows, logs);
  std::fputs(head.str().c_str(), stdout);
  std::fputs(text.c_str(), stdout);
  if (!csv_file.empty()) {
    std::ofstream f(csv_file);
    if (!(f << csv(rows, cases, results))) throw std::runtime_error("cannot write '" + csv_file + "'");
  }
  if (!markdown.empty()) {
    std::ofstream f(markdown);
    if (!(f << text)) throw std::runtime_error("cannot write '" + markdown + "'");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hallucinate-navbench: %s\n", e.what());
    return 1;
  }
}
