// hallucinate_node (ROS 1): subscribes to a sensor_msgs/LaserScan topic and publishes the hallucinated
// scan with the same header and geometry, so a costmap or local planner downstream sees the table tops
// and glass the laser misses. Topics: `scan` in, `scan_hallucinated` out (remap as usual); with a
// distributional model (head.hpp) also `scan_spread`: a LaserScan of the same header and geometry
// whose ranges are each beam's spread [m] (the belief's standard deviation), not distances, so that no
// costmap mistakes it for a scan it should mark; the driver's intensities stay in scan_hallucinated.
// Parameters (private): ~weights (default: the shipped model), ~mode (fused | raw), ~overlap (beams
// shared by neighbouring windows, -1: half a window), ~risk (distributional models: the level a of the
// fused range r_a, P(obstacle nearer than r_a) = a; default: the weights file's default_risk, else
// 0.5, the median; read through the file's risk_calibration, risk_calibration.hpp, unless
// ~calibrated_risk is false), ~far_from and ~far_risk (together: a beam whose r_risk reaches far_from
// metres fuses r at far_risk >= risk; ~far_risk 0: off; default: the file's default_far, unless ~risk
// is given), ~beams / ~skip / ~gamma (for a weights file without metadata).
#include <cmath>
#include <memory>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <hallucinate/scan/view.hpp>

#include "weights.hpp"

namespace {

class Node {
 public:
  Node(ros::NodeHandle& nh, ros::NodeHandle& private_nh, std::unique_ptr<hallucinate::cli::Model> model,
       hallucinate::scan::Options options)
      : model_(std::move(model)), options_(options) {
    publisher_ = nh.advertise<sensor_msgs::LaserScan>("scan_hallucinated", 10);
    if (model_->shape().head != hallucinate::HeadKind::point)
      spread_publisher_ = nh.advertise<sensor_msgs::LaserScan>("scan_spread", 10);
    subscriber_ = nh.subscribe("scan", 10, &Node::on_scan, this);
    (void)private_nh;
  }

 private:
  void on_scan(const sensor_msgs::LaserScan::ConstPtr& in) {
    const hallucinate::scan::ScanView<float> view = hallucinate::scan::view_of(*in);
    const hallucinate::scan::ScanGeometry g = view.geometry();
    // Plan the windows once per laser geometry; a driver that changes it mid-run is re-planned.
    if (!configured_ || !hallucinate::scan::same_beams(g, geometry_)) {
      const hallucinate::Status s = model_->configure(g, options_);
      configured_ = bool(s);
      geometry_ = g;
      if (!s) {
        ROS_ERROR_THROTTLE(5.0, "hallucinate: cannot process this laser's scans: %s", s.message());
        return;
      }
    }
    if (!configured_) return;
    sensor_msgs::LaserScan out = *in;  // header, angles, times, limits, intensities: all as they came
    model_->process(in->ranges.data(), out.ranges.data());
    publisher_.publish(out);
    if (const float* spread = model_->spread()) {
      sensor_msgs::LaserScan s = *in;
      s.ranges.assign(spread, spread + in->ranges.size());
      s.intensities.clear();
      spread_publisher_.publish(s);
    }
  }

  std::unique_ptr<hallucinate::cli::Model> model_;
  hallucinate::scan::Options options_;
  hallucinate::scan::ScanGeometry geometry_{};
  bool configured_ = false;
  ros::Publisher publisher_, spread_publisher_;
  ros::Subscriber subscriber_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "hallucinate");
  ros::NodeHandle nh, private_nh("~");
  std::string weights, mode, skip, gamma;
  int overlap = -1, beams = 0;
  double risk = 0.5;
  bool calibrated_risk = true;
  private_nh.param("calibrated_risk", calibrated_risk, true);
  private_nh.param<std::string>("weights", weights, hallucinate::cli::default_weights_path(argv[0]));
  private_nh.param<std::string>("mode", mode, "fused");
  private_nh.param("overlap", overlap, -1);
  private_nh.param("beams", beams, 0);
  const bool risk_given = private_nh.getParam("risk", risk);
  // Two numbers, not the CLI's "D:B" text: YAML reads 3:0.5 as a base-60 number.
  double far_from = 0, far_risk = 0;
  const bool far_given = private_nh.hasParam("far_from") || private_nh.hasParam("far_risk");
  if (far_given && (!private_nh.getParam("far_risk", far_risk) ||
                    (far_risk != 0.0 && !private_nh.getParam("far_from", far_from)))) {
    ROS_FATAL("hallucinate: ~far_risk (a level; 0: off) and ~far_from (metres) go together, as numbers");
    return 2;
  }
  private_nh.param<std::string>("skip", skip, "");
  private_nh.param<std::string>("gamma", gamma, "");
  if (mode != "fused" && mode != "raw") {
    ROS_FATAL("hallucinate: ~mode '%s': expected fused or raw", mode.c_str());
    return 2;
  }
  hallucinate::cli::ShapeFlags flags;
  if (beams) flags.beams = beams;
  if (!skip.empty()) flags.skip = skip == "none" ? hallucinate::Skip::none : hallucinate::Skip::add;
  if (!gamma.empty()) flags.gamma = gamma;
  std::string error;
  auto model = hallucinate::cli::load_model(weights, flags, error);
  if (!model) {
    ROS_FATAL("hallucinate: %s", error.c_str());
    return 1;
  }
  hallucinate::scan::Options options;  // REP 117: NaN invalid, +inf no return, -inf too close
  options.fusion = mode == "raw" ? hallucinate::scan::Fusion::raw : hallucinate::scan::Fusion::conservative;
  options.overlap = overlap;
  if ((risk_given || far_given) && model->shape().head == hallucinate::HeadKind::point) {
    ROS_FATAL("hallucinate: ~%s needs a distributional model; %s is a point model (%s)", risk_given ? "risk" : "far_risk",
              weights.c_str(), hallucinate::cli::describe(model->shape()).c_str());
    return 2;
  }
  if (risk_given && !(risk >= 0.001 && risk <= 0.999)) {
    ROS_FATAL("hallucinate: ~risk %g: a probability in [0.001, 0.999] (0.5: the median)", risk);
    return 2;
  }
  // The file's levels as a whole unless asked: ~risk alone is one level everywhere.
  hallucinate::cli::RiskLevels levels = model->default_levels();
  if (risk_given) levels = hallucinate::cli::RiskLevels{static_cast<float>(risk)};
  if (far_given && far_risk == 0.0) {
    levels.far_risk = levels.far_from = 0.0f;
  } else if (far_given) {
    if (!(far_from > 0.0) || !std::isfinite(far_from) || !(far_risk >= 0.001 && far_risk <= 0.999)) {
      ROS_FATAL("hallucinate: ~far_from %g, ~far_risk %g: metres > 0 and a level in [0.001, 0.999] (~far_risk 0: off)",
                far_from, far_risk);
      return 2;
    }
    levels.far_from = static_cast<float>(far_from);
    levels.far_risk = static_cast<float>(far_risk);
  }
  if (levels.far() && levels.far_risk < levels.risk) {
    ROS_FATAL("hallucinate: ~far_risk %g: the far level must be at least the risk level %g", double(levels.far_risk),
              double(levels.risk));
    return 2;
  }
  levels.apply(options);
  options.calibrated_risk = calibrated_risk;
  if (model->shape().head == hallucinate::HeadKind::point) {
    ROS_INFO("hallucinate: %s, %s mode, weights %s", hallucinate::cli::describe(model->shape()).c_str(), mode.c_str(),
             weights.c_str());
  } else {
    const auto c = model->risk_calibration();
    ROS_INFO("hallucinate: %s, %s mode, risk %s (belief level %.4g), weights %s",
             hallucinate::cli::describe(model->shape()).c_str(), mode.c_str(), levels.describe().c_str(),
             double(calibrated_risk ? c.belief_level(options.risk) : options.risk), weights.c_str());
  }
  Node node(nh, private_nh, std::move(model), options);
  ros::spin();
  return 0;
}
