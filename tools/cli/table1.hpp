// The Table I configurations every tool compiles in, listed once: N = 126 (the authors' code,
// AuthorsSpec) or 128 (the paper's text, PaperSpec), skip add or none, and the four gammas. The CLI's
// per-family factories and the trainer's dispatcher both choose from these lists.
#pragma once

#include <ratio>
#include <tuple>
#include <type_traits>

#include <hallucinate/spec.hpp>

namespace hallucinate::cli {

using Table1Gammas = std::tuple<std::ratio<1, 2>, std::ratio<1>, std::ratio<2>, std::ratio<4>>;
inline constexpr const char* table1_gammas_text = "1/2, 1, 2 or 4";

// Calls f(std::ratio<num, den>{}) if num / den (reduced) is a Table I gamma; false, f not called, if not.
template <class F>
bool with_table1_gamma(int num, int den, F&& f) {
  bool called = false;
  auto one = [&](auto gamma) {
    using G = decltype(gamma);
    if (!called && num == G::num && den == G::den) {
      f(gamma);
      called = true;
    }
  };
  std::apply([&](auto... gamma) { (one(gamma), ...); }, Table1Gammas{});
  return called;
}

// The reduced num / den of the Table I gamma within 1e-9 of g; false for any other value.
inline bool table1_gamma_of(double g, int& num, int& den) {
  bool found = false;
  auto one = [&](auto gamma) {
    using G = decltype(gamma);
    const double d = g - double(G::num) / double(G::den);
    if (!found && d < 1e-9 && d > -1e-9) {
      num = int(G::num);
      den = int(G::den);
      found = true;
    }
  };
  std::apply([&](auto... gamma) { (one(gamma), ...); }, Table1Gammas{});
  return found;
}

// The float spec of a Table I family: N = 126 is the authors' shape, N = 128 the paper's.
template <int Beams, Skip SkipMode, class Gamma>
using Table1Spec = std::conditional_t<Beams == 126, AuthorsSpec<SkipMode, Gamma, float>, PaperSpec<SkipMode, Gamma, float>>;

}  // namespace hallucinate::cli
