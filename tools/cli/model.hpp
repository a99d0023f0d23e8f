// A network chosen at run time: the Table I configurations for N = 126 (authors' code) and N = 128
// (paper's text) behind one interface, so a program can pick the spec from a weights file's metadata.
#pragma once

#include <memory>
#include <string>

#include <hallucinate/scan/hallucinator.hpp>
#include <hallucinate/spec.hpp>
#include <hallucinate/status.hpp>

#include "risk_levels.hpp"
#include "table1.hpp"

namespace hallucinate::cli {

// One loaded network plus the scan pipeline (windows, blending, fusion) of its spec.
class Model {
 public:
  virtual ~Model() = default;
  virtual ModelShape shape() const = 0;
  virtual double max_range() const = 0;
  // Loads safetensors bytes; the loader checks the file's metadata and shapes against the spec.
  virtual Status load(const unsigned char* bytes, std::size_t size) = 0;
  // Plans the windows for one laser geometry; process() then maps geometry.count beams.
  virtual Status configure(const scan::ScanGeometry& geometry, const scan::Options& options) = 0;
  virtual scan::Report process(const float* ranges, float* out) = 0;
  // Up to max_lasers lasers merged into one 360 degree ring (options.ring; scan::Hallucinator's
  // configure(lasers, count, options)); process_lasers() then maps ranges[l] to out[l], each of
  // lasers[l].geometry.count beams. A model without it (a test's fake) refuses with bad_argument.
  static constexpr int max_lasers = 3;
  virtual Status configure_lasers(const scan::Laser* /*lasers*/, int count, const scan::Options& /*options*/) {
    return Status::error(StatusCode::bad_argument, "%d lasers given: this model takes one laser", count);
  }
  virtual scan::Report process_lasers(const float* const* ranges, float* const* out) { return process(ranges[0], out[0]); }
  // The model's grid after a successful configure (beam 0's angle, increment, beams, ring); after
  // process(), the lasers merged on it (scan::Hallucinator's Workspace): the network's input, scaled
  // to [0, 1] (1: no return), and its blended output [m], grid().beams each. A model without them
  // (a test's fake) gives an empty grid and nullptr.
  virtual scan::Grid grid() const { return scan::Grid{0.0, 0.0, 0, false}; }
  virtual const float* network_input() const { return nullptr; }
  virtual const float* network_output() const { return nullptr; }
  // The network's own interface on one window of beams() scaled values (no windows, no fusion).
  virtual void infer(const float* scaled_in, float* scaled_out) = 0;
  // A distributional head's per-beam spread [m] and P(obstacle within options.within_distance) after
  // process(), one per input beam of `laser`; nullptr for a point head.
  virtual const float* spread(int /*laser*/ = 0) const { return nullptr; }
  virtual const float* probability_within(int /*laser*/ = 0) const { return nullptr; }
  // The weights' map from an asked risk level to their belief's own (risk_calibration.hpp): the
  // identity for a file without metadata risk_calibration, a point head, or a test's fake.
  virtual RiskCalibration<float> risk_calibration() const { return {}; }

  // A distributional model's risk levels when the caller names none: the weights file's metadata
  // "default_risk" (the level its model card chose on the navigation benchmark, else 0.5, the median)
  // and "default_far" (a farther level beyond a distance, "D:B"; none if absent).
  const RiskLevels& default_levels() const { return default_levels_; }
  float default_risk() const { return default_levels_.risk; }
  void set_default_levels(const RiskLevels& levels) { default_levels_ = levels; }

 private:
  RiskLevels default_levels_;
};

// "126 beams, skip add, gamma 1/2": for messages.
std::string describe(const ModelShape& shape);

// The compiled spec for `shape`, or nullptr and a one-line reason in `error`.
std::unique_ptr<Model> make_model(const ModelShape& shape, std::string& error);

// The model of `shape` if family Family (table1.hpp) has its spec, else nullptr: defined in
// model_impl.hpp, instantiated in one translation unit per family (models_*.cpp).
template <SpecFamily Family>
std::unique_ptr<Model> make_family_model(const ModelShape& shape);

}  // namespace hallucinate::cli
