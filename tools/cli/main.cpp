// hallucinate: laser scans in, the distance to the nearest obstacle the robot could hit out (per beam),
// in the input's format. Exit status: 0 success, 1 bad input / weights / files, 2 bad command line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <hallucinate/formats/carmen.hpp>

#include "files.hpp"
#include "options.hpp"
#include "scans.hpp"
#include "svg.hpp"
#include "weights.hpp"

using namespace hallucinate;
using namespace hallucinate::cli;

namespace {

int fail(const std::string& message, int code = 1) {
  std::fprintf(stderr, "hallucinate: %s\n", message.c_str());
  return code;
}

std::string input_name(const std::string& path) { return path == "-" ? "stdin" : path; }

// Beam angles of the scans: CARMEN's own geometry, or for text and npy the flags' (centred on
// forward, counter-clockwise, 0.5 deg per beam unless told otherwise).
bool geometry_for(const Options& o, const ScanTable& t, scan::ScanGeometry& g, std::string& error) {
  const int m = t.beams;
  const bool flags = o.fov_deg || o.resolution_deg;
  if (t.format == Format::carmen && !flags) {
    const Status s = formats::flaser_geometry(m, static_cast<float>(o.max_range), g);
    if (!s) error = std::string(s.message()) + "; give --resolution DEG for other lasers";
    return bool(s);
  }
  double res = o.resolution_deg ? *o.resolution_deg : o.fov_deg ? *o.fov_deg / m : 0.5;
  if (o.fov_deg && o.resolution_deg && std::fabs(*o.fov_deg - m * res) > res * (1 + 1e-9)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "--fov %g deg at --resolution %g deg is %.0f beams, but the scans have %d", *o.fov_deg,
                  res, *o.fov_deg / res, m);
    error = buf;
    return false;
  }
  const double inc = res * scan::degrees;
  g.count = m;
  g.angle_increment = static_cast<float>(inc);
  g.angle_min = static_cast<float>(-0.5 * (m - 1) * inc);
  g.angle_max = static_cast<float>(0.5 * (m - 1) * inc);
  g.range_min = 0.0f;
  g.range_max = static_cast<float>(o.max_range);
  return true;
}

std::string svg_name(const std::string& base, int scan, int scans) {
  if (scans == 1) return base;
  std::string stem = base;
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".svg") == 0) stem.resize(stem.size() - 4);
  char buf[16];
  std::snprintf(buf, sizeof buf, "_%04d.svg", scan + 1);
  return stem + buf;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string error;
  if (!parse_options(argc, argv, o, error)) {
    std::fprintf(stderr, "hallucinate: %s\n%s", error.c_str(), usage());
    return 2;
  }
  if (o.help) {
    std::fputs(usage(), stdout);
    return 0;
  }

  // 1. The scans.
  std::string bytes;
  if (!read_input(o.input, bytes, error)) return fail(error);
  const std::string name = input_name(o.input);
  ScanTable table;
  const Format format = o.format ? *o.format : sniff_format(bytes);
  if (!read_scans(bytes, format, table, error)) return fail(name + ": " + error);
  scan::ScanGeometry geometry;
  if (!geometry_for(o, table, geometry, error)) return fail(name + ": " + error);

  std::string truth_bytes;
  ScanTable truth;
  if (!o.truth.empty()) {
    if (!read_input(o.truth, truth_bytes, error)) return fail(error);
    if (!read_scans(truth_bytes, o.format ? *o.format : sniff_format(truth_bytes), truth, error))
      return fail(o.truth + ": " + error);
    if (truth.scans() != table.scans() || truth.beams != table.beams)
      return fail(o.truth + ": " + std::to_string(truth.scans()) + " scans of " + std::to_string(truth.beams) +
                  " beams, but " + name + " has " + std::to_string(table.scans()) + " of " + std::to_string(table.beams));
  }

  // 2. The network, its spec from the file's metadata or the flags.
  const std::string weights = o.weights.empty() ? default_weights_path(argv[0]) : o.weights;
  std::unique_ptr<Model> model = load_model(weights, o.shape, error);
  if (!model) return fail(error);

  scan::Options options;
  if (table.format == Format::carmen) {
    // REP 117 limits, plus the "no return" codes of the known real logs.
    options.sanitising = scan::Sanitising::rep117();
    if (const formats::CarmenLog* log = formats::find_carmen_log(o.input)) options.sanitising = formats::carmen_sanitising(*log);
  } else {
    // The authors' data: NaN and +inf were "no return" (30 m), every finite value went in as it was.
    options.sanitising = scan::Sanitising::authors_training();
  }
  options.fusion = o.raw ? scan::Fusion::raw : scan::Fusion::conservative;
  options.overlap = o.overlap;
  const bool distribution = model->shape().head != HeadKind::point;
  if (!distribution && (o.risk || !o.far.empty() || !o.spread.empty() || o.uncalibrated_risk))
    return fail(std::string(o.risk ? "--risk" : !o.far.empty() ? "--far" : o.uncalibrated_risk ? "--uncalibrated-risk" : "--spread") +
                " needs a distributional head; '" + weights + "' is a point model (" + describe(model->shape()) + ")");
  if (distribution) {
    // The file's levels as a whole, unless asked: --risk alone is one level everywhere.
    RiskLevels levels = model->default_levels();
    if (o.risk) levels = RiskLevels{static_cast<float>(*o.risk)};
    if (!o.far.empty() && !parse_far(o.far, "--far", levels, error)) return fail(error);
    if (levels.far() && levels.far_risk < levels.risk)
      return fail("--far " + levels.far_text() + ": the far level must be at least the risk level " +
                  RiskLevels{levels.risk}.describe() + " (it is the less cautious one)");
    levels.apply(options);
  }
  options.calibrated_risk = !o.uncalibrated_risk;
  if (const Status s = model->configure(geometry, options); !s)
    return fail(name + ": " + s.message());

  // 3. Every scan, then every output at once.
  std::vector<float> out(table.ranges.size()), spread(o.spread.empty() ? 0 : table.ranges.size());
  long closer = 0;  // beams where the output is nearer than the laser: the obstacles it missed
  for (int i = 0; i < table.scans(); ++i) {
    const std::size_t at = static_cast<std::size_t>(i) * table.beams;
    closer += model->process(table.scan(i), out.data() + at).closer;
    if (!spread.empty()) std::copy(model->spread(), model->spread() + table.beams, spread.data() + at);
  }

  PendingFiles files;
  const std::string text = write_scans(table, out);
  if (o.output != "-" && !files.add(o.output, text, error)) return fail(error);
  if (!o.spread.empty() && !files.add(o.spread, write_scans(table, spread), error)) return fail(error);
  if (!o.svg.empty()) {
    for (int i = 0; i < table.scans(); ++i) {
      ScanPicture p;
      p.geometry = geometry;
      p.laser = table.scan(i);
      p.hallucinated = out.data() + static_cast<std::size_t>(i) * table.beams;
      p.truth = o.truth.empty() ? nullptr : truth.scan(i);
      p.max_range = static_cast<float>(std::min(o.max_range, model->max_range()));
      p.title = name + (table.scans() > 1 ? " scan " + std::to_string(i + 1) : std::string()) + " (" +
                describe(model->shape()) + ", " + (o.raw ? "raw" : "fused") + ")";
      if (!files.add(svg_name(o.svg, i, table.scans()), scan_svg(p), error)) return fail(error);
    }
  }
  if (!files.commit(error)) return fail(error);
  if (o.verbose) {
    std::string risk;
    if (distribution) {
      // The level asked for, and the belief's own level the weights' calibration reads it as.
      const RiskCalibration<float> c = model->risk_calibration();
      char b[160];
      const RiskLevels levels{options.risk, options.far_risk, options.far_from};
      std::snprintf(b, sizeof b, ", risk %s (belief level %.4g: %s)", levels.describe().c_str(),
                    double(options.calibrated_risk ? c.belief_level(options.risk) : options.risk),
                    c.identity() ? "the file has no risk_calibration"
                    : options.calibrated_risk ? "the file's risk_calibration" : "--uncalibrated-risk");
      risk = b;
    }
    std::fprintf(stderr, "hallucinate: %s: %d scan(s) of %d beams, model of %s%s, %s: %ld beams nearer than the laser\n",
                 name.c_str(), table.scans(), table.beams, describe(model->shape()).c_str(), risk.c_str(),
                 o.raw ? "raw" : "fused", closer);
  }
  if (o.output == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    if (std::fflush(stdout) != 0) return fail("cannot write to stdout");
  }
  return 0;
}
