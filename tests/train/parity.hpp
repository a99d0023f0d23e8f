// The parity checks shared by train_parity_test (RMSLE) and train_head_parity_test (the other
// losses): the loss and every gradient on one batch, the running statistics after it, and the whole
// state_dict after 10 Adam steps, against PyTorch's goldens in golden/DIR/NAME.*.safetensors.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <hallucinate/train/adam.hpp>
#include <hallucinate/train/backprop.hpp>
#include <hallucinate/train/state_dict.hpp>

#include "../support/files.hpp"

namespace parity {
using namespace hallucinate;

struct File {
  std::vector<unsigned char> bytes;
  io::SafetensorsView view;
  explicit File(const std::string& path) : bytes(test::read_file(path)) {
    const Status s = view.open(bytes.data(), bytes.size());
    if (!s) throw std::runtime_error(s.message());
  }
  std::vector<double> tensor(const std::string& name) const {
    io::TensorInfo t;
    if (!view.find(name, t)) throw std::runtime_error("golden has no tensor " + name);
    std::vector<double> v(t.elements());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = t.value(i);
    return v;
  }
};

// Every tensor of a state_dict (our layout converted to PyTorch's), by name, as doubles.
template <class S>
std::vector<std::pair<std::string, std::vector<double>>> torch_tensors(const train::Parameters<S>& p) {
  using T = typename S::scalar;
  std::vector<std::pair<std::string, std::vector<double>>> out;
  for (const auto& t : train::state_dict_tensors(p)) {
    std::vector<double> v;
    if (t.dtype == "I64") {
      std::int64_t n;
      std::memcpy(&n, t.bytes.data(), 8);
      v.push_back(static_cast<double>(n));
    } else {
      const T* data = reinterpret_cast<const T*>(t.bytes.data());
      v.assign(data, data + t.bytes.size() / sizeof(T));
    }
    out.emplace_back(t.name, std::move(v));
  }
  return out;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}
double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

template <class S>
void load_start(const std::string& dir, const std::string& name, train::Parameters<S>& p) {
  File start(test::golden(dir + "/" + name + ".start.safetensors"));
  const Status s = train::read_state_dict(start.view, p);
  REQUIRE_MESSAGE(s.ok(), s.message());
}

template <class S>
std::vector<typename S::scalar> batch(const File& f, const char* name, int index) {
  const auto all = f.tensor(name);
  const std::size_t n = static_cast<std::size_t>(32) * S::beams;
  return std::vector<typename S::scalar>(all.begin() + static_cast<std::ptrdiff_t>(index * n),
                                         all.begin() + static_cast<std::ptrdiff_t>((index + 1) * n));
}

template <class S>
void check_gradients(const std::string& dir, const std::string& name, int threads, train::Loss objective = {},
                     bool frozen_statistics = false) {
  CAPTURE(name);
  CAPTURE(threads);
  train::Parameters<S> p;
  load_start(dir, name, p);
  File batches(test::golden(dir + "/" + name + ".batches.safetensors"));
  File grads(test::golden(dir + "/" + name + ".grads.safetensors"));
  train::WorkerPool pool(threads);
  train::Backprop<S> bp(p, pool, 32, 1e-5, objective, frozen_statistics);
  const auto x = batch<S>(batches, "x", 0), y = batch<S>(batches, "y", 0);
  const double loss = bp.forward_backward(x.data(), y.data(), 32);
  const double torch_loss = grads.tensor("loss")[0];
  CHECK(std::fabs(loss - torch_loss) <= 1e-6 * std::fabs(torch_loss));

  train::Parameters<S> g = p;
  g.values = bp.gradient();
  const auto ours = torch_tensors(g);
  const auto after = torch_tensors(p);
  for (const auto& [key, values] : ours) {
    CAPTURE(key);
    if (key.find("running") != std::string::npos) {
      // The forward pass moved the running statistics as PyTorch's train-mode forward does (frozen:
      // left them, as its eval-mode BatchNorm does).
      const auto& mine = std::find_if(after.begin(), after.end(), [&](const auto& e) { return e.first == key; })->second;
      const auto theirs = grads.tensor("after." + key);
      CHECK(max_diff(mine, theirs) <= 1e-5 * std::max(1.0, max_abs(theirs)));
      continue;
    }
    if (key.find("num_batches") != std::string::npos) continue;
    const auto theirs = grads.tensor("grad." + key);
    // A convolution bias feeding a BatchNorm has gradient 0 in exact arithmetic (the batch mean
    // removes it); PyTorch's value is rounding noise, so its scale is the layer's weight gradient.
    // Frozen statistics do not remove it: there it is a gradient like any other.
    double scale = max_abs(theirs);
    if (!frozen_statistics && key.rfind("convs.", 0) == 0 && key.size() > 5 && key.compare(key.size() - 5, 5, ".bias") == 0)
      scale = max_abs(grads.tensor("grad." + key.substr(0, key.size() - 5) + ".weight"));
    REQUIRE(scale > 0);
    CHECK(max_diff(values, theirs) <= 1e-4 * scale);
  }
}

template <class S>
void check_adam(const std::string& dir, const std::string& name, int threads, train::Loss objective = {},
                bool frozen_statistics = false) {
  CAPTURE(name);
  CAPTURE(threads);
  train::Parameters<S> p;
  load_start(dir, name, p);
  File batches(test::golden(dir + "/" + name + ".batches.safetensors"));
  File final_state(test::golden(dir + "/" + name + ".adam.safetensors"));
  train::WorkerPool pool(threads);
  train::Backprop<S> bp(p, pool, 32, 1e-5, objective, frozen_statistics);
  train::Adam<typename S::scalar> adam;
  adam.resize(p.values.size());
  const auto losses = final_state.tensor("losses");
  for (int s = 0; s < 10; ++s) {
    const auto x = batch<S>(batches, "x", s), y = batch<S>(batches, "y", s);
    adam.begin_step();
    const double loss = bp.step(x.data(), y.data(), 32, [&](int, std::size_t b, std::size_t e) {
      adam.update(p.values.data(), bp.gradient().data(), b, e);
    });
    CHECK(std::fabs(loss - losses[static_cast<std::size_t>(s)]) <= 1e-4 * std::fabs(losses[static_cast<std::size_t>(s)]));
  }
  for (const auto& [key, values] : torch_tensors(p)) {
    CAPTURE(key);
    CHECK(max_diff(values, final_state.tensor(key)) <= 1e-4);
  }
}
}  // namespace parity
