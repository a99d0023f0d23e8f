// Runs one inference on one kind of input, inside run_once(), for callgrind to count instructions.
// HEAD: point (the paper's, infer; fp16 and int8: the same network with those weights), or laplace / mixture, whose run_once also decodes the belief and
// takes a quantile, probability_within and the spread: the head.hpp functions a caller runs. For
// those, run_once_head also runs the head alone on last-layer values of the same kind (wider than a
// network gives: up to +-100, infinities, NaN), since the network maps most inputs to similar ones.
// front_end: the scan front end's process() on an S300 instead (run_front_end, below).
// Built for x86-64-v3 (valgrind 3.19 cannot decode AVX-512).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/scan/scan.hpp>

namespace hl = hallucinate;

// The calls counted. Overloads, not a template: callgrind's --toggle-collect='run_once*' matches the
// demangled name, which for a function template starts with its return type.
template <class Net>
inline void calls(const Net& net, const typename Net::Scan& in, typename Net::Scan& out, typename Net::Scan& spread,
                  typename Net::Workspace& ws, typename Net::Belief& belief) {
  if constexpr (Net::distribution) {
    net.infer(in, out, ws);  // the median
    net.hallucinate_at_risk(in.data(), 0.05f, out.data(), ws);
    net.infer_belief(in.data(), belief, ws);
    hl::probability_within(belief, 0.05f, spread.data());
    net.risk_calibration().asked_levels(spread.data(), spread.size());  // as the scan front end reads P(within)
    hl::spread(belief, spread.data());
    hl::quantile(belief, 0.1f, out.data());
  } else {
    (void)spread;
    (void)belief;
    net.infer(in, out, ws);
  }
}
using PointNet = hl::Network<hl::DefaultSpec>;
using LaplaceNet = hl::Network<hl::LaplaceSpec>;
using MixtureNet = hl::Network<hl::MixtureSpec>;
using Fp16Net = hl::Network<hl::DefaultSpec::with_weight_storage<hl::Fp16>>;
using Int8Net = hl::Network<hl::DefaultSpec::with_weight_storage<hl::Int8>>;
#define HALLUCINATE_RUN_ONCE(Net)                                                                                   \
  __attribute__((noinline)) void run_once(const Net& net, const Net::Scan& in, Net::Scan& out, Net::Scan& spread, \
                                          Net::Workspace& ws, Net::Belief& belief) {                                \
    calls(net, in, out, spread, ws, belief);                                                                        \
  }
HALLUCINATE_RUN_ONCE(PointNet)
HALLUCINATE_RUN_ONCE(LaplaceNet)
HALLUCINATE_RUN_ONCE(MixtureNet)
HALLUCINATE_RUN_ONCE(Fp16Net)
HALLUCINATE_RUN_ONCE(Int8Net)

template <class Net>
inline void head_calls(const float* raw, typename Net::Belief& belief, float* out) {
  using H = typename Net::head;
  hl::decode_belief<H, float, Net::beams>(raw, 30.0f, belief);
  hl::quantile(belief, 0.05f, out);
  hl::quantile(belief, 0.5f, out);
  hl::probability_within(belief, 1.5f, out);
  hl::spread(belief, out);
}
// A risk calibration on values of every kind (NaN, infinities, denormals, huge): its inverse map.
template <class Net>
inline void calibration_calls(const Net& net, float* values, std::size_t n) {
  net.risk_calibration().asked_levels(values, n);
}
#define HALLUCINATE_RUN_ONCE_HEAD(Net)                                                                      \
  __attribute__((noinline)) void run_once_head(const Net& net, const float* raw, Net::Belief& belief, float* out, \
                                               float* values, std::size_t n) {                              \
    head_calls<Net>(raw, belief, out);                                                                      \
    calibration_calls(net, values, n);                                                                      \
  }
HALLUCINATE_RUN_ONCE_HEAD(LaplaceNet)
HALLUCINATE_RUN_ONCE_HEAD(MixtureNet)

// The scan front end (scan::Hallucinator) on a SICK S300 (541 beams over 270 degrees: five blended
// windows) with the mixture and both risk levels of the shipped file's kind: r_0.2, r_0.5 where
// r_0.2 reaches 3 m, P(within 1 m) and the spread. The far level is computed for every beam and
// selected without a branch; this counts whether process() as a whole keeps to that.
using FrontEnd = hl::scan::Hallucinator<hl::MixtureSpec, 1024, 1>;
__attribute__((noinline)) void run_once_front_end(const FrontEnd& h, const float* in, float* out, FrontEnd::Workspace& ws) {
  (void)h.process(in, out, ws);
}

bool known_kind(const char* kind, bool front_end) {
  for (const char* k : {"walls", "zeros", "ones", "nan", "inf", "denormal", "huge"})
    if (!std::strcmp(kind, k)) return true;
  return front_end && (!std::strcmp(kind, "near") || !std::strcmp(kind, "far"));
}

float value_of(const char* kind, std::size_t i, float walls) {
  float v = walls;
  if (!std::strcmp(kind, "zeros")) v = 0.0f;
  if (!std::strcmp(kind, "ones")) v = 1.0f;
  if (!std::strcmp(kind, "nan")) v = std::numeric_limits<float>::quiet_NaN();
  if (!std::strcmp(kind, "inf")) v = i % 2 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
  if (!std::strcmp(kind, "denormal")) v = std::numeric_limits<float>::denorm_min() * static_cast<float>(i + 1);
  if (!std::strcmp(kind, "huge")) v = i % 2 ? 3e38f : -3e38f;
  return v;
}

template <class Spec>
int run(const char* weights, const char* kind) {
  using Net = hl::Network<Spec>;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<typename Net::Workspace>();
  auto belief = std::make_unique<typename Net::Belief>();
  if (!hl::io::load_safetensors_file(weights, *net)) return 1;
  typename Net::Scan in{}, out{}, spread{};
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = value_of(kind, i, 0.5f + 0.4f * std::sin(0.3f * static_cast<float>(i)));
  run_once(*net, in, out, spread, *ws, *belief);
  if constexpr (Net::distribution) {
    constexpr std::size_t n = std::size_t(Net::beams) * Spec::head_channels;
    auto raw = std::make_unique<float[]>(n);
    for (std::size_t i = 0; i < n; ++i) raw[i] = value_of(kind, i, 100.0f * std::sin(0.37f * static_cast<float>(i)));
    auto head_out = std::make_unique<float[]>(std::size_t(Net::beams));
    run_once_head(*net, raw.get(), *belief, head_out.get(), raw.get(), n);
  }
  for (float v : out)
    if (!(v >= 0.0f && v <= 1.0f)) return 3;  // the output contract, checked on every kind as well
  for (float v : spread)
    if (!(v >= 0.0f && std::isfinite(v))) return 3;
  return 0;
}

int run_front_end(const char* weights, const char* kind) {
  using Net = hl::Network<hl::MixtureSpec>;
  auto net = std::make_unique<Net>();
  if (!hl::io::load_safetensors_file(weights, *net)) return 1;
  auto h = std::make_unique<FrontEnd>(*net);
  auto ws = std::make_unique<FrontEnd::Workspace>();
  hl::scan::ScanGeometry s300;
  s300.count = 541;
  s300.angle_min = static_cast<float>(-135.0 * hl::scan::degrees);
  s300.angle_increment = static_cast<float>(0.5 * hl::scan::degrees);
  s300.angle_max = static_cast<float>(135.0 * hl::scan::degrees);
  s300.range_min = 0.05f;
  s300.range_max = 29.5f;
  hl::scan::Options o;
  o.risk = 0.2f;
  o.far_risk = 0.5f;
  // near / far: the walls with far_from beyond every beam's r_0.2, or below every one (checked below),
  // so that the far level takes no beam or every beam.
  o.far_from = !std::strcmp(kind, "near") ? 1000.0f : (!std::strcmp(kind, "far") ? 0.001f : 3.0f);
  o.within_distance = 1.0f;
  if (!h->configure(s300, o)) return 1;
  // Ranges in metres: a room's walls at 0.5-12 m, or the kind's special value on every beam.
  std::vector<float> in(541), out(541);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = value_of(kind, i, 6.0f + 5.5f * std::sin(0.05f * static_cast<float>(i)));
  run_once_front_end(*h, in.data(), out.data(), *ws);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (std::isnan(out[i]) && !std::isnan(in[i])) return 3;  // a NaN reading is kept as it came (InvalidBeams)
  // near and far must be what they are named: every beam's r_0.2 within far_from, or every one at or beyond it.
  const float* r = ws->hallucinated();
  const bool near = !std::strcmp(kind, "near"), far = !std::strcmp(kind, "far");
  for (std::size_t i = 0; i < in.size(); ++i)
    if ((near && !(r[i] < o.far_from)) || (far && !(r[i] >= o.far_from))) {
      std::fprintf(stderr, "instruction_count: kind '%s' has beam %zu at %g m against far_from %g\n", kind, i, double(r[i]),
                   double(o.far_from));
      return 4;
    }
  // and the walls mix both: some beams take the far level, some do not.
  int beyond = 0;
  for (std::size_t i = 0; i < in.size(); ++i) beyond += r[i] >= o.far_from;
  if (!std::strcmp(kind, "walls") && (beyond == 0 || beyond == int(in.size()))) {
    std::fprintf(stderr, "instruction_count: the walls put %d of %zu beams beyond far_from; both kinds expected\n", beyond,
                 in.size());
    return 4;
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: instruction_count WEIGHTS KIND [point|laplace|mixture|fp16|int8|front_end]\n");
    return 2;
  }
  const char* head = argc == 4 ? argv[3] : "point";
  if (!known_kind(argv[2], !std::strcmp(head, "front_end"))) {
    std::fprintf(stderr, "instruction_count: unknown input kind '%s'\n", argv[2]);
    return 2;
  }
  if (!std::strcmp(head, "point")) return run<hl::DefaultSpec>(argv[1], argv[2]);
  if (!std::strcmp(head, "laplace")) return run<hl::LaplaceSpec>(argv[1], argv[2]);
  if (!std::strcmp(head, "mixture")) return run<hl::MixtureSpec>(argv[1], argv[2]);
  if (!std::strcmp(head, "fp16")) return run<hl::DefaultSpec::with_weight_storage<hl::Fp16>>(argv[1], argv[2]);
  if (!std::strcmp(head, "int8")) return run<hl::DefaultSpec::with_weight_storage<hl::Int8>>(argv[1], argv[2]);
  if (!std::strcmp(head, "front_end")) return run_front_end(argv[1], argv[2]);
  std::fprintf(stderr, "instruction_count: unknown head '%s'\n", head);
  return 2;
}
