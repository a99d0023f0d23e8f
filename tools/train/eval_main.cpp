// hallucinate-eval: the paper's test figure (RMSLE on scaled values, mean over batches of 32) of a
// weights file on .npy pairs, beside the raw-laser baseline (predict y = x); for a distributional
// head (of its median) with the NLL and the calibration of its ranges r_a, and for a pinball point
// model with its pinball loss and the calibration of its one level (train/evaluate.hpp).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <hallucinate/io/load.hpp>
#include <hallucinate/train/evaluate.hpp>

#include "cli_common.hpp"

namespace {
using namespace hallucinate;
using cli::Failure;

const char* usage =
    "usage: hallucinate-eval --weights FILE (--data DIR [--split NAME]... | --x F --y F [--mask F]) [--threads 2]\n"
    "         [--calibration FILE.csv] [--uncalibrated]\n"
    "--data DIR reads DIR/NAME_{x,y}.npy for each --split (default: test), and DIR/NAME_mask.npy if there\n"
    "is one (a label mask: only beams marked 1 are scored). One line per split:\n"
    "  split NAME samples N rmsle R baseline_rmsle B\n"
    "a laplace/mixture model adds ' nll L' (R: its median's; a model trained by truncated_nll adds\n"
    "' truncated_nll L' instead, the likelihood of the deployed belief it was validated by) and lines\n"
    "  calibration NAME a A all F hidden F near_hidden F      (a in 0.01 0.05 0.1 0.5)\n"
    "  calibration NAME beams all N hidden N near_hidden N\n"
    "F: the fraction of beams whose truth is nearer than r_a (hidden: the laser reads > 0.2 m beyond the\n"
    "truth; near_hidden: and the truth is within 1.5 m). A pinball model adds ' pinball P quantile Q' and\n"
    "the calibration of its level Q. --calibration FILE.csv: every split's fractions for a = 0.001 ..\n"
    "0.009 and 0.01 .. 0.99 (a pinball model: its level; an rmsle model: a = nan), each with the model\n"
    "level its r_a is the belief's quantile at, for tools/train/reliability.py, recalibration_study.py\n"
    "and fit_risk_calibration.py. A file with metadata risk_calibration (risk_calibration.hpp) gives r_a\n"
    "at the level it maps a to, as the scan front end does; --uncalibrated: at a itself.\n";

std::string meta(const io::SafetensorsView& f, const char* key, const std::string& fallback) {
  char buf[256];
  std::size_t n = 0;
  return f.metadata(key, buf, sizeof buf, n) ? std::string(buf, n) : fallback;
}

int run(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(usage, stdout);
    return 0;
  }
  cli::Args a(argc, argv, {"--weights", "--data", "--x", "--y", "--mask", "--threads", "--calibration"}, {"--uncalibrated"},
                {"--split"});
  const bool uncalibrated = a.has("--uncalibrated");
  const std::string weights = a.get("--weights");
  if (weights.empty()) throw Failure("--weights FILE is required", 2);
  struct Files {
    std::string x, y, mask;
  };
  std::vector<std::pair<std::string, Files>> sets;
  if (a.has("--data")) {
    if (a.has("--x") || a.has("--y")) throw Failure("give --data or --x/--y, not both", 2);
    auto splits = a.all("--split");
    if (splits.empty()) splits.push_back("test");
    if (a.has("--mask")) throw Failure("--mask goes with --x/--y; with --data a split's mask is DIR/NAME_mask.npy", 2);
    for (const auto& s : splits) {
      const std::string stem = a.get("--data") + "/" + s;
      sets.push_back({s, {stem + "_x.npy", stem + "_y.npy", cli::file_exists(stem + "_mask.npy") ? stem + "_mask.npy" : ""}});
    }
  } else {
    if (!a.has("--x") || !a.has("--y")) throw Failure("no data: give --data DIR or --x and --y", 2);
    sets.push_back({"given", {a.get("--x"), a.get("--y"), a.get("--mask")}});
  }
  const int threads = static_cast<int>(a.integer("--threads", 2, 1, 256));

  std::vector<unsigned char> bytes;
  {
    std::FILE* f = std::fopen(weights.c_str(), "rb");
    if (!f) throw Failure("cannot open '" + weights + "'");
    unsigned char buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
    std::fclose(f);
  }
  io::SafetensorsView view;
  if (const Status s = view.open(bytes.data(), bytes.size()); !s) throw Failure(weights + ": " + s.message());
  const int beams = std::stoi(meta(view, "beams", "126"));
  double max_range = 30.0;
  try {
    max_range = std::stod(meta(view, "max_range", "30"));
  } catch (...) {
    throw Failure(weights + ": metadata max_range is not a number");
  }
  const std::string head = cli::head_option_of(meta(view, "head", ""), meta(view, "components", ""), meta(view, "channels", ""));
  if (uncalibrated && head == "point")
    throw Failure("--uncalibrated needs a distributional head; '" + weights + "' is a point model", 2);
  const bool pinball = meta(view, "loss", "") == "pinball";
  const bool truncated = meta(view, "loss", "") == "truncated_nll";
  double q = NAN;
  if (pinball) {
    char* end = nullptr;
    const std::string text = meta(view, "quantile", "");
    q = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(q > 0 && q < 1)) throw Failure(weights + ": metadata quantile '" + text + "' is not in (0, 1)");
  }
  const std::string csv_path = a.get("--calibration");
  std::string csv = "split,a,belief_level,all,hidden,near_hidden,beams_all,beams_hidden,beams_near_hidden\n";
  auto csv_row = [&](const std::string& name, double level, double belief_level, const train::Calibration& c,
                     std::size_t j) {
    char b[256];
    std::snprintf(b, sizeof b, "%s,%g,%.7g,%.6f,%.6f,%.6f,%lld,%lld,%lld\n", name.c_str(), level, belief_level,
                  c.fraction(0, j), c.fraction(1, j), c.fraction(2, j), c.beams[0], c.beams[1], c.beams[2]);
    csv += b;
  };
  auto print_level = [](const std::string& name, double level, const train::Calibration& c, std::size_t j) {
    std::printf("calibration %s a %g all %.4f hidden %.4f near_hidden %.4f\n", name.c_str(), level, c.fraction(0, j),
                c.fraction(1, j), c.fraction(2, j));
  };
  auto print_beams = [](const std::string& name, const train::Calibration& c) {
    std::printf("calibration %s beams all %lld hidden %lld near_hidden %lld\n", name.c_str(), c.beams[0], c.beams[1], c.beams[2]);
  };
  const std::string storage = meta(view, "weight_storage", "float");
  cli::with_head_spec(beams, meta(view, "skip", "add"), meta(view, "gamma", "2"), head, [&](auto float_spec) {
   cli::with_weight_storage(float_spec, storage, [&](auto spec) {
    using S = decltype(spec);
    auto net = std::make_unique<Network<S>>();
    if (const Status s = io::load_safetensors(bytes.data(), bytes.size(), *net); !s) throw Failure(weights + ": " + s.message());
    for (const auto& [name, files] : sets) {
      train::Dataset<float> d;
      Status s = train::load_dataset(files.x, files.y, max_range, d);
      if (s && !files.mask.empty()) s = train::apply_label_mask(files.mask, d);
      if (!s) throw Failure(s.message());
      if (d.beams != S::beams)
        throw Failure(files.x + " has " + std::to_string(d.beams) + " beams; the network takes " + std::to_string(S::beams));
      const train::Score sc = train::evaluate(*net, d, threads);
      std::printf("split %s samples %d rmsle %.6f baseline_rmsle %.6f", name.c_str(), sc.samples, sc.rmsle, sc.baseline);
      if constexpr (is_distribution_head<typename S::head>) {
        // The asked levels a, and the belief's level the front end reads each through (risk_calibration.hpp).
        const auto grid = train::calibration_grid();
        std::vector<double> belief_levels;
        for (const double level : grid)
          belief_levels.push_back(uncalibrated ? level : double(net->risk_calibration().belief_level(typename S::scalar(level))));
        const train::Calibration c = train::evaluate_belief(*net, d, belief_levels, max_range, threads, truncated);
        std::printf(" %s %.6f\n", truncated ? "truncated_nll" : "nll", c.mean_loss());
        for (std::size_t j = 0; j < grid.size(); ++j) {
          for (const double printed : {0.01, 0.05, 0.1, 0.5})
            if (grid[j] == printed) print_level(name, grid[j], c, j);
          csv_row(name, grid[j], belief_levels[j], c, j);
        }
        print_beams(name, c);
      } else {
        const train::Calibration c = train::evaluate_point(*net, d, pinball ? q : 0.5, max_range, threads);
        if (pinball) {
          std::printf(" pinball %.6f quantile %g\n", c.mean_loss(), q);
          print_level(name, q, c, 0);
          print_beams(name, c);
        } else {
          std::printf("\n");
        }
        csv_row(name, pinball ? q : NAN, pinball ? q : NAN, c, 0);
      }
    }
   });
  });
  if (!csv_path.empty()) {
    std::FILE* f = std::fopen(csv_path.c_str(), "wb");
    if (!f || std::fwrite(csv.data(), 1, csv.size(), f) != csv.size() || std::fclose(f) != 0)
      throw Failure("cannot write '" + csv_path + "'");
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return cli::guarded("hallucinate-eval", [&] { return run(argc, argv); }); }
