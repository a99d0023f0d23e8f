// The hallucinate-sim command line, as a function so tests can run it in-process.
#pragma once

#include <cstdlib>
#include <ostream>
#include <string>
#include <vector>

#include "hallucinate_sim/dataset.hpp"
#include "hallucinate_sim/demo_files.hpp"
#include "hallucinate_sim/record.hpp"

namespace hallucinate::sim {

inline const char* cli_usage() {
  return "usage:\n"
         "  hallucinate-sim generate --recipe FILE --out DIR [--beams N] [--seed S] [--text] [--split NAME]... [--quiet]\n"
         "  hallucinate-sim demos --out DIR [--beams N] [--seed S] [--name NAME]...\n"
         "  hallucinate-sim check --recipe FILE\n"
         "  hallucinate-sim record --recipe FILE --split NAME --out DIR [--minutes 10] [--rate 2] [--speed 0.5]\n"
         "                         [--beams 541] [--quiet]\n"
         "  hallucinate-sim list-demos\n"
         "generate: writes SPLIT_x.npy, SPLIT_y.npy (float32 [count, N]), SPLIT_pose.npy, SPLIT_scene.npy,\n"
         "          SPLIT_x.txt / SPLIT_y.txt with --text, and manifest.txt (see docs/dataset.md)\n"
         "record:   a drive through the split's rooms (one building) as a robot logs it: recording.txt,\n"
         "          scans.npy, depth.npy, poses.npy, truth.npy, room.npy (docs/finetune.md)\n"
         "demos:    writes NAME.svg, NAME_x.txt, NAME_y.txt (one scan per line) and NAME.scene per demo scene\n";
}

// Returns the process exit code; errors are one line on `err`.
inline int cli_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    (args.empty() ? err : out) << cli_usage();
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  std::string recipe, out_dir;
  GenerateOptions opt;
  std::vector<std::string> names;
  std::uint64_t seed = 2018;
  std::size_t beams = 126;
  bool quiet = false;
  RecordOptions record;
  bool beams_given = false;
  try {
    auto parse_real = [](const std::string& flag, const std::string& v) {
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(d > 0) || !(d < 1e6)) throw std::runtime_error("bad value '" + v + "' for " + flag + " (a positive number)");
      return d;
    };
    auto parse_count = [](const std::string& flag, const std::string& v, unsigned long long max) {
      char* end = nullptr;
      const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || v[0] == '-' || *end != '\0' || n > max)
        throw std::runtime_error("bad value '" + v + "' for " + flag);
      return n;
    };
    for (std::size_t i = 1; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::runtime_error("missing value after " + a);
        return args[++i];
      };
      if (a == "--recipe") recipe = value();
      else if (a == "--out") out_dir = value();
      else if (a == "--beams") {
        opt.beams = beams = static_cast<std::size_t>(parse_count(a, value(), 720));
        beams_given = true;
      }
      else if (a == "--minutes") record.minutes = parse_real(a, value());
      else if (a == "--rate") record.drive.rate = parse_real(a, value());
      else if (a == "--speed") record.drive.speed = parse_real(a, value());
      else if (a == "--seed") opt.seed = seed = parse_count(a, value(), ~0ULL);
      else if (a == "--text") opt.text_output = true;
      else if (a == "--split") {
        opt.only_splits.push_back(value());
        record.split = opt.only_splits.back();
      }
      else if (a == "--name") names.push_back(value());
      else if (a == "--quiet") quiet = true;
      else throw std::runtime_error("unknown option '" + a + "'\n" + cli_usage());
    }
    if (cmd == "list-demos") {
      for (const DemoScene& d : demo_scenes()) out << d.name << "  " << d.description << "\n";
      return 0;
    }
    if (cmd == "check") {
      if (recipe.empty()) throw std::runtime_error("check needs --recipe FILE");
      const Recipe r = load_recipe(recipe);
      std::size_t total = 0;
      for (const SplitSpec& s : r.splits) {
        out << s.name << ": " << s.pairs() << " pairs from " << s.scenes << " scenes (mix " << s.mix << ")\n";
        total += s.pairs();
      }
      out << "total: " << total << " pairs, " << r.laser.beams << " beams\n";
      return 0;
    }
    if (cmd == "generate") {
      if (recipe.empty() || out_dir.empty()) throw std::runtime_error("generate needs --recipe FILE and --out DIR");
      const Recipe r = load_recipe(recipe);
      opt.out_dir = out_dir;
      opt.log = quiet ? nullptr : &err;
      generate_dataset(r, opt);
      return 0;
    }
    if (cmd == "record") {
      if (recipe.empty() || out_dir.empty() || opt.only_splits.size() != 1)
        throw std::runtime_error("record needs --recipe FILE, one --split NAME and --out DIR");
      Recipe r = load_recipe(recipe);
      if (opt.seed) r.seed = *opt.seed;
      record.out_dir = out_dir;
      if (beams_given) record.beams = beams;
      record.log = quiet ? nullptr : &err;
      record_drive(r, record);
      return 0;
    }
    if (cmd == "demos") {
      if (out_dir.empty()) throw std::runtime_error("demos needs --out DIR");
      if (beams == 0 || static_cast<double>(beams) * deg(0.5) > two_pi + 1e-9) throw std::runtime_error("--beams must be 1..720");
      write_demos(out_dir, beams, seed, names, quiet ? nullptr : &err);
      return 0;
    }
    throw std::runtime_error("unknown command '" + cmd + "'\n" + cli_usage());
  } catch (const std::exception& e) {
    err << "hallucinate-sim: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hallucinate::sim
