// Network<Spec>: the read-only, loaded weights; Network<Spec>::Workspace: one caller's scratch memory.
// infer() and hallucinate() are noexcept, allocation-free, and run the same instructions for any input.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

#include "gamma.hpp"
#include "head.hpp"
#include "layers/activation.hpp"
#include "layers/conv_layer.hpp"
#include "layers/guard.hpp"
#include "layers/isa.hpp"
#include "risk_calibration.hpp"
#include "scan_traits.hpp"
#include "spec.hpp"

namespace hallucinate {

namespace detail {
// Layer l's type, built from its row of the layer table.
template <class S, int l>
struct layer_of {
  static constexpr LayerDescription d = S::layer(l);
  using type = ConvLayer<d.kind, typename S::scalar, d.in_channels, d.out_channels, d.kernel, d.stride, d.padding,
                         d.length_in, d.length_out, typename S::template layer_weight_storage<l>>;
};
// Activation l is the input of layer l (activation 0 is the scan itself), with the margin rows its
// reader reads outside the beams.
template <class S, int l>
struct activation_of {
  static constexpr LayerDescription d = S::layer(l);
  using type = Activation<typename S::scalar, d.length_in, d.in_channels, d.margins.left, d.margins.right>;
};
template <class S, class Seq>
struct tuples;
template <class S, int... l>
struct tuples<S, std::integer_sequence<int, l...>> {
  using layers = std::tuple<typename layer_of<S, l>::type...>;
  using activations = std::tuple<typename activation_of<S, l>::type...>;
};

// A distributional network's risk calibration (risk_calibration.hpp); a point network has no risk
// levels, and this empty base costs it no bytes.
template <class T, bool distribution>
struct RiskLevels {
  constexpr RiskLevels() noexcept = default;
  constexpr explicit RiskLevels(const RiskCalibration<T>& c) noexcept : calibration(c) {}
  RiskCalibration<T> calibration{};
};
template <class T>
struct RiskLevels<T, false> {
  constexpr RiskLevels() noexcept = default;
  constexpr explicit RiskLevels(const RiskCalibration<T>&) noexcept {}
  static constexpr RiskCalibration<T> calibration{};  // the identity
};
}  // namespace detail

template <class S>
class Network : private detail::RiskLevels<typename S::scalar, is_distribution_head<typename S::head>> {
  static_assert(spec_is_valid<S>(), "hallucinate: invalid network spec");
  using Levels = detail::RiskLevels<typename S::scalar, is_distribution_head<typename S::head>>;
  using tuples = detail::tuples<S, std::make_integer_sequence<int, S::layers>>;

 public:
  using spec = S;
  using scalar = typename S::scalar;
  static constexpr int beams = S::beams;
  static constexpr int layer_count = S::layers;
  using Scan = std::array<scalar, static_cast<std::size_t>(beams)>;
  using head = typename S::head;
  static constexpr bool distribution = is_distribution_head<head>;
  // A distributional head's per-beam belief (head.hpp): quantile, probability_within, spread.
  using Belief = hallucinate::Belief<scalar, head::components, beams>;
  template <int l>
  using layer_type = typename detail::layer_of<S, l>::type;

  Network() = default;

  // One per thread (or per concurrent caller); holds every intermediate activation.
  class Workspace {
    friend class Network;
    typename tuples::activations activations_{};
    // The last layer's output before the head, position-major (beam i's channels together).
    alignas(64) std::array<scalar, static_cast<std::size_t>(beams) * S::head_channels> raw_output_{};
    struct NoBelief {};
    std::conditional_t<distribution, Belief, NoBelief> belief_{};  // a median's scratch
  };

  // Scaled interface, the network's own: beams in [0, 1] (range / max_range) in, [0, 1] out.
  // Inputs are first made safe: NaN -> 1 (no return, the authors' convention), values above 1 -> 1,
  // negative and denormal values -> 0. For in-range input this is exactly the PyTorch model.
  template <class In, class Out>
  void infer(const In& scaled_in, Out& scaled_out, Workspace& ws) const noexcept {
    check_scans<In, Out>();
    run(scaled_in.data(), scalar(1), scaled_out.data(), scalar(1), ws);
  }
  // The same on raw pointers to beams values each, for run-time buffers already checked by the caller.
  void infer(const scalar* scaled_in, scalar* scaled_out, Workspace& ws) const noexcept {
    run(scaled_in, scalar(1), scaled_out, scalar(1), ws);
  }

  // Metres in, metres out: ranges are divided by max_range() on the way in and multiplied on the way out.
  template <class In, class Out>
  void hallucinate(const In& ranges, Out& hallucinated, Workspace& ws) const noexcept {
    check_scans<In, Out>();
    run(ranges.data(), scalar(1) / max_range_, hallucinated.data(), max_range_, ws);
  }
  void hallucinate(const scalar* ranges, scalar* hallucinated, Workspace& ws) const noexcept {
    run(ranges, scalar(1) / max_range_, hallucinated, max_range_, ws);
  }

  // A distributional head's whole belief: scaled (infer_belief) or in metres (hallucinate_belief).
  // infer and hallucinate above give its own median (the PyTorch model's); hallucinate_at_risk the
  // range r_a with P(true range < r_a) = a: head.hpp's quantile at the level risk_calibration() maps a
  // to (the level itself when the weights carry no calibration).
  void infer_belief(const scalar* scaled_in, Belief& belief, Workspace& ws) const noexcept {
    static_assert(distribution, "hallucinate: infer_belief needs a distributional head (head.hpp)");
    forward(scaled_in, scalar(1), ws);
    decode_belief<head, scalar, beams>(ws.raw_output_.data(), scalar(1), belief);
  }
  void hallucinate_belief(const scalar* ranges, Belief& belief, Workspace& ws) const noexcept {
    static_assert(distribution, "hallucinate: hallucinate_belief needs a distributional head (head.hpp)");
    forward(ranges, scalar(1) / max_range_, ws);
    decode_belief<head, scalar, beams>(ws.raw_output_.data(), max_range_, belief);
  }
  void hallucinate_at_risk(const scalar* ranges, scalar risk, scalar* hallucinated, Workspace& ws) const noexcept {
    static_assert(distribution, "hallucinate: hallucinate_at_risk needs a distributional head (head.hpp)");
    hallucinate_belief(ranges, ws.belief_, ws);
    quantile(ws.belief_, Levels::calibration.belief_level(risk), hallucinated);
  }

  // Split over several threads: infer_part in split.hpp.

  // The instruction set the layers run (layers/isa.hpp): on x86 builds without AVX2 in their flags,
  // the widest this CPU has (or HALLUCINATE_ISA's), chosen when the network is made; else
  // Isa::native. use_isa picks another one the CPU has (false, nothing changed, if it has not); like
  // loading, not while the network is in use.
  simd::Isa isa() const noexcept { return isa_; }
  bool use_isa(simd::Isa isa) noexcept {
    if (!simd::cpu_has(isa)) return false;
    isa_ = isa;
    return true;
  }

  // The range s that scales metres to [0, 1] (30 m for the paper's S300 lasers).
  scalar max_range() const noexcept { return max_range_; }
  // The weights' map from an asked risk level to their belief's own (risk_calibration.hpp; the
  // identity unless the file carries metadata risk_calibration).
  const RiskCalibration<scalar>& risk_calibration() const noexcept { return Levels::calibration; }
  // False until a loader has filled this network; an unloaded network outputs zeros.
  bool loaded() const noexcept { return loaded_; }

  // The folded layers, read-only; only a NetworkWriter (the loaders) writes them.
  template <int l>
  const layer_type<l>& layer() const noexcept { return std::get<l>(layers_); }

 private:
  template <class In, class Out>
  static constexpr void check_scans() noexcept {
    static_assert(scan_traits<In>::is_scan && scan_traits<Out>::is_scan,
                  "hallucinate: scans are std::array<scalar, N> or (with hallucinate/eigen.hpp) fixed-size "
                  "Eigen vectors");
    static_assert(spec_check::scan_length_must_equal_network_beams<scan_traits<In>::beams, beams>::ok, "");
    static_assert(spec_check::scan_length_must_equal_network_beams<scan_traits<Out>::beams, beams>::ok, "");
    static_assert(std::is_same<typename scan_traits<In>::scalar, scalar>::value &&
                      std::is_same<typename scan_traits<Out>::scalar, scalar>::value,
                  "hallucinate: the scan's scalar type differs from the network's");
  }

  void forward(const scalar* in, scalar in_scale, Workspace& ws) const noexcept {
    guard_input<scalar, beams>(in, in_scale, std::get<0>(ws.activations_).row(0));
    wrap_margins<0>(ws);
    simd::run_with(isa_, [&](auto width) { run_layer<0, decltype(width)>(ws); });
  }
  void run(const scalar* in, scalar in_scale, scalar* out, scalar out_scale, Workspace& ws) const noexcept {
    forward(in, in_scale, ws);
    if constexpr (distribution) {
      decode_belief<head, scalar, beams>(ws.raw_output_.data(), out_scale, ws.belief_);
      quantile(ws.belief_, scalar(0.5), out);
    } else {
      apply_head<typename S::gamma, scalar, beams>(ws.raw_output_.data(), out_scale, out);
    }
  }

  template <int l, class Wd>
  HALLUCINATE_DISPATCH_INLINE void run_layer(Workspace& ws) const noexcept {
    const auto& layer = std::get<l>(layers_);
    const scalar* x = std::get<l>(ws.activations_).row(0);
    constexpr LayerDescription d = S::layer(l);
    if constexpr (d.last) {
      static_assert(d.out_channels == S::head_channels, "hallucinate: the last layer gives the head's channels");
      convolve<false, false, Wd>(layer, x, ws.raw_output_.data(), static_cast<const scalar*>(nullptr));
    } else {
      scalar* y = std::get<l + 1>(ws.activations_).row(0);
      if constexpr (d.skip_source >= 0) {
        convolve<true, true, Wd>(layer, x, y, std::get<d.skip_source + 1>(ws.activations_).row(0));
      } else {
        convolve<true, false, Wd>(layer, x, y, static_cast<const scalar*>(nullptr));
      }
      wrap_margins<l + 1>(ws);
      run_layer<l + 1, Wd>(ws);
    }
  }

  // A ring's margins hold the rows across the seam: the left margin copies the last rows, the right
  // margin the first rows. Linear specs keep zero margins.
  template <int a>
  static void wrap_margins(Workspace& ws) noexcept {
    if constexpr (S::ring) {
      using A = std::tuple_element_t<a, typename tuples::activations>;
      constexpr int n = A::length, c = A::channels;
      static_assert(A::margin_left <= n && A::margin_right <= n,
                    "hallucinate: a ring level is shorter than its margins");
      A& act = std::get<a>(ws.activations_);
      for (int i = 0; i < A::margin_left * c; ++i) act.row(-A::margin_left)[i] = act.row(n - A::margin_left)[i];
      for (int i = 0; i < A::margin_right * c; ++i) act.row(n)[i] = act.row(0)[i];
    }
  }

  // A loaded network as a constant (NetworkWriter::constant, hallucinate-embed --network): where the
  // instruction set is the flags' own the whole object is a constant expression, so a const one lives
  // in read-only memory (a microcontroller's flash) and loading costs no RAM.
  constexpr Network(const typename tuples::layers& layers, scalar max_range,
                    const RiskCalibration<scalar>& calibration) noexcept
      : Levels(calibration), layers_(layers), max_range_(max_range), loaded_(true),
        isa_(HALLUCINATE_DISPATCH ? simd::chosen_isa() : simd::all_isas[0]) {}

  friend struct NetworkWriter;
  typename tuples::layers layers_{};
  scalar max_range_ = scalar(30);
  bool loaded_ = false;
  simd::Isa isa_ = simd::chosen_isa();
};

// The one door through which a network's folded layers and settings are written: the loader
// (io/load.hpp), copy_weights below, and tests that make weights by hand. Inference only reads them.
struct NetworkWriter {
  template <int l, class S>
  static typename Network<S>::template layer_type<l>& layer(Network<S>& net) noexcept {
    return std::get<l>(net.layers_);
  }
  template <class S>
  static void set_max_range(Network<S>& net, typename S::scalar s) noexcept { net.max_range_ = s; }
  template <class S>
  static void set_risk_calibration(Network<S>& net, const RiskCalibration<typename S::scalar>& c) noexcept {
    if constexpr (Network<S>::distribution) net.Network<S>::Levels::calibration = c;  // a point network has none
  }
  template <class S>
  static void set_loaded(Network<S>& net, bool loaded) noexcept { net.loaded_ = loaded; }
  // A loaded network from its folded layers (layer_type<0>, layer_type<1>, ...), as a constant
  // expression: `inline const Network<S> net = NetworkWriter::constant<S>(30.0f, layers...);` is
  // initialised at compile time, no loader runs (the layers were checked when they were written).
  template <class S, class... L>
  static constexpr Network<S> constant(typename S::scalar max_range, const L&... layers) noexcept {
    static_assert(sizeof...(L) == S::layers, "hallucinate: NetworkWriter::constant takes every layer");
    return Network<S>(typename Network<S>::tuples::layers(layers...), max_range, RiskCalibration<typename S::scalar>{});
  }
  // The same with the weights' risk calibration (made, and so checked, by RiskCalibration::from_knots).
  template <class S, class... L>
  static constexpr Network<S> constant(typename S::scalar max_range, const RiskCalibration<typename S::scalar>& calibration,
                                       const L&... layers) noexcept {
    static_assert(sizeof...(L) == S::layers, "hallucinate: NetworkWriter::constant takes every layer");
    return Network<S>(typename Network<S>::tuples::layers(layers...), max_range, calibration);
  }
};

namespace detail {
template <class To, class From, int... l>
void copy_layers(const Network<From>& from, Network<To>& to, std::integer_sequence<int, l...>) noexcept {
  auto one = [&](auto& dst, const auto& src) {
    using D = std::decay_t<decltype(dst)>;
    using F = std::decay_t<decltype(src)>;
    static_assert(D::in_channels == F::in_channels && D::out_channels == F::out_channels && D::kernel == F::kernel &&
                      D::stride == F::stride && D::transposed == F::transposed,
                  "hallucinate: copy_weights needs layers of the same channels, kernel and stride");
    dst.weight = src.weight;
    dst.bias = src.bias;
  };
  (one(NetworkWriter::layer<l>(to), from.template layer<l>()), ...);
}
}  // namespace detail

// Copies the folded weights between two networks whose layers have the same channels, kernel and
// stride, whatever their beam counts: a window network and its ring (ring.hpp), or two window widths.
template <class To, class From>
void copy_weights(const Network<From>& from, Network<To>& to) noexcept {
  static_assert(From::layers == To::layers, "hallucinate: copy_weights needs the same number of layers");
  detail::copy_layers(from, to, std::make_integer_sequence<int, From::layers>{});
  NetworkWriter::set_max_range(to, from.max_range());
  NetworkWriter::set_risk_calibration(to, from.risk_calibration().template as<typename To::scalar>());
  NetworkWriter::set_loaded(to, from.loaded());
}

}  // namespace hallucinate
