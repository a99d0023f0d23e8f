// The specs every tool compiles in, listed once, and the one dispatcher from run-time settings to a
// compiled spec: the Table I configurations (N = 126, the authors' code, AuthorsSpec, or 128, the
// paper's text, PaperSpec; skip add or none; the four gammas) and the distributional heads (the
// authors' shape, skip add, gamma 2: LaplaceSpec, MixtureSpec, DeepMixtureSpec). The CLI's per-family
// factories (models_*.cpp) and the trainer's with_head_spec (tools/train/cli_common.hpp) both call
// with_family_spec.
#pragma once

#include <ratio>
#include <tuple>
#include <type_traits>

#include <hallucinate/head.hpp>
#include <hallucinate/spec.hpp>

namespace hallucinate::cli {

using Table1Gammas = std::tuple<std::ratio<1, 2>, std::ratio<1>, std::ratio<2>, std::ratio<4>>;
inline constexpr const char* table1_gammas_text = "1/2, 1, 2 or 4";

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

// How a compiled spec keeps its weights (layers/weight_storage.hpp); a file's metadata weight_storage.
enum class StorageKind { scalar, fp16, int8 };
template <class S>
constexpr StorageKind storage_of() {
  return std::is_same<typename S::weight_storage, Fp16>::value   ? StorageKind::fp16
         : std::is_same<typename S::weight_storage, Int8>::value ? StorageKind::int8
                                                                  : StorageKind::scalar;
}

// What selects a compiled spec: N, skip mode, gamma = gamma_num / gamma_den, the head (head.hpp) and
// the weight storage.
struct ModelShape {
  int beams = 126;
  Skip skip = Skip::add;
  int gamma_num = 2, gamma_den = 1;
  HeadKind head = HeadKind::point;
  int components = 1;  // a mixture's K
  int depth = 4;       // encoder levels: 4 (16-32-64-128, the authors'), 5 (DeepMixtureSpec)
  int width = 16;      // the first level's channels: 16 (the authors', DeepMixtureSpec), 32 (WideMixtureSpec)
  StorageKind storage = StorageKind::scalar;
};

inline bool operator==(const ModelShape& a, const ModelShape& b) {
  return a.beams == b.beams && a.skip == b.skip && a.gamma_num == b.gamma_num && a.gamma_den == b.gamma_den &&
         a.head == b.head && a.components == b.components && a.depth == b.depth && a.width == b.width &&
         a.storage == b.storage;
}

// The shape of a compiled spec.
template <class S>
constexpr ModelShape shape_of() {
  return ModelShape{S::beams, S::skip, int(S::gamma::num), int(S::gamma::den), S::head::kind, S::head::components,
                    S::depth, S::out_channels(0), storage_of<S>()};
}

// The compiled specs in families, one translation unit each in the CLI (compile time and memory
// stay per file): the four Table I (N, skip) families with their four gammas, the distributional
// heads on the authors' shape, skip add, gamma 2, and the two shipped models' shapes (DefaultSpec, the
// paper's configuration; DeepMixtureSpec, the shipped model) with fp16 and int8 weights.
enum class SpecFamily { authors_add, authors_none, paper_add, paper_none, heads, smaller_weights };

namespace detail {
template <int Beams, Skip SkipMode, class Gammas>
struct table1_family;
template <int Beams, Skip SkipMode, class... G>
struct table1_family<Beams, SkipMode, std::tuple<G...>> {
  using type = std::tuple<Table1Spec<Beams, SkipMode, G>...>;
};
template <int Beams, Skip SkipMode>
using table1_family_t = typename table1_family<Beams, SkipMode, Table1Gammas>::type;
}  // namespace detail

template <SpecFamily Family>
using FamilySpecs = std::conditional_t<
    Family == SpecFamily::authors_add, detail::table1_family_t<126, Skip::add>,
    std::conditional_t<
        Family == SpecFamily::authors_none, detail::table1_family_t<126, Skip::none>,
        std::conditional_t<Family == SpecFamily::paper_add, detail::table1_family_t<128, Skip::add>,
                           std::conditional_t<Family == SpecFamily::paper_none, detail::table1_family_t<128, Skip::none>,
                                              std::conditional_t<Family == SpecFamily::heads,
                                                                 std::tuple<LaplaceSpec, MixtureSpec, DeepMixtureSpec, WideMixtureSpec>,
                                                                 std::tuple<DefaultSpec::with_weight_storage<Fp16>,
                                                                            DefaultSpec::with_weight_storage<Int8>,
                                                                            DeepMixtureSpec::with_weight_storage<Fp16>,
                                                                            DeepMixtureSpec::with_weight_storage<Int8>>>>>>>;

// The one dispatcher from run-time settings to a compiled spec: calls f(Spec{}) for the spec of
// family Family whose shape_of is `shape`; false, f not called, if it has none.
template <SpecFamily Family, class F>
bool with_family_spec(const ModelShape& shape, F&& f) {
  bool called = false;
  auto one = [&](auto spec) {
    if (!called && shape == shape_of<decltype(spec)>()) {
      f(spec);
      called = true;
    }
  };
  std::apply([&](auto... spec) { (one(spec), ...); }, FamilySpecs<Family>{});
  return called;
}

}  // namespace hallucinate::cli
