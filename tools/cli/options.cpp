#include "options.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

namespace hallucinate::cli {

const char* usage() {
  return "usage: hallucinate [--weights FILE] [--format text|carmen|npy] [--output FILE] [--mode fused|raw]\n"
         "                   [--fov DEG] [--resolution DEG] [--max-range M] [--beams N --skip none|add --gamma G]\n"
         "                   [--svg FILE] [--truth FILE] [--overlap BEAMS] [--risk A] [--far D:B] [--uncalibrated-risk]\n"
         "                   [--spread FILE] [--verbose] [INPUT]\n"
         "Reads laser scans (INPUT or '-' for stdin; default stdin), writes the ranges to the nearest obstacle\n"
         "at any height the robot could hit, in the input's format. See docs/cli.md.\n";
}

namespace {

bool to_double(const char* text, double& v) {
  const char* end = text + std::strlen(text);
  const auto r = std::from_chars(text, end, v);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(v);
}
bool to_int(const char* text, int& v) {
  const char* end = text + std::strlen(text);
  const auto r = std::from_chars(text, end, v);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace

bool parse_options(int argc, char** argv, Options& o, std::string& error) {
  bool have_input = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char*& v) {
      if (i + 1 >= argc) {
        error = arg + " needs a value";
        return false;
      }
      v = argv[++i];
      return true;
    };
    auto positive = [&](std::optional<double>& slot) {
      const char* v;
      double d = 0;
      if (!value(v)) return false;
      if (!to_double(v, d) || !(d > 0)) {
        error = arg + " '" + v + "' is not a positive number";
        return false;
      }
      slot = d;
      return true;
    };
    const char* v = nullptr;
    if (arg == "-h" || arg == "--help") {
      o.help = true;
    } else if (arg == "-v" || arg == "--verbose") {
      o.verbose = true;
    } else if (arg == "--weights") {
      if (!value(v)) return false;
      o.weights = v;
    } else if (arg == "--format") {
      Format f;
      if (!value(v)) return false;
      if (!parse_format(v, f)) {
        error = std::string("--format '") + v + "': expected text, carmen or npy";
        return false;
      }
      o.format = f;
    } else if (arg == "--output" || arg == "-o") {
      if (!value(v)) return false;
      o.output = v;
    } else if (arg == "--mode") {
      if (!value(v)) return false;
      if (std::strcmp(v, "raw") != 0 && std::strcmp(v, "fused") != 0) {
        error = std::string("--mode '") + v + "': expected fused or raw";
        return false;
      }
      o.raw = std::strcmp(v, "raw") == 0;
    } else if (arg == "--fov") {
      if (!positive(o.fov_deg)) return false;
    } else if (arg == "--resolution") {
      if (!positive(o.resolution_deg)) return false;
    } else if (arg == "--max-range") {
      std::optional<double> m;
      if (!positive(m)) return false;
      o.max_range = *m;
    } else if (arg == "--beams") {
      int n = 0;
      if (!value(v)) return false;
      if (!to_int(v, n) || (n != 126 && n != 128)) {
        error = std::string("--beams '") + v + "': the compiled networks take 126 (authors' code) or 128 (paper)";
        return false;
      }
      o.shape.beams = n;
    } else if (arg == "--skip") {
      if (!value(v)) return false;
      if (std::strcmp(v, "add") != 0 && std::strcmp(v, "none") != 0) {
        error = std::string("--skip '") + v + "': expected add or none";
        return false;
      }
      o.shape.skip = std::strcmp(v, "add") == 0 ? Skip::add : Skip::none;
    } else if (arg == "--gamma") {
      int n, d;
      if (!value(v)) return false;
      if (!parse_gamma(v, n, d)) {
        error = std::string("--gamma '") + v + "': Table I's gammas are 1/2, 1, 2 and 4";
        return false;
      }
      o.shape.gamma = v;
    } else if (arg == "--svg") {
      if (!value(v)) return false;
      o.svg = v;
    } else if (arg == "--truth") {
      if (!value(v)) return false;
      o.truth = v;
    } else if (arg == "--overlap") {
      if (!value(v)) return false;
      if (!to_int(v, o.overlap) || o.overlap < 0) {
        error = std::string("--overlap '") + v + "' is not a number of beams >= 0";
        return false;
      }
    } else if (arg == "--risk") {
      double a = 0;
      if (!value(v)) return false;
      if (!to_double(v, a) || !(a >= 0.001 && a <= 0.999)) {
        error = std::string("--risk '") + v + "': a probability in [0.001, 0.999] (0.5: the median, 0.05: conservative)";
        return false;
      }
      o.risk = a;
    } else if (arg == "--far") {
      if (!value(v)) return false;
      RiskLevels checked;
      if (!parse_far(v, "--far", checked, error)) return false;
      o.far = v;
    } else if (arg == "--uncalibrated-risk") {
      o.uncalibrated_risk = true;
    } else if (arg == "--spread") {
      if (!value(v)) return false;
      o.spread = v;
    } else if (arg.size() > 1 && arg[0] == '-') {
      error = "unknown option '" + arg + "'";
      return false;
    } else {
      if (have_input) {
        error = "more than one INPUT given ('" + o.input + "' and '" + arg + "')";
        return false;
      }
      o.input = arg;
      have_input = true;
    }
  }
  return true;
}

}  // namespace hallucinate::cli
