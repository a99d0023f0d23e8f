// Shared by hallucinate-train and hallucinate-eval: argument reading, one-line errors, and the
// choice of compile-time network spec from run-time settings (head, skip, gamma, beams).
#pragma once

#include <algorithm>
#include <cmath>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <ratio>
#include <stdexcept>
#include <string>
#include <vector>

#include <hallucinate/io/metadata.hpp>
#include <hallucinate/spec.hpp>

#include "../cli/table1.hpp"

namespace hallucinate::cli {

// A usage or input problem: printed as one line, exit status 2 (usage) or 1 (data).
struct Failure : std::runtime_error {
  int code;
  Failure(const std::string& what, int c = 1) : std::runtime_error(what), code(c) {}
};

// --name value and --flag arguments; every option must be known, given at most once (or repeatable).
class Args {
 public:
  Args(int argc, char** argv, const std::vector<std::string>& valued, const std::vector<std::string>& flags,
       const std::vector<std::string>& repeatable = {}) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto is = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), a) != v.end(); };
      if (is(flags)) {
        values_[a].push_back("1");
      } else if (is(valued) || is(repeatable)) {
        if (i + 1 >= argc) throw Failure(a + " needs a value", 2);
        if (!is(repeatable) && values_.count(a)) throw Failure(a + " given twice", 2);
        values_[a].push_back(argv[++i]);
      } else {
        throw Failure("unknown argument '" + a + "' (see --help)", 2);
      }
    }
  }
  bool has(const std::string& k) const { return values_.count(k) != 0; }
  std::string get(const std::string& k, const std::string& fallback = "") const {
    return has(k) ? values_.at(k).front() : fallback;
  }
  std::vector<std::string> all(const std::string& k) const { return has(k) ? values_.at(k) : std::vector<std::string>{}; }
  double number(const std::string& k, double fallback) const {
    if (!has(k)) return fallback;
    const std::string v = get(k);
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(d)) throw Failure(k + " '" + v + "' is not a number", 2);
    return d;
  }
  long long integer(const std::string& k, long long fallback, long long min, long long max) const {
    if (!has(k)) return fallback;
    const std::string v = get(k);
    char* end = nullptr;
    const long long n = std::strtoll(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < min || n > max)
      throw Failure(k + " '" + v + "' is not an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]", 2);
    return n;
  }

 private:
  std::map<std::string, std::vector<std::string>> values_;
};

inline bool file_exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) std::fclose(f);
  return f != nullptr;
}

// The compiled specs these programs are built with (table1.hpp's with_family_spec): the authors'
// N = 126 in every Table I configuration and with the distributional heads, and the paper's N = 128
// where HALLUCINATE_TRAIN_PAPER_SHAPE is defined. Calls f(Spec{}); false if `shape` has none.
template <class F>
bool with_built_spec(const ModelShape& shape, F&& f) {
  if (with_family_spec<SpecFamily::authors_add>(shape, f) || with_family_spec<SpecFamily::authors_none>(shape, f) ||
      with_family_spec<SpecFamily::heads>(shape, f))
    return true;
#ifdef HALLUCINATE_TRAIN_PAPER_SHAPE
  return with_family_spec<SpecFamily::paper_add>(shape, f) || with_family_spec<SpecFamily::paper_none>(shape, f);
#else
  return false;
#endif
}

// Calls f(Spec{}) for the float Table I spec with these settings (the authors' N = 126 shape, or the
// paper's N = 128 where built in), or throws a Failure naming what is not supported.
template <class F>
void with_spec(int beams, const std::string& skip, const std::string& gamma, F&& f) {
  if (skip != "add" && skip != "none") throw Failure("skip must be 'add' or 'none', not '" + skip + "'", 2);
#ifdef HALLUCINATE_TRAIN_PAPER_SHAPE
  const bool built = beams == 126 || beams == 128;
#else
  const bool built = beams == 126;
#endif
  if (!built)
    throw Failure("the data has " + std::to_string(beams) + " beams; this program is built for the authors' 126", 1);
  double g = 0;
  int num = 0, den = 0;
  if (!io::detail::parse_ratio(gamma, g) || !table1_gamma_of(g, num, den))
    throw Failure(std::string("gamma must be ") + table1_gammas_text + " (Table I), not '" + gamma + "'", 2);
  if (!with_built_spec(ModelShape{beams, skip == "add" ? Skip::add : Skip::none, num, den}, f))
    throw Failure("no compiled network for " + std::to_string(beams) + " beams, skip " + skip + ", gamma " + gamma, 1);
}

// The heads the programs train and evaluate: the point head in every Table I configuration, and
// the distributional heads (head.hpp) on the authors' N = 126 shape with skip add and gamma 2
// (LaplaceSpec, MixtureSpec).
// mixture2_deep: the mixture head on DeepMixtureSpec (five levels, 16-32-64-128-256 channels);
// mixture2_wide: on WideMixtureSpec (the same levels at 32-64-128-256-512).
inline constexpr const char* head_options_text = "point, laplace, mixture2, mixture2_deep or mixture2_wide";
inline bool is_head_option(const std::string& h) {
  return h == "point" || h == "laplace" || h == "mixture2" || h == "mixture2_deep" || h == "mixture2_wide";
}
inline constexpr const char* deep_channels_text = "16,32,64,128,256";
inline constexpr const char* wide_channels_text = "32,64,128,256,512";

// A weights file's "head" / "components" metadata as a --head value (point when absent).
inline std::string head_option_of(const std::string& head, const std::string& components,
                                  const std::string& channels = "") {
  if (head.empty() || head == "point") return "point";
  if (head == "laplace") return "laplace";
  if (head == "laplace_mixture" && components == "2")
    return channels == deep_channels_text ? "mixture2_deep" : channels == wide_channels_text ? "mixture2_wide" : "mixture2";
  throw Failure("head '" + head + "'" + (components.empty() ? "" : " with " + components + " components") +
                " is not one this program is built for (" + head_options_text + ")");
}

// f(Spec{}) for FloatSpec with the weights a file's metadata weight_storage names ("float", "fp16",
// "int8"); fp16 and int8 are built for the two shipped models' specs (table1.hpp's smaller_weights).
template <class FloatSpec, class F>
void with_weight_storage(FloatSpec, const std::string& storage, F&& f) {
  if (storage == "float") return f(FloatSpec{});
  if (storage != "fp16" && storage != "int8")
    throw Failure("metadata weight_storage '" + storage + "' is not fp16 or int8");
  if constexpr (std::is_same<FloatSpec, DefaultSpec>::value || std::is_same<FloatSpec, DeepMixtureSpec>::value) {
    if (storage == "fp16") return f(typename FloatSpec::template with_weight_storage<Fp16>{});
    return f(typename FloatSpec::template with_weight_storage<Int8>{});
  } else {
    throw Failure(storage + " weights are built for the paper's configuration (DefaultSpec) and the shipped model "
                  "(DeepMixtureSpec) only");
  }
}

// with_spec, with the head: calls f(Spec{}) for the float spec of these settings.
template <class F>
void with_head_spec(int beams, const std::string& skip, const std::string& gamma, const std::string& head, F&& f) {
  if (!is_head_option(head)) throw Failure(std::string("--head must be ") + head_options_text + ", not '" + head + "'", 2);
  if (head == "point") return with_spec(beams, skip, gamma, f);
  double g = 0;
  if (skip != "add" || !io::detail::parse_ratio(gamma, g) || g != 2.0)
    throw Failure("the " + head + " head is built for skip add and gamma 2 only, not skip " + skip + ", gamma " + gamma, 2);
  if (beams != 126)
    throw Failure("the data has " + std::to_string(beams) + " beams; the " + head + " head is built for the authors' 126", 1);
  const ModelShape shape = head == "laplace"         ? shape_of<LaplaceSpec>()
                           : head == "mixture2_deep" ? shape_of<DeepMixtureSpec>()
                           : head == "mixture2_wide" ? shape_of<WideMixtureSpec>()
                                                     : shape_of<MixtureSpec>();
  if (!with_built_spec(shape, f)) throw Failure("no compiled network for the " + head + " head", 1);
}

template <class F>
int guarded(const char* program, F&& body) {
  try {
    return body();
  } catch (const Failure& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return e.code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace hallucinate::cli
