// Model for one compile-time Spec. Included only by the models_*.cpp files.
#pragma once

#include <memory>

#include <hallucinate/io/load.hpp>
#include <hallucinate/network.hpp>

#include "model.hpp"
#include "table1.hpp"

namespace hallucinate::cli {

template <class S>
class ModelImpl final : public Model {
 public:
  using Net = Network<S>;
  using Pipeline = scan::Hallucinator<S, 2048, max_lasers>;  // one laser: the same work, 72 bytes more plan

  ModelImpl(ModelShape shape) : shape_(shape), pipeline_(net_) {}

  ModelShape shape() const override { return shape_; }
  double max_range() const override { return double(net_.max_range()); }
  Status load(const unsigned char* bytes, std::size_t size) override {
    return io::load_safetensors(bytes, size, net_);
  }
  Status configure(const scan::ScanGeometry& geometry, const scan::Options& options) override {
    return pipeline_.configure(geometry, options);
  }
  scan::Report process(const float* ranges, float* out) override { return pipeline_.process(ranges, out, *ws_); }
  Status configure_lasers(const scan::Laser* lasers, int count, const scan::Options& options) override {
    return pipeline_.configure(lasers, count, options);
  }
  scan::Report process_lasers(const float* const* ranges, float* const* out) override {
    return pipeline_.process(ranges, out, *ws_);
  }
  scan::Grid grid() const override { return pipeline_.configured() ? pipeline_.grid() : Model::grid(); }
  const float* network_input() const override { return ws_->network_input(); }
  const float* network_output() const override { return ws_->network_output(); }
  void infer(const float* scaled_in, float* scaled_out) override { net_.infer(scaled_in, scaled_out, ws_net_); }
  const float* spread(int laser = 0) const override {
    if constexpr (Net::distribution) {
      return ws_->spread(laser);
    } else {
      (void)laser;
      return nullptr;
    }
  }
  RiskCalibration<float> risk_calibration() const override { return net_.risk_calibration().template as<float>(); }
  const float* probability_within(int laser = 0) const override {
    if constexpr (Net::distribution) {
      return ws_->probability_within(laser);
    } else {
      (void)laser;
      return nullptr;
    }
  }

 private:
  ModelShape shape_;
  Net net_{};
  Pipeline pipeline_;
  // The workspaces are large (every activation, 2048-beam buffers): on the heap, not the stack.
  std::unique_ptr<typename Pipeline::Workspace> ws_ = std::make_unique<typename Pipeline::Workspace>();
  typename Net::Workspace ws_net_{};
};

template <SpecFamily Family>
std::unique_ptr<Model> make_family_model(const ModelShape& shape) {
  std::unique_ptr<Model> model;
  with_family_spec<Family>(shape, [&](auto spec) { model = std::make_unique<ModelImpl<decltype(spec)>>(shape); });
  return model;
}

}  // namespace hallucinate::cli
