// Hallucinator: a laser scan (or several lasers merged into a 360 degree ring) in, a scan of the same
// geometry out, with the obstacles the network infers. configure() checks and plans once; process()
// is noexcept, allocation-free and cannot fail. With a window spec (e.g. DefaultSpec) the network
// runs on overlapping, blended windows; with a ring spec (ring.hpp, e.g. DefaultRingSpec) it runs once
// round the whole ring, which must then have exactly the ring's beam count.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "../network.hpp"
#include "../split.hpp"
#include "../status.hpp"
#include "fuse.hpp"
#include "grid.hpp"
#include "sanitise.hpp"
#include "view.hpp"
#include "windows.hpp"

namespace hallucinate::scan {

// One laser on the robot: its scan geometry and the yaw of its zero angle in the robot frame.
struct Laser {
  ScanGeometry geometry;
  double yaw = 0;  // [rad]
};

struct Options {
  Sanitising sanitising = Sanitising::rep117();
  Fusion fusion = Fusion::conservative;
  InvalidBeams invalid_beams = InvalidBeams::keep_input;
  int overlap = -1;                        // beams neighbouring windows share at least; -1: half a window
  bool align_windows = true;               // window starts on multiples of the network's total stride
  double model_increment = 0.5 * degrees;  // the training resolution
  bool ring = false;                       // merge into a 360 degree ring that wraps around
  double ring_start = -pi;                 // [rad] robot-frame angle of ring beam 0
  Reading unseen = Reading::no_return;     // ring beams that no laser covers
  float horizon = 0;                       // [m] ignore hallucinations at or beyond; 0: min(range_max, s)
  // Distributional heads (head.hpp) only; a point head takes the defaults.
  float risk = 0.5f;            // a: the range fused is r_a, P(true range < r_a) = a (0.5 the median,
                                // 0.05 conservative: the obstacle is nearer only 5 % of the time)
  // A second, farther level beyond a distance: a beam whose r_risk (windows blended) reaches
  // far_from metres or beyond fuses r_far_risk instead (far_risk >= risk, so only ranges at or beyond
  // far_from move, and away from the robot). A missed obstacle costs most near the robot, a phantom
  // far out costs a plan. far_risk 0: off, one level everywhere; far_from at or beyond the model's
  // max range never moves a beam.
  float far_risk = 0.0f;
  float far_from = 0.0f;         // [m]
  float within_distance = 0.0f;  // [m] Workspace::probability_within() is P(obstacle nearer); 0: off
  // Read risk, and give probability_within, through the weights' risk calibration
  // (risk_calibration.hpp; the identity when the file has none). false: the belief's own levels.
  bool calibrated_risk = true;
};

// What one process() call saw.
struct Report {
  SanitiseCounts input;  // the input beams by state, all lasers
  int closer = 0;        // output beams nearer than the input said (hallucinated obstacles)
};

// How process() runs the network: on the calling thread. hallucinate::SecondCore (parallel.hpp)
// splits each inference over two cores (parts = 2) for a Hallucinator with CoreCount 2.
struct OneCore {
  static constexpr int parts = 1;
  template <class Net>
  void infer(const Net& net, const typename Net::scalar* in, typename Net::scalar* out,
             typename Net::Workspace& ws) noexcept {
    net.infer(in, out, ws);
  }
};

// CoreCount 2 lets process() run the network on a SecondCore too; its Workspace then also holds both
// halves' activations (SplitWorkspace<Spec, 2>; sizeof says how much).
template <class Spec, int MaxBeams = 2048, int MaxLasers = 3, int CoreCount = 1>
class Hallucinator {
 public:
  using Net = Network<Spec>;
  using scalar = typename Spec::scalar;
  static constexpr bool ring_network = Spec::ring;
  static constexpr int window_beams = Net::beams;
  static constexpr int max_beams = MaxBeams;  // input beams over all lasers, and grid beams
  static constexpr int max_lasers = MaxLasers;
  static_assert(MaxBeams >= Net::beams, "hallucinate: MaxBeams must hold at least one window");
  static_assert(MaxLasers >= 1, "hallucinate: at least one laser");
  static_assert(CoreCount == 1 || CoreCount == 2, "hallucinate: a Hallucinator runs on 1 or 2 cores (CoreCount)");
  static constexpr int core_count = CoreCount;
  // A window network blends overlapping windows; a ring network covers the ring in one inference and
  // carries no window plan or window buffers.
  struct NoWindows {
    static constexpr int count = 0;  // the ring is one pass, no window
  };
  using Windows = std::conditional_t<ring_network, NoWindows, WindowPlan<scalar, Net::beams, MaxBeams>>;
  // A distributional head also gives each beam's spread and P(obstacle within within_distance).
  static constexpr bool distribution = Net::distribution;

  // One per thread: the network's activations and every per-scan buffer.
  class Workspace {
   public:
    // After process(): the network's range [m] for each input beam, and the beam's state.
    const scalar* hallucinated(int laser = 0) const noexcept { return hallucinated_.data() + offset_[at(laser)]; }
    const BeamState* states(int laser = 0) const noexcept { return states_.data() + offset_[at(laser)]; }
    // The sanitised network input on the grid, scaled to [0, 1]: what the windows read.
    const scalar* network_input() const noexcept { return grid_in_.data(); }
    // The blended network output on the grid [m].
    const scalar* network_output() const noexcept { return grid_out_.data(); }
    // Distributional heads, after process(): each input beam's spread [m] (the belief's standard
    // deviation) and P(an obstacle nearer than options.within_distance); windows are blended as the
    // ranges are (quantiles, spreads and probabilities averaged with the window weights), and a beam
    // that overlaps several grid beams takes the largest spread and probability among them.
    const scalar* spread(int laser = 0) const noexcept {
      static_assert(distribution, "hallucinate: spread() needs a distributional head (head.hpp)");
      return belief_.spread.data() + offset_[at(laser)];
    }
    const scalar* probability_within(int laser = 0) const noexcept {
      static_assert(distribution, "hallucinate: probability_within() needs a distributional head (head.hpp)");
      return belief_.within.data() + offset_[at(laser)];
    }

   private:
    friend class Hallucinator;
    struct Unused {};  // a buffer this Hallucinator's kind never needs
    typename Net::Workspace net_{};
    std::conditional_t<CoreCount == 2, SplitWorkspace<Spec, 2>, Unused> split_{};  // for a SecondCore
    std::conditional_t<ring_network, Unused, typename Net::Scan> window_in_{}, window_out_{};
    std::array<scalar, MaxBeams> scaled_{}, hallucinated_{}, grid_in_{}, grid_out_{};
    std::array<BeamState, MaxBeams> states_{};
    std::array<int, MaxLasers + 1> offset_{};
    struct BeliefBuffers {
      typename Net::Belief belief{};
      typename Net::Scan window_spread{}, window_within{}, window_far{};
      std::array<scalar, MaxBeams> grid_spread{}, grid_within{}, grid_far{}, spread{}, within{};
    };
    std::conditional_t<distribution, BeliefBuffers, Unused> belief_{};
  };

  // The network must outlive this object; it may be loaded before or after configure().
  explicit Hallucinator(const Net& network_weights) noexcept : net_(&network_weights) {}

  // One laser, its own field of view (a sector; options.ring for a 360 degree laser).
  Status configure(const ScanGeometry& geometry, const Options& options = Options{}) noexcept {
    const Laser laser{geometry, 0.0};
    return configure(&laser, 1, options);
  }

  // Several lasers merged into one ring (options.ring must be set when count > 1).
  Status configure(const Laser* lasers, int count, const Options& options) noexcept {
    configured_ = false;
    Status s = check(lasers, count, options);
    if (!s) return s;
    options_ = options;
    lasers_count_ = count;
    int total = 0;
    for (int l = 0; l < count; ++l) {
      lasers_[at(l)] = lasers[l];
      offset_[at(l)] = total;
      total += lasers[l].geometry.count;
    }
    offset_[at(count)] = total;

    const double m = options.model_increment;
    grid_.increment = m;
    grid_.ring = options.ring;
    if (options.ring) {
      grid_.start = options.ring_start;
      grid_.beams = static_cast<int>(std::lround(2.0 * pi / m));
    } else {
      const ScanGeometry& g = lasers[0].geometry;
      const double first = g.angle(0), last = g.angle(g.count - 1);
      grid_.start = (first < last ? first : last) + lasers[0].yaw;
      grid_.beams = static_cast<int>(std::floor(std::fabs(last - first) / m + Grid::touch)) + 1;
    }
    if (grid_.beams > MaxBeams)
      return Status::error(StatusCode::bad_argument,
                           "the model grid needs %d beams at %.3f deg, more than the capacity MaxBeams = %d",
                           grid_.beams, m / degrees, MaxBeams);
    if constexpr (ring_network) {
      if (!options.ring || grid_.beams != Net::beams)
        return Status::error(StatusCode::bad_argument,
                             "this Hallucinator's ring network covers 360 deg in %d beams; the options give %s%d "
                             "beams at %.4f deg",
                             Net::beams, options.ring ? "a ring of " : "no ring (options.ring = false) but ",
                             grid_.beams, m / degrees);
    } else {
      const int overlap = options.overlap < 0 ? window_beams / 2 : options.overlap;
      if (!(s = windows_.plan(grid_.beams, options.ring, overlap, options.align_windows ? total_stride() : 1)))
        return s;
    }

    for (int j = 0; j < grid_.beams; ++j) covered_[at(j)] = false;
    for (int l = 0; l < count; ++l) {
      const Laser& laser = lasers[l];
      const double inc = std::fabs(double(laser.geometry.angle_increment));
      const double width = inc > 0.0 ? inc : m;  // a one-beam laser is as wide as a grid beam
      for (int k = 0; k < laser.geometry.count; ++k) {
        const BeamSpan sp = grid_.span(laser.yaw + laser.geometry.angle(k), width);
        spans_[at(offset_[at(l)] + k)] = sp;
        for_each_grid_beam(sp, [&](int j) { covered_[at(j)] = true; });
      }
    }
    configured_ = true;
    return Status::success();
  }

  bool configured() const noexcept { return configured_; }
  int lasers() const noexcept { return lasers_count_; }
  // The output geometry of a laser: the input's, beam for beam.
  const ScanGeometry& geometry(int laser = 0) const noexcept { return lasers_[at(laser)].geometry; }
  const Grid& grid() const noexcept { return grid_; }
  const Windows& windows() const noexcept { return windows_; }  // empty (NoWindows) for a ring network
  bool covered(int grid_beam) const noexcept { return covered_[at(grid_beam)]; }
  const Options& options() const noexcept { return options_; }

  // One laser: `ranges` has geometry().count readings; `out` as many (it may be `ranges` itself).
  template <class R>
  Report process(const R* ranges, R* out, Workspace& ws) const noexcept {
    return process(&ranges, &out, ws);
  }
  template <class R, class Cores>
  Report process(const R* ranges, R* out, Workspace& ws, Cores& cores) const noexcept {
    return process(&ranges, &out, ws, cores);
  }
  template <class R>
  Report process(const ScanView<R>& laser, R* out, Workspace& ws) const noexcept {
    return process(laser.ranges, out, ws);
  }
  // Several lasers: ranges[l] and out[l] for each configured laser l.
  template <class R>
  Report process(const R* const* ranges, R* const* out, Workspace& ws) const noexcept {
    OneCore here;
    return process(ranges, out, ws, here);
  }
  // The same, with the network run by `cores` (OneCore, or a SecondCore to use two cores).
  template <class R, class Cores>
  Report process(const R* const* ranges, R* const* out, Workspace& ws, Cores& cores) const noexcept {
    Report report;
    if (!configured_) return report;  // configure() returned an error the caller ignored: write nothing
    const scalar s = net_->max_range();
    ws.offset_ = offset_;
    sanitise_all(ranges, s, ws, report);
    fill_grid(ws);
    if constexpr (ring_network) {
      if constexpr (distribution) {
        infer_belief(cores, ws.grid_in_.data(), ws.grid_out_.data(), ws.belief_.grid_far.data(),
                     ws.belief_.grid_spread.data(), ws.belief_.grid_within.data(), ws);
        for (int j = 0; j < Net::beams; ++j) ws.belief_.grid_spread[at(j)] *= s, ws.belief_.grid_far[at(j)] *= s;
      } else {
        infer(cores, ws.grid_in_.data(), ws.grid_out_.data(), ws);
      }
      for (int j = 0; j < Net::beams; ++j) ws.grid_out_[at(j)] *= s;
    } else {
      run_windows(s, ws, cores);
    }
    if constexpr (distribution) choose_far_level(ws);
    fuse_all(ranges, out, s, ws, report);
    return report;
  }

 private:
  static constexpr std::size_t at(int i) noexcept { return static_cast<std::size_t>(i); }
  // The network's output pattern repeats when its input shifts by the encoder's stride product, and only then.
  static constexpr int total_stride() noexcept { return Spec::total_stride(); }
  int wrap(int j) const noexcept { return j < grid_.beams ? j : j - grid_.beams; }
  // f(grid beam) for each grid beam a laser beam overlaps, wrapping round a ring. A beam on exactly
  // one grid beam, the usual case, skips the loop: a branch on the geometry, not on the data.
  template <class F>
  void for_each_grid_beam(BeamSpan sp, F&& f) const noexcept {
    if (sp.count == 1) {
      f(sp.first);
      return;
    }
    for (int i = 0; i < sp.count; ++i) f(wrap(sp.first + i));
  }

  Status check(const Laser* lasers, int count, const Options& o) const noexcept {
    if (lasers == nullptr || count < 1 || count > MaxLasers)
      return Status::error(StatusCode::bad_argument, "%d lasers given: this Hallucinator takes 1 to %d", count,
                           MaxLasers);
    if (count > 1 && !o.ring)
      return Status::error(StatusCode::bad_argument,
                           "%d lasers need options.ring = true: several lasers merge into a 360 degree ring", count);
    Status s = o.sanitising.check();
    if (!s) return s;
    // A window spans at most 180 degrees, a ring network exactly 360.
    constexpr int span = ring_network ? 2 : 1;
    if (!(o.model_increment > 0.0) || !std::isfinite(o.model_increment) || o.model_increment > span * pi / Net::beams)
      return Status::error(StatusCode::bad_argument, "model_increment %g rad: must be in (0, %spi/%d]",
                           o.model_increment, span == 2 ? "2 " : "", Net::beams);
    if (o.ring) {
      const double beams = 2.0 * pi / o.model_increment;
      if (std::fabs(beams - std::round(beams)) > 1e-6 * beams)
        return Status::error(StatusCode::bad_argument,
                             "a ring needs 360 deg to be a whole number of model beams; %.6f deg gives %.4f",
                             o.model_increment / degrees, beams);
      if (!std::isfinite(o.ring_start))
        return Status::error(StatusCode::bad_argument, "ring_start is not finite");
    }
    if (!(o.horizon >= 0.0f) || !std::isfinite(o.horizon))
      return Status::error(StatusCode::bad_argument, "horizon %g m: must be finite and >= 0 (0: automatic)",
                           double(o.horizon));
    if constexpr (distribution) {
      if (!(o.risk >= 0.001f && o.risk <= 0.999f))
        return Status::error(StatusCode::bad_argument, "risk %g: must be in [0.001, 0.999] (0.5: the median)",
                             double(o.risk));
      if (o.far_risk != 0.0f || o.far_from != 0.0f) {
        if (o.far_risk == 0.0f)
          return Status::error(StatusCode::bad_argument, "far_from %g m given without far_risk: set both, or neither",
                               double(o.far_from));
        if (!(o.far_risk >= o.risk && o.far_risk <= 0.999f))
          return Status::error(StatusCode::bad_argument,
                               "far_risk %g: must be in [risk, 0.999] = [%g, 0.999] (0: off, one level everywhere)",
                               double(o.far_risk), double(o.risk));
        if (!(o.far_from > 0.0f) || !std::isfinite(o.far_from))
          return Status::error(StatusCode::bad_argument, "far_from %g m: must be finite and > 0 with far_risk %g",
                               double(o.far_from), double(o.far_risk));
      }
      if (!(o.within_distance >= 0.0f) || !std::isfinite(o.within_distance))
        return Status::error(StatusCode::bad_argument, "within_distance %g m: must be finite and >= 0 (0: off)",
                             double(o.within_distance));
    } else {
      if (o.risk != 0.5f || o.far_risk != 0.0f || o.far_from != 0.0f || o.within_distance != 0.0f ||
          !o.calibrated_risk)
        return Status::error(StatusCode::bad_argument,
                             "risk %g, far_risk %g, within_distance %g%s: a point head gives one range per beam; a "
                             "risk level needs a distributional head (LaplaceHead, LaplaceMixtureHead)",
                             double(o.risk), double(o.far_risk), double(o.within_distance),
                             o.calibrated_risk ? "" : ", calibrated_risk false");
    }
    int total = 0;
    for (int l = 0; l < count; ++l) {
      if (!(s = check_laser(lasers[l], l, o))) return s;
      total += lasers[l].geometry.count;
      if (total > MaxBeams)
        return Status::error(StatusCode::bad_argument, "the lasers have %d beams or more, over the capacity MaxBeams = %d",
                             total, MaxBeams);
    }
    return Status::success();
  }

  static Status check_laser(const Laser& laser, int l, const Options& o) noexcept {
    const ScanGeometry& g = laser.geometry;
    if (g.count < 1 || g.count > MaxBeams)
      return Status::error(StatusCode::bad_argument, "laser %d: %d beams; 1 to MaxBeams = %d expected", l, g.count,
                           MaxBeams);
    if (!std::isfinite(g.angle_min) || !std::isfinite(g.angle_max) || !std::isfinite(g.angle_increment) ||
        !std::isfinite(laser.yaw) || std::fabs(g.angle_min) > 4.0 * pi || std::fabs(laser.yaw) > 4.0 * pi)
      return Status::error(StatusCode::bad_argument, "laser %d: angles must be finite radians", l);
    const double inc = std::fabs(double(g.angle_increment));
    if (g.count > 1 && !(inc > 0.0))
      return Status::error(StatusCode::bad_argument, "laser %d: angle_increment is 0", l);
    if (inc > 0.25 * pi)
      return Status::error(StatusCode::bad_argument, "laser %d: angle_increment %g rad, over 45 deg: degrees given as radians?",
                           l, double(g.angle_increment));
    // Drivers disagree by one beam about angle_max; more than that is a unit or count mistake.
    const double last = g.angle(g.count - 1);
    if (g.count > 1 && std::fabs(last - double(g.angle_max)) > 1.01 * inc)
      return Status::error(StatusCode::bad_argument,
                           "laser %d: angle_max %.6f but angle_min + (count - 1) * angle_increment = %.6f (%d beams)",
                           l, double(g.angle_max), last, g.count);
    if (!o.ring && std::fabs(last - double(g.angle_min)) > 2.0 * pi)
      return Status::error(StatusCode::bad_argument, "laser %d covers more than 360 deg: use options.ring", l);
    if (!std::isfinite(g.range_min) || !std::isfinite(g.range_max) || !(g.range_min >= 0.0f) ||
        !(g.range_max > g.range_min))
      return Status::error(StatusCode::bad_argument,
                           "laser %d: range_min %g, range_max %g m: need finite 0 <= range_min < range_max", l,
                           double(g.range_min), double(g.range_max));
    return Status::success();
  }

  template <class R>
  void sanitise_all(const R* const* ranges, scalar s, Workspace& ws, Report& report) const noexcept {
    for (int l = 0; l < lasers_count_; ++l) {
      const int o = offset_[at(l)];
      report.input += sanitise(ranges[l], lasers_[at(l)].geometry, options_.sanitising, s, ws.scaled_.data() + o,
                               ws.states_.data() + o);
    }
  }

  // Each grid beam: the minimum of the laser beams overlapping it (conservative both ways: a
  // coarser grid keeps the nearest reading, a finer one copies the nearer of two neighbours).
  void fill_grid(Workspace& ws) const noexcept {
    const scalar unseen = options_.unseen == Reading::no_return ? scalar(1) : scalar(0);
    for (int j = 0; j < grid_.beams; ++j) ws.grid_in_[at(j)] = covered_[at(j)] ? scalar(1) : unseen;
    for (int b = 0; b < offset_[at(lasers_count_)]; ++b) {
      const BeamSpan sp = spans_[at(b)];
      const scalar v = ws.scaled_[at(b)];
      for_each_grid_beam(sp, [&](int j) {
        scalar& g = ws.grid_in_[at(j)];
        g = hallucinate::detail::select(v < g, v, g);
      });
    }
  }

  template <class Cores>
  void infer(Cores& cores, const scalar* in, scalar* out, Workspace& ws) const noexcept {
    static_assert(Cores::parts == 1 || Cores::parts == 2, "hallucinate: process() runs on OneCore or SecondCore");
    static_assert(Cores::parts <= CoreCount,
                  "hallucinate: process() on a SecondCore needs Hallucinator<Spec, MaxBeams, MaxLasers, 2>, "
                  "whose Workspace holds both halves");
    if constexpr (Cores::parts == 1) {
      cores.infer(*net_, in, out, ws.net_);
    } else if constexpr (CoreCount == 2) {
      cores.infer(*net_, in, out, ws.split_);
    }
  }

  // A distributional head's r_a, r at far_risk (when set), spread and P(within) on one scaled input of
  // Net::beams beams (scaled out).
  template <class Cores>
  void infer_belief(Cores&, const scalar* in, scalar* range, scalar* far_range, scalar* spread_out, scalar* within,
                    Workspace& ws) const noexcept {
    static_assert(Cores::parts == 1,
                  "hallucinate: a distributional head runs on one core for now (SecondCore splits point heads)");
    auto& b = ws.belief_;
    net_->infer_belief(in, b.belief, ws.net_);
    // Read here, not in configure(): the network may be loaded after it.
    const RiskCalibration<scalar>& c = net_->risk_calibration();
    const scalar a = scalar(options_.risk);
    quantile(b.belief, options_.calibrated_risk ? c.belief_level(a) : a, range);
    if (options_.far_risk > 0.0f) {
      const scalar far = scalar(options_.far_risk);
      quantile(b.belief, options_.calibrated_risk ? c.belief_level(far) : far, far_range);
    }
    spread(b.belief, spread_out);
    probability_within(b.belief, scalar(options_.within_distance) / net_->max_range(), within);
    if (options_.calibrated_risk && options_.within_distance > 0.0f) c.asked_levels(within, std::size_t(Net::beams));
  }

  template <class Cores>
  void run_windows(scalar s, Workspace& ws, Cores& cores) const noexcept {
    constexpr int n = Net::beams;
    for (int j = 0; j < grid_.beams; ++j) ws.grid_out_[at(j)] = scalar(0);
    if constexpr (distribution) {
      for (int j = 0; j < grid_.beams; ++j)
        ws.belief_.grid_spread[at(j)] = ws.belief_.grid_within[at(j)] = ws.belief_.grid_far[at(j)] = scalar(0);
    }
    for (int w = 0; w < windows_.count; ++w) {
      for (int t = 0; t < n; ++t) ws.window_in_[at(t)] = ws.grid_in_[at(windows_.beam(w, t))];
      if constexpr (distribution) {
        auto& b = ws.belief_;
        infer_belief(cores, ws.window_in_.data(), ws.window_out_.data(), b.window_far.data(), b.window_spread.data(),
                     b.window_within.data(), ws);
        for (int t = 0; t < n; ++t) {
          const int j = windows_.beam(w, t);
          b.grid_spread[at(j)] += windows_.weight[at(t)] * b.window_spread[at(t)];
          b.grid_within[at(j)] += windows_.weight[at(t)] * b.window_within[at(t)];
        }
        if (options_.far_risk > 0.0f)
          for (int t = 0; t < n; ++t) b.grid_far[at(windows_.beam(w, t))] += windows_.weight[at(t)] * b.window_far[at(t)];
      } else {
        infer(cores, ws.window_in_.data(), ws.window_out_.data(), ws);
      }
      for (int t = 0; t < n; ++t) ws.grid_out_[at(windows_.beam(w, t))] += windows_.weight[at(t)] * ws.window_out_[at(t)];
    }
    for (int j = 0; j < grid_.beams; ++j) ws.grid_out_[at(j)] *= windows_.inverse_weight_sum[at(j)] * s;
    if constexpr (distribution) {
      for (int j = 0; j < grid_.beams; ++j) {
        ws.belief_.grid_spread[at(j)] *= windows_.inverse_weight_sum[at(j)] * s;
        ws.belief_.grid_far[at(j)] *= windows_.inverse_weight_sum[at(j)] * s;
        ws.belief_.grid_within[at(j)] *= windows_.inverse_weight_sum[at(j)];
      }
    }
  }

  // The far level, once the windows are blended: a grid beam whose r_risk reaches far_from takes r at
  // far_risk. Chosen on the blended ranges, so that every beam nearer than far_from is r_risk itself.
  void choose_far_level(Workspace& ws) const noexcept {
    if (!(options_.far_risk > 0.0f)) return;
    const scalar from = scalar(options_.far_from);
    for (int j = 0; j < grid_.beams; ++j) {
      const scalar near = ws.grid_out_[at(j)];
      // select, not a ternary: GCC made the ternary a jump, and the time depended on how many beams
      // reach far_from (front_end_far_risk_instruction_count_is_data_independent).
      ws.grid_out_[at(j)] = hallucinate::detail::select(near < from, near, ws.belief_.grid_far[at(j)]);
    }
  }

  template <class R>
  void fuse_all(const R* const* ranges, R* const* out, scalar s, Workspace& ws, Report& report) const noexcept {
    for (int l = 0; l < lasers_count_; ++l) {
      const ScanGeometry& g = lasers_[at(l)].geometry;
      const int o = offset_[at(l)];
      const R range_min = static_cast<R>(g.range_min), range_max = static_cast<R>(g.range_max);
      const double auto_horizon = double(s) < double(g.range_max) ? double(s) : double(g.range_max);
      const double h = options_.horizon > 0.0f && double(options_.horizon) < auto_horizon ? double(options_.horizon)
                                                                                          : auto_horizon;
      const R horizon = static_cast<R>(h);
      // The network's range of each beam: the nearest of the grid beams it overlaps.
      for (int k = 0; k < g.count; ++k) {
        scalar nearest = s;
        for_each_grid_beam(spans_[at(o + k)], [&](int j) {
          const scalar v = ws.grid_out_[at(j)];
          nearest = hallucinate::detail::select(v < nearest, v, nearest);
        });
        ws.hallucinated_[at(o + k)] = nearest;
        if constexpr (distribution) {
          scalar wide = 0, likely = 0;
          for_each_grid_beam(spans_[at(o + k)], [&](int j) {
            const scalar sp = ws.belief_.grid_spread[at(j)], p = ws.belief_.grid_within[at(j)];
            wide = hallucinate::detail::select(sp > wide, sp, wide);
            likely = hallucinate::detail::select(p > likely, p, likely);
          });
          ws.belief_.spread[at(o + k)] = wide;
          ws.belief_.within[at(o + k)] = likely;
        }
      }
      // Fusion, beam by beam, with no branch on the data (the loop vectorises).
      const R* laser = ranges[l];
      R* fused_out = out[l];
      const scalar* hallucinated = ws.hallucinated_.data() + o;
      const BeamState* states = ws.states_.data() + o;
      const Reading nan_reading = options_.sanitising.nan;
      const InvalidBeams invalid = options_.invalid_beams;
      const bool raw = options_.fusion == Fusion::raw;
      int closer = 0;
      for (int k = 0; k < g.count; ++k) {
        const R in = laser[k], network = static_cast<R>(hallucinated[k]);
        const R conservative = fuse_beam(in, states[k], nan_reading, network, range_min, range_max, horizon, invalid);
        const R fused = raw ? network : conservative;
        closer += (fused < in) | ((fused == fused) & (in != in));
        fused_out[k] = fused;
      }
      report.closer += closer;
    }
  }

  const Net* net_;
  bool configured_ = false;
  Options options_{};
  int lasers_count_ = 0;
  std::array<Laser, MaxLasers> lasers_{};
  std::array<int, MaxLasers + 1> offset_{};
  Grid grid_{};
  Windows windows_{};
  std::array<BeamSpan, MaxBeams> spans_{};  // grid beams of each input beam, all lasers in a row
  std::array<bool, MaxBeams> covered_{};
};

}  // namespace hallucinate::scan
