// The plain reference implementation, kept as the test oracle: PyTorch's semantics written out in
// double precision, channel-major, BatchNorm applied separately (not folded), straight from the
// state_dict tensors. Slow and obvious on purpose. An fp16 or int8 file (io/load.hpp) has folded
// layers and no BatchNorm: its weights are the stored numbers (times the channel's scale).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <hallucinate/io/safetensors.hpp>
#include <hallucinate/spec.hpp>

namespace hallucinate::test {

class ReferenceNetwork {
 public:
  struct Layer {
    bool transposed = false;
    int in = 0, out = 0, kernel = 0, stride = 0, padding = 0, output_padding = 0;
    std::vector<double> weight, bias, bn_weight, bn_bias, mean, var;
    bool folded = false;  // no BatchNorm: a quantised file's layer
  };

  template <class S>
  static ReferenceNetwork from_file(const io::SafetensorsView& file, double eps = 1e-5) {
    ReferenceNetwork net;
    net.beams_ = S::beams;
    net.skip_ = S::skip == Skip::add;
    net.gamma_ = static_cast<double>(S::gamma::num) / static_cast<double>(S::gamma::den);
    net.eps_ = eps;
    for (int l = 0; l < S::layers; ++l) {
      Layer L;
      L.transposed = l >= S::depth;
      L.in = S::in_channels(l);
      L.out = S::out_channels(l);
      L.kernel = S::kernel;
      L.stride = S::stride;
      L.padding = S::padding(l);
      L.output_padding = S::output_padding(l);
      const std::string c = "convs." + std::to_string(l) + ".", b = "bns." + std::to_string(l) + ".";
      L.weight = values(file, c + "weight");
      L.bias = values(file, c + "bias");
      io::TensorInfo t;
      L.folded = !file.find((b + "weight").c_str(), t);
      if (L.folded) {
        if (file.find((c + "weight_scale").c_str(), t)) {
          const std::vector<double> scale = values(file, c + "weight_scale");
          // PyTorch's layout: Conv1d [out, in, k], ConvTranspose1d [in, out, k].
          for (std::size_t e = 0; e < L.weight.size(); ++e) {
            const std::size_t o = L.transposed ? e / std::size_t(L.kernel) % std::size_t(L.out)
                                               : e / std::size_t(L.kernel * L.in);
            L.weight[e] *= scale[o];
          }
        }
        net.layers_.push_back(L);
        continue;
      }
      L.bn_weight = values(file, b + "weight");
      L.bn_bias = values(file, b + "bias");
      L.mean = values(file, b + "running_mean");
      L.var = values(file, b + "running_var");
      net.layers_.push_back(L);
    }
    return net;
  }

  // x: beams values in [0, 1] -> beams values in [0, 1].
  std::vector<double> forward(const std::vector<double>& x) const {
    std::vector<double> h = x;  // channel-major [channels][length]
    int length = beams_;
    const int depth = static_cast<int>(layers_.size()) / 2;
    std::vector<std::vector<double>> encoded;
    std::vector<int> encoded_length;
    for (int l = 0; l < static_cast<int>(layers_.size()); ++l) {
      const Layer& L = layers_[static_cast<std::size_t>(l)];
      int out_length = 0;
      std::vector<double> y = L.transposed ? conv_transpose(L, h, length, out_length) : conv(L, h, length, out_length);
      for (int o = 0; o < L.out; ++o)
        for (int t = 0; t < out_length; ++t) {
          double& v = y[static_cast<std::size_t>(o * out_length + t)];
          const std::size_t oi = static_cast<std::size_t>(o);
          if (!L.folded) v = (v - L.mean[oi]) / std::sqrt(L.var[oi] + eps_) * L.bn_weight[oi] + L.bn_bias[oi];
          v = v > 0 ? v : 0;
        }
      if (l < depth) {
        encoded.push_back(y);
        encoded_length.push_back(out_length);
      } else if (skip_ && l < 2 * depth - 1) {
        const std::vector<double>& e = encoded[static_cast<std::size_t>(2 * depth - 2 - l)];
        if (e.size() != y.size()) throw std::logic_error("skip shapes differ");
        for (std::size_t i = 0; i < y.size(); ++i) y[i] += e[i];
      }
      h = y;
      length = out_length;
    }
    for (double& v : h) v = std::pow(v < 1 ? v : 1, gamma_);
    return h;
  }

 private:
  static std::vector<double> values(const io::SafetensorsView& file, const std::string& name) {
    io::TensorInfo t;
    if (!file.find(name, t)) throw std::runtime_error("reference: no tensor " + name);
    std::vector<double> v(t.elements());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = t.value(i);
    return v;
  }
  // PyTorch Conv1d: y[o][t] = b[o] + sum_i,k w[o][i][k] x[i][t*stride + k - padding].
  static std::vector<double> conv(const Layer& L, const std::vector<double>& x, int n, int& out_length) {
    out_length = (n + 2 * L.padding - L.kernel) / L.stride + 1;
    std::vector<double> y(static_cast<std::size_t>(L.out * out_length));
    for (int o = 0; o < L.out; ++o)
      for (int t = 0; t < out_length; ++t) {
        double acc = L.bias[static_cast<std::size_t>(o)];
        for (int i = 0; i < L.in; ++i)
          for (int k = 0; k < L.kernel; ++k) {
            const int s = t * L.stride + k - L.padding;
            if (s >= 0 && s < n)
              acc += L.weight[static_cast<std::size_t>((o * L.in + i) * L.kernel + k)] * x[static_cast<std::size_t>(i * n + s)];
          }
        y[static_cast<std::size_t>(o * out_length + t)] = acc;
      }
    return y;
  }
  // PyTorch ConvTranspose1d: x[i][s] scatters w[i][o][k] to y[o][s*stride + k - padding].
  static std::vector<double> conv_transpose(const Layer& L, const std::vector<double>& x, int n, int& out_length) {
    out_length = (n - 1) * L.stride - 2 * L.padding + (L.kernel - 1) + L.output_padding + 1;
    std::vector<double> y(static_cast<std::size_t>(L.out * out_length));
    for (int o = 0; o < L.out; ++o)
      for (int t = 0; t < out_length; ++t) y[static_cast<std::size_t>(o * out_length + t)] = L.bias[static_cast<std::size_t>(o)];
    for (int i = 0; i < L.in; ++i)
      for (int s = 0; s < n; ++s)
        for (int o = 0; o < L.out; ++o)
          for (int k = 0; k < L.kernel; ++k) {
            const int t = s * L.stride + k - L.padding;
            if (t >= 0 && t < out_length)
              y[static_cast<std::size_t>(o * out_length + t)] +=
                  L.weight[static_cast<std::size_t>((i * L.out + o) * L.kernel + k)] * x[static_cast<std::size_t>(i * n + s)];
          }
    return y;
  }

  std::vector<Layer> layers_;
  int beams_ = 0;
  bool skip_ = false;
  double gamma_ = 1, eps_ = 1e-5;
};

}  // namespace hallucinate::test
