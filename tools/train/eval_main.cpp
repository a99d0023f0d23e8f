// hallucinate-eval: the paper's test figure (RMSLE on scaled values, mean over batches of 32) of a
// weights file on .npy pairs, beside the raw-laser baseline (predict y = x).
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
    "usage: hallucinate-eval --weights FILE (--data DIR [--split NAME]... | --x F --y F) [--threads 2]\n"
    "--data DIR reads DIR/NAME_{x,y}.npy for each --split (default: test). One line per split:\n"
    "  split NAME samples N rmsle R baseline_rmsle B\n";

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
  cli::Args a(argc, argv, {"--weights", "--data", "--x", "--y", "--threads"}, {}, {"--split"});
  const std::string weights = a.get("--weights");
  if (weights.empty()) throw Failure("--weights FILE is required", 2);
  std::vector<std::pair<std::string, std::pair<std::string, std::string>>> sets;
  if (a.has("--data")) {
    if (a.has("--x") || a.has("--y")) throw Failure("give --data or --x/--y, not both", 2);
    auto splits = a.all("--split");
    if (splits.empty()) splits.push_back("test");
    for (const auto& s : splits) sets.push_back({s, {a.get("--data") + "/" + s + "_x.npy", a.get("--data") + "/" + s + "_y.npy"}});
  } else {
    if (!a.has("--x") || !a.has("--y")) throw Failure("no data: give --data DIR or --x and --y", 2);
    sets.push_back({"given", {a.get("--x"), a.get("--y")}});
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
  cli::with_spec(beams, meta(view, "skip", "add"), meta(view, "gamma", "2"), [&](auto spec) {
    using S = decltype(spec);
    auto net = std::make_unique<Network<S>>();
    if (const Status s = io::load_safetensors(bytes.data(), bytes.size(), *net); !s) throw Failure(weights + ": " + s.message());
    for (const auto& [name, files] : sets) {
      train::Dataset<float> d;
      if (const Status s = train::load_dataset(files.first, files.second, max_range, d); !s) throw Failure(s.message());
      if (d.beams != S::beams)
        throw Failure(files.first + " has " + std::to_string(d.beams) + " beams; the network takes " + std::to_string(S::beams));
      const train::Score sc = train::evaluate(*net, d, threads);
      std::printf("split %s samples %d rmsle %.6f baseline_rmsle %.6f\n", name.c_str(), sc.samples, sc.rmsle, sc.baseline);
    }
  });
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return cli::guarded("hallucinate-eval", [&] { return run(argc, argv); }); }
