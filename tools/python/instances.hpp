// The Python objects' C++ state. cli::Model owns one workspace, so one instance serves one call at a
// time; a Python object keeps a pool of instances loaded from the same bytes, and a call that finds
// all of them busy (another thread, the GIL released) gets a new one instead of waiting.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "model.hpp"

namespace hallucinate::python {

// A weights file as loaded once: its bytes (for more instances) and the spec they chose.
struct Weights {
  std::string path;
  std::vector<unsigned char> bytes;
  cli::ModelShape shape;
  double max_range = 0;
};

// What a scan front end's instances are configured with: one laser's geometry (cli::Model::configure,
// `several` false) or up to cli::Model::max_lasers lasers merged into a ring (configure_lasers).
struct Setup {
  std::vector<scan::Laser> lasers;
  scan::Options options;
  bool several = false;

  Status configure(cli::Model& m) const {
    return several ? m.configure_lasers(lasers.data(), int(lasers.size()), options)
                   : m.configure(lasers.front().geometry, options);
  }
};

class Instances {
 public:
  Instances(std::shared_ptr<const Weights> weights, std::unique_ptr<cli::Model> first, std::optional<Setup> setup)
      : weights_(std::move(weights)), setup_(std::move(setup)), first_(first.get()) {
    idle_.push_back(std::move(first));
  }

  // One instance for the duration of a call; it goes back to the pool when the Lease ends.
  class Lease {
   public:
    Lease(Instances& pool, std::unique_ptr<cli::Model> m) : pool_(pool), model_(std::move(m)) {}
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() { pool_.put(std::move(model_)); }
    cli::Model& operator*() const { return *model_; }
    cli::Model* operator->() const { return model_.get(); }

   private:
    Instances& pool_;
    std::unique_ptr<cli::Model> model_;
  };

  // Throws std::runtime_error only if bytes that loaded once no longer load (cannot happen).
  Lease acquire() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        std::unique_ptr<cli::Model> m = std::move(idle_.back());
        idle_.pop_back();
        return Lease(*this, std::move(m));
      }
    }
    return Lease(*this, make());
  }

  const Weights& weights() const { return *weights_; }
  const std::shared_ptr<const Weights>& shared_weights() const { return weights_; }
  const std::optional<Setup>& setup() const { return setup_; }
  // The first instance's default risk levels: for a Model, what cli::load_model read from the file's
  // metadata. Every instance the pool makes is given it; nothing writes it after that, so reading it
  // while another thread uses that instance is no race.
  const cli::RiskLevels& default_levels() const { return first_->default_levels(); }
  float default_risk() const { return first_->default_risk(); }
  // The weights' risk calibration (risk_calibration.hpp), read-only after loading as above.
  RiskCalibration<float> risk_calibration() const { return first_->risk_calibration(); }

 private:
  std::unique_ptr<cli::Model> make() const {
    std::string error;
    std::unique_ptr<cli::Model> m = cli::make_model(weights_->shape, error);
    if (!m) throw std::runtime_error("hallucinate: " + error);
    if (Status s = m->load(weights_->bytes.data(), weights_->bytes.size()); !s)
      throw std::runtime_error(std::string("hallucinate: reloading the weights failed: ") + s.message());
    m->set_default_levels(default_levels());
    if (setup_) {
      if (Status s = setup_->configure(*m); !s)
        throw std::runtime_error(std::string("hallucinate: configuring a second instance failed: ") + s.message());
    }
    return m;
  }
  void put(std::unique_ptr<cli::Model> m) {
    std::lock_guard<std::mutex> lock(mutex_);
    idle_.push_back(std::move(m));
  }

  std::shared_ptr<const Weights> weights_;
  std::optional<Setup> setup_;
  const cli::Model* first_;  // owned by the pool (idle, or leased and coming back) as long as it lives
  std::mutex mutex_;
  std::vector<std::unique_ptr<cli::Model>> idle_;
};

}  // namespace hallucinate::python
