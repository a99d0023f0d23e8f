// One mini-batch through the unfolded network in training mode, forward and backward, split over a
// WorkerPool by samples. BatchNorm uses the statistics of the WHOLE batch (biased variance for the
// normalisation, unbiased for running_var, momentum 0.1, as PyTorch), so every BatchNorm is a
// meeting point: each thread sums its samples, the sums are combined in thread order, and every
// thread continues with identical statistics. Gradients are summed in thread order too, so a run is
// bit-for-bit repeatable for a given thread count. With frozen statistics (fine-tuning) every
// BatchNorm normalises by its running statistics instead and leaves them as they are.
//
// A target that is NaN marks an unlabelled beam (dataset.hpp's label mask: a beam the depth camera
// never saw): it adds nothing to the loss and nothing to any gradient, and the loss is the mean over
// the labelled beams only. With every beam labelled the arithmetic is the one of the plain mean.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <ratio>
#include <stdexcept>
#include <vector>

#include "../gamma.hpp"
#include "../head.hpp"
#include "kernels.hpp"
#include "losses.hpp"
#include "parameters.hpp"
#include "pool.hpp"

namespace hallucinate::train {

// Per-sample blocks of rows (margin rows included), channels contiguous.
template <class T>
struct Rows {
  int rows = 0, channels = 0, left = 0;
  std::vector<T> values;
  void resize(int samples, int rows_, int channels_, int left_) {
    rows = rows_;
    channels = channels_;
    left = left_;
    values.assign(static_cast<std::size_t>(samples) * rows * channels, T(0));
  }
  std::ptrdiff_t sample_stride() const noexcept { return static_cast<std::ptrdiff_t>(rows) * channels; }
  T* row(int b, int t) noexcept { return values.data() + b * sample_stride() + static_cast<std::ptrdiff_t>(left + t) * channels; }
  const T* row(int b, int t) const noexcept {
    return values.data() + b * sample_stride() + static_cast<std::ptrdiff_t>(left + t) * channels;
  }
};

template <class S>
class Backprop {
 public:
  using T = typename S::scalar;
  using layout = Layout<S>;
  static constexpr int L = S::layers;
  static constexpr int beams = S::beams;
  static constexpr double momentum = 0.1;  // PyTorch's BatchNorm default
  static constexpr int max_channels = 1024;
  using head_type = typename S::head;
  static constexpr bool distribution = is_distribution_head<head_type>;
  static constexpr int head_channels = S::head_channels;

  // loss: what the step minimises (losses.hpp); the default is the head's own (RMSLE for the point
  // head, as before, and NLL for a distributional one). A loss the head cannot use throws.
  // frozen_statistics: every BatchNorm normalises by its running statistics and leaves them as they
  // are (PyTorch: model.train() with each BatchNorm1d in eval()), so a fine-tuning step changes the
  // weights under the normalisation the network is deployed with.
  Backprop(Parameters<S>& params, WorkerPool& pool, int max_batch, double bn_eps = 1e-5, Loss loss = Loss{},
           bool frozen_statistics = false)
      : p_(params), pool_(pool), max_batch_(max_batch), eps_(bn_eps), objective_(resolve_loss<head_type>(loss)),
        frozen_(frozen_statistics) {
    const int share = (max_batch + pool.size() - 1) / pool.size();
    work_.resize(static_cast<std::size_t>(pool.size()));
    for (auto& w : work_) allocate(w, share);
    gradient_.assign(layout::total(), T(0));
    sums_.assign(static_cast<std::size_t>(pool.size()) * reductions * max_channels, 0.0);
    transposed_.resize(L);
    refresh();
  }

  // After the parameters changed outside a step (loaded, edited): rebuild the transposed weights.
  void refresh() {
    for_each_layer<S>([&](auto li) { transpose<decltype(li)::value>(); });
  }

  // Forward and backward on x, y [batch][beams] (scaled, y the target, NaN = unlabelled): returns the
  // batch loss (0 for a batch without one labelled beam, whose gradient is 0 too).
  // Afterwards gradient() holds d loss / d parameter (trainer layout) and the running statistics
  // have moved one step, as PyTorch's forward in train mode moves them (frozen: not at all).
  double forward_backward(const T* x, const T* y, int batch) {
    run(from_arrays(x, y), batch, nullptr);
    return loss_;
  }
  // The same, then after_gradient(thread, begin, end) on every thread for its slice of the flat
  // parameter array (the optimiser step), then the transposed weights are rebuilt.
  template <class Update>
  double step(const T* x, const T* y, int batch, Update&& after_gradient) {
    std::function<void(int, std::size_t, std::size_t)> f = after_gradient;
    run(from_arrays(x, y), batch, &f);
    return loss_;
  }
  // The same with the batch made on the worker threads: fill(i, x_out, y_out) writes sample i
  // (scan and target, beams values each); each thread fills the samples it trains on.
  template <class Fill, class Update>
  double step_filled(Fill&& fill, int batch, Update&& after_gradient) {
    std::function<void(int, std::size_t, std::size_t)> f = after_gradient;
    run(Filler(fill), batch, &f);
    return loss_;
  }

  const std::vector<T>& gradient() const noexcept { return gradient_; }
  // The last batch's RMSLE of the point output or of a single Laplace's median (the loss itself for
  // rmsle; NaN for a mixture).
  double rmsle() const noexcept { return rmsle_; }
  const Loss& loss() const noexcept { return objective_; }
  bool truncated() const noexcept { return objective_.kind == LossKind::truncated_nll; }
  // The last batch's labelled beams (batch * beams when no target was NaN).
  double labelled() const noexcept { return labelled_; }

 private:
  // Reduction slots: per layer mean, variance, sum dh, sum dh * xhat; then the loss.
  static constexpr int reductions = 4 * L + 1;

  struct Stats {
    std::vector<double> mean;
    std::vector<T> scale, shift, invstd;  // h = z * scale + shift
  };
  struct Work {
    int begin = 0, count = 0;
    Stats stats[L];  // the batch statistics, the same on every thread
    Rows<T> x[L];   // x[l]: input of layer l (x[0] the scan), zero margins for Conv1d windows
    Rows<T> z[L];   // z[l]: layer l's convolution output, before BatchNorm (margins: ConvTranspose1d)
    Rows<T> dx[L];  // dx[l]: d loss / d x[l]
    Rows<T> dz[L];  // dz[l]: d loss / d z[l] (margins zero: read by ConvTranspose1d windows)
    std::vector<T> yhat, target, log_error, grad;
  };

  void allocate(Work& w, int share) {
    for_each_layer<S>([&](auto li) {
      constexpr int l = decltype(li)::value;
      using G = Geometry<S, l>;
      w.x[l].resize(share, G::in_rows, G::in, G::in_left);
      w.dx[l].resize(share, G::in_rows, G::in, G::in_left);
      w.z[l].resize(share, G::out_rows, G::out, G::out_left);
      w.dz[l].resize(share, G::out_rows, G::out, G::out_left);
      w.stats[l].mean.assign(G::out, 0.0);
      w.stats[l].scale.assign(G::out, T(0));
      w.stats[l].shift.assign(G::out, T(0));
      w.stats[l].invstd.assign(G::out, T(0));
    });
    w.yhat.assign(static_cast<std::size_t>(share) * beams, T(0));
    w.target.assign(static_cast<std::size_t>(share) * beams, T(0));
    w.log_error.assign(static_cast<std::size_t>(share) * beams, T(0));
    w.grad.assign(layout::total(), T(0));
  }

  double* slot(int thread, int reduction) noexcept {
    return sums_.data() + (static_cast<std::size_t>(thread) * reductions + reduction) * max_channels;
  }
  // Sum of every thread's slot, in thread order: the same numbers on every thread.
  void combine(int reduction, int channels, double* out) noexcept {
    for (int c = 0; c < channels; ++c) out[c] = 0.0;
    for (int t = 0; t < pool_.size(); ++t) {
      const double* s = slot(t, reduction);
      for (int c = 0; c < channels; ++c) out[c] += s[c];
    }
  }

  using Filler = std::function<void(int, T*, T*)>;
  static Filler from_arrays(const T* x, const T* y) {
    return [x, y](int i, T* xo, T* yo) {
      std::copy(x + static_cast<std::size_t>(i) * beams, x + static_cast<std::size_t>(i + 1) * beams, xo);
      std::copy(y + static_cast<std::size_t>(i) * beams, y + static_cast<std::size_t>(i + 1) * beams, yo);
    };
  }

  void run(const Filler& fill, int batch, std::function<void(int, std::size_t, std::size_t)>* update) {
    if (batch < 1 || batch > max_batch_) throw std::invalid_argument("hallucinate::train: batch size out of range");
    batch_ = batch;
    const int threads = pool_.size();
    for (int t = 0; t < threads; ++t) {
      work_[t].begin = batch * t / threads;
      work_[t].count = batch * (t + 1) / threads - work_[t].begin;
    }
    pool_.run([&](int t) { job(t, fill, update); });
    // After an optimiser step the next forward pass rebuilds the transposed weights.
    transposed_stale_ = update != nullptr;
  }

  void job(int t, const Filler& fill, std::function<void(int, std::size_t, std::size_t)>* update) {
    Work& w = work_[t];
    for (int b = 0; b < w.count; ++b) fill(w.begin + b, w.x[0].row(b, 0), w.target.data() + static_cast<std::size_t>(b) * beams);
    std::fill(w.grad.begin(), w.grad.end(), T(0));
    forward_layers(w, t, std::make_integer_sequence<int, L>{});
    head(w, t);
    backward_layers(w, t, std::make_integer_sequence<int, L>{});
    pool_.barrier(t);
    // Gradient sum in thread order, then the optimiser, each thread on its own slice.
    const std::size_t n = layout::total();
    const std::size_t begin = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(pool_.size());
    const std::size_t end = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(pool_.size());
    for (std::size_t i = begin; i < end; ++i) {
      T sum = work_[0].grad[i];
      for (int u = 1; u < pool_.size(); ++u) sum += work_[u].grad[i];
      gradient_[i] = sum;
    }
    if (update) (*update)(t, begin, end);
  }

  template <int... l>
  void forward_layers(Work& w, int t, std::integer_sequence<int, l...>) {
    (forward<l>(w, t), ...);
  }
  template <int... l>
  void backward_layers(Work& w, int t, std::integer_sequence<int, l...>) {
    (backward<L - 1 - l>(w, t), ...);
  }

  template <int l>
  void forward(Work& w, int t) {
    using G = Geometry<S, l>;
    constexpr int K = G::kernel, Sd = G::stride, P = G::padding, In = G::in, Out = G::out;
    Rows<T>& x = w.x[l];
    Rows<T>& z = w.z[l];
    const T* weight = p_.weight(l);
    const T* bias = p_.bias(l);
    if constexpr (!G::transposed) {
      RowMap<const T> a{x.row(0, -P), G::length_out, x.sample_stride(), Sd * In};
      RowMap<T> c{z.row(0, 0), G::length_out, z.sample_stride(), Out};
      product<T, K * In, Out, false>(a, c, w.count * G::length_out, weight, bias);
    } else {
      for (int b = 0; b < w.count; ++b) {
        T* s = z.values.data() + b * z.sample_stride();
        std::fill(s, s + z.sample_stride(), T(0));
        for (int r = 0; r < G::length_out; ++r) std::copy(bias, bias + Out, z.row(b, r));
      }
      RowMap<const T> a{x.row(0, 0), G::length_in, x.sample_stride(), In};
      RowMap<T> c{z.row(0, -P), G::length_in, z.sample_stride(), Sd * Out};
      product<T, In, K * Out, true>(a, c, w.count * G::length_in, weight);
    }
    batch_statistics<l>(w, t);
    if constexpr (l + 1 < L) {
      Rows<T>& next = w.x[l + 1];
      const Stats& st = w.stats[l];
      for (int b = 0; b < w.count; ++b)
        for (int r = 0; r < G::length_out; ++r) {
          const T* zr = z.row(b, r);
          T* out = next.row(b, r);
          for (int o = 0; o < Out; ++o) {
            const T h = zr[o] * st.scale[o] + st.shift[o];
            out[o] = h > T(0) ? h : T(0);
          }
          if constexpr (G::skip_source >= 0) {
            const T* add = w.x[G::skip_source + 1].row(b, r);
            for (int o = 0; o < Out; ++o) out[o] += add[o];
          }
        }
    }
  }

  // Mean and biased variance over the whole batch (sums of z - k and (z - k)^2 in double, one
  // meeting point per layer; k, the running mean, is close to the batch mean, so the variance
  // E[(z - k)^2] - (E[z] - k)^2 loses no precision to cancellation), then the running statistics. Every thread derives the same numbers from the same
  // sums; thread 0 alone moves the running statistics.
  template <int l>
  void batch_statistics(Work& w, int t) {
    using G = Geometry<S, l>;
    constexpr int Out = G::out;
    Rows<T>& z = w.z[l];
    Stats& st = w.stats[l];
    double* s = slot(t, 4 * l);
    double* q = slot(t, 4 * l + 1);
    double shift[Out];
    for (int o = 0; o < Out; ++o) {
      s[o] = q[o] = 0.0;
      shift[o] = p_.mean(l)[o];  // read before thread 0 moves it (after the barrier below)
    }
    // Local sums per sample (no aliasing, so the loop vectorises), then across samples.
    for (int b = 0; b < w.count; ++b) {
      double ps[Out] = {}, pq[Out] = {};
      for (int r = 0; r < G::length_out; ++r) {
        const T* zr = z.row(b, r);
        for (int o = 0; o < Out; ++o) {
          const double v = static_cast<double>(zr[o]) - shift[o];
          ps[o] += v;
          pq[o] += v * v;
        }
      }
      for (int o = 0; o < Out; ++o) {
        s[o] += ps[o];
        q[o] += pq[o];
      }
    }
    // Meanwhile one thread rebuilds this layer's transposed weights for the coming backward pass.
    if (l % pool_.size() == t && transposed_stale_) transpose<l>();
    pool_.barrier(t);
    const double n = static_cast<double>(batch_) * G::length_out;
    double mean[Out], var[Out];
    combine(4 * l, Out, mean);
    combine(4 * l + 1, Out, var);
    const T* gamma = p_.bn_weight(l);
    const T* beta = p_.bn_bias(l);
    for (int o = 0; o < Out; ++o) {
      const double centred = mean[o] / n;  // E[z] - k
      mean[o] = frozen_ ? shift[o] : centred + shift[o];
      var[o] = frozen_ ? static_cast<double>(p_.var(l)[o]) : std::max(0.0, var[o] / n - centred * centred);
      const double invstd = 1.0 / std::sqrt(var[o] + eps_);
      st.mean[o] = mean[o];
      st.invstd[o] = static_cast<T>(invstd);
      st.scale[o] = static_cast<T>(gamma[o] * invstd);
      st.shift[o] = static_cast<T>(beta[o] - mean[o] * gamma[o] * invstd);
    }
    if (t == 0 && !frozen_) {
      T* rm = p_.mean(l);
      T* rv = p_.var(l);
      for (int o = 0; o < Out; ++o) {
        rm[o] = static_cast<T>((1.0 - momentum) * rm[o] + momentum * mean[o]);
        rv[o] = static_cast<T>((1.0 - momentum) * rv[o] + momentum * var[o] * n / (n - 1.0));
      }
      if (l == L - 1) ++p_.batches_tracked;
    }
  }

  // Last layer's output: ReLU, clamp(max = 1), ^gamma; then the batch RMSLE on scaled values.
  void head(Work& w, int t) {
    if (objective_.kind != LossKind::rmsle) return head_loss(w, t);
    constexpr int l = L - 1;
    const Stats& st = w.stats[l];
    double* s = slot(t, 4 * L);
    double sum = 0.0, count = 0.0;
    for (int b = 0; b < w.count; ++b)
      for (int r = 0; r < beams; ++r) {
        const T h = w.z[l].row(b, r)[0] * st.scale[0] + st.shift[0];
        T c = h > T(0) ? h : T(0);
        c = c < T(1) ? c : T(1);
        const T yhat = gamma_power<typename S::gamma>(c);
        const std::size_t i = static_cast<std::size_t>(b) * beams + r;
        w.yhat[i] = yhat;
        if (std::isnan(w.target[i])) {  // unlabelled: no error, so no gradient
          w.log_error[i] = T(0);
          continue;
        }
        const T d = std::log(yhat + T(1)) - std::log(w.target[i] + T(1));
        w.log_error[i] = d;
        sum += static_cast<double>(d) * d;
        ++count;
      }
    s[0] = sum;
    s[1] = count;
    pool_.barrier(t);
    double total[2] = {0.0, 0.0};
    combine(4 * L, 2, total);
    labelled_ = total[1];
    loss_ = labelled_ > 0.0 ? std::sqrt(total[0] / labelled_) : 0.0;
    rmsle_ = loss_;
  }

  // The last BatchNorm's output of beam r, every head channel.
  static void head_inputs(const Work& w, int b, int r, T* h) noexcept {
    const Stats& st = w.stats[L - 1];
    const T* zr = w.z[L - 1].row(b, r);
    for (int c = 0; c < head_channels; ++c) h[c] = zr[c] * st.scale[c] + st.shift[c];
  }

  // The pinball and NLL losses (mean over the batch's beams), and beside them the RMSLE of the
  // point output or of a single Laplace's median, for the logs.
  void head_loss(Work& w, int t) {
    double* s = slot(t, 4 * L);
    double sum = 0.0, squared = 0.0, count = 0.0;
    const T q = static_cast<T>(objective_.quantile);
    for (int b = 0; b < w.count; ++b)
      for (int r = 0; r < beams; ++r) {
        const T y = w.target[static_cast<std::size_t>(b) * beams + r];
        if (std::isnan(y)) continue;  // unlabelled
        ++count;
        T h[head_channels];
        head_inputs(w, b, r, h);
        T yhat;
        if constexpr (distribution) {
          sum += static_cast<double>(beam_nll<head_type>(h, y, T(1), static_cast<T*>(nullptr), truncated()));
          // A single Laplace's median is its location; a mixture's takes a bisection per beam, which
          // would add half to an epoch: its RMSLE is left to validation (the deployed median).
          if constexpr (head_type::components > 1) continue;
          T c = h[0] > T(0) ? h[0] : T(0);
          c = c < T(1) ? c : T(1);
          yhat = gamma_power<typename S::gamma>(c);
        } else {
          T c = h[0] > T(0) ? h[0] : T(0);
          c = c < T(1) ? c : T(1);
          yhat = gamma_power<typename S::gamma>(c);
          sum += static_cast<double>(pinball(y, yhat, q, static_cast<T*>(nullptr)));
        }
        const double d = std::log(static_cast<double>(yhat) + 1.0) - std::log(static_cast<double>(y) + 1.0);
        squared += d * d;
      }
    s[0] = sum;
    s[1] = squared;
    s[2] = count;
    pool_.barrier(t);
    double total[3] = {0.0, 0.0, 0.0};
    combine(4 * L, 3, total);
    labelled_ = total[2];
    const double n = labelled_;
    loss_ = n > 0.0 ? total[0] / n : 0.0;
    rmsle_ = distribution && head_type::components > 1 ? NAN : n > 0.0 ? std::sqrt(total[1] / n) : 0.0;
  }

  // d loss / d h for every head channel of beam r (pinball, nll), before the BatchNorm backward.
  void head_loss_gradient(const Work& w, int b, int r, T* dh) const noexcept {
    const T y = w.target[static_cast<std::size_t>(b) * beams + r];
    if (std::isnan(y)) {  // unlabelled: teaches nothing
      for (int c = 0; c < head_channels; ++c) dh[c] = T(0);
      return;
    }
    T h[head_channels];
    head_inputs(w, b, r, h);
    const T unit = static_cast<T>(1.0 / labelled_);
    if constexpr (distribution) {
      beam_nll<head_type>(h, y, unit, dh, truncated());
    } else {
      // PyTorch: ReLU passes where h > 0, clamp(max = 1) where its input <= 1.
      if (!(h[0] > T(0)) || h[0] > T(1)) {
        dh[0] = T(0);
        return;
      }
      T dyhat;
      pinball(y, gamma_power<typename S::gamma>(h[0]), static_cast<T>(objective_.quantile), &dyhat);
      dh[0] = unit * dyhat * gamma_slope<typename S::gamma>(h[0]);
    }
  }

  // d loss / d h (the last BatchNorm's output), before the BatchNorm backward.
  T head_gradient(const Work& w, int b, int r, T h) const noexcept {
    // PyTorch: ReLU passes where h > 0, clamp(max = 1) where its input <= 1.
    if (!(h > T(0)) || h > T(1)) return T(0);
    const std::size_t i = static_cast<std::size_t>(b) * beams + r;
    const T yhat = w.yhat[i];
    const T d = w.log_error[i];
    if (d == T(0)) return T(0);  // an unlabelled beam, or one exactly right (the loss may then be 0)
    const T dyhat = static_cast<T>(d / (labelled_ * loss_)) / (yhat + T(1));
    return dyhat * gamma_slope<typename S::gamma>(h);
  }

  template <int l>
  void backward(Work& w, int t) {
    using G = Geometry<S, l>;
    constexpr int K = G::kernel, Sd = G::stride, P = G::padding, In = G::in, Out = G::out;
    const Stats& st = w.stats[l];
    Rows<T>& z = w.z[l];
    Rows<T>& dz = w.dz[l];
    // A decoder output with a skip: the gradient also flows into the encoder output it was added to.
    if constexpr (l + 1 < L) {
      if constexpr (G::skip_source >= 0) {
        Rows<T>& into = w.dx[G::skip_source + 1];
        for (int b = 0; b < w.count; ++b)
          for (int r = 0; r < G::length_out; ++r) {
            const T* from = w.dx[l + 1].row(b, r);
            T* to = into.row(b, r);
            for (int o = 0; o < Out; ++o) to[o] += from[o];
          }
      }
    }
    if constexpr (l == L - 1) {
      // The conv-layer input gradients accumulate (windows overlap, skips add): start from zero.
      for_each_layer<S>([&](auto li) {
        constexpr int j = decltype(li)::value;
        if constexpr (!Geometry<S, j>::transposed && j > 0) std::fill(w.dx[j].values.begin(), w.dx[j].values.end(), T(0));
      });
    }
    // BatchNorm backward: needs sum(dh) and sum(dh * xhat) over the whole batch.
    double* s1 = slot(t, 4 * l + 2);
    double* s2 = slot(t, 4 * l + 3);
    for (int o = 0; o < Out; ++o) s1[o] = s2[o] = 0.0;
    for (int b = 0; b < w.count; ++b) {
      double p1[Out] = {}, p2[Out] = {};
      for (int r = 0; r < G::length_out; ++r) {
        const T* zr = z.row(b, r);
        T* dzr = dz.row(b, r);  // holds dh until the BatchNorm gradient overwrites it below
        if constexpr (l == L - 1) {
          if (objective_.kind == LossKind::rmsle) {
            for (int o = 0; o < Out; ++o) dzr[o] = head_gradient(w, b, r, zr[o] * st.scale[o] + st.shift[o]);
          } else {
            head_loss_gradient(w, b, r, dzr);
          }
        } else {
          const T* dr = w.dx[l + 1].row(b, r);
          for (int o = 0; o < Out; ++o) dzr[o] = zr[o] * st.scale[o] + st.shift[o] > T(0) ? dr[o] : T(0);
        }
        for (int o = 0; o < Out; ++o) {
          const double xhat = (static_cast<double>(zr[o]) - st.mean[o]) * st.invstd[o];
          p1[o] += dzr[o];
          p2[o] += dzr[o] * xhat;
        }
      }
      for (int o = 0; o < Out; ++o) {
        s1[o] += p1[o];
        s2[o] += p2[o];
      }
    }
    pool_.barrier(t);
    double sum_dh[Out], sum_dh_xhat[Out];
    combine(4 * l + 2, Out, sum_dh);
    combine(4 * l + 3, Out, sum_dh_xhat);
    const double n = static_cast<double>(batch_) * G::length_out;
    const T* gamma = p_.bn_weight(l);
    if (t == 0) {
      T* g_gamma = w.grad.data() + layout::entry(l).bn_weight;
      T* g_beta = w.grad.data() + layout::entry(l).bn_bias;
      for (int o = 0; o < Out; ++o) {
        g_gamma[o] += static_cast<T>(sum_dh_xhat[o]);
        g_beta[o] += static_cast<T>(sum_dh[o]);
      }
    }
    T k1[Out], k2[Out], k3[Out], mean[Out];
    for (int o = 0; o < Out; ++o) {
      k1[o] = static_cast<T>(gamma[o] * st.invstd[o]);
      // With the batch's own statistics the mean and variance depend on z too; frozen ones do not.
      k2[o] = frozen_ ? T(0) : static_cast<T>(sum_dh[o] / n);
      k3[o] = frozen_ ? T(0) : static_cast<T>(sum_dh_xhat[o] / n);
      mean[o] = static_cast<T>(st.mean[o]);
    }
    T* g_bias = w.grad.data() + layout::entry(l).bias;
    for (int b = 0; b < w.count; ++b)
      for (int r = 0; r < G::length_out; ++r) {
        const T* zr = z.row(b, r);
        T* dzr = dz.row(b, r);
        for (int o = 0; o < Out; ++o) {
          const T xhat = (zr[o] - mean[o]) * st.invstd[o];
          dzr[o] = k1[o] * (dzr[o] - k2[o] - xhat * k3[o]);
          g_bias[o] += dzr[o];
        }
      }
    // Convolution backward: weight gradient, and the input gradient unless this is the scan.
    T* g_weight = w.grad.data() + layout::entry(l).weight;
    Rows<T>& x = w.x[l];
    Rows<T>& dx = w.dx[l];
    const T* wt = transposed_[l].data();
    if constexpr (!G::transposed) {
      RowMap<const T> windows{x.row(0, -P), G::length_out, x.sample_stride(), Sd * In};
      RowMap<const T> grads{dz.row(0, 0), G::length_out, dz.sample_stride(), Out};
      outer_sum<T, K * In, Out>(windows, grads, w.count, g_weight);
      if constexpr (l > 0) {
        RowMap<T> into{dx.row(0, -P), G::length_out, dx.sample_stride(), Sd * In};
        product<T, Out, K * In, true>(grads, into, w.count * G::length_out, wt);
      }
    } else {
      RowMap<const T> inputs{x.row(0, 0), G::length_in, x.sample_stride(), In};
      RowMap<const T> windows{dz.row(0, -P), G::length_in, dz.sample_stride(), Sd * Out};
      outer_sum<T, In, K * Out>(inputs, windows, w.count, g_weight);
      RowMap<T> into{dx.row(0, 0), G::length_in, dx.sample_stride(), In};
      product<T, K * Out, In, false>(windows, into, w.count * G::length_in, wt);
    }
  }

  // The weight matrix transposed, for the input gradient. Conv1d: [o][k][i]; ConvTranspose1d: [k][o][i].
  template <int l>
  void transpose() {
    using G = Geometry<S, l>;
    constexpr int K = G::kernel, In = G::in, Out = G::out;
    std::vector<T>& wt = transposed_[l];
    wt.resize(static_cast<std::size_t>(G::weights));
    const T* w = p_.weight(l);
    for (int o = 0; o < Out; ++o)
      for (int i = 0; i < In; ++i)
        for (int k = 0; k < K; ++k) {
          const std::size_t to = G::transposed ? (static_cast<std::size_t>(k) * Out + o) * In + i
                                               : (static_cast<std::size_t>(o) * K + k) * In + i;
          wt[to] = w[G::trainer_index(o, i, k)];
        }
  }

  Parameters<S>& p_;
  WorkerPool& pool_;
  int max_batch_;
  double eps_;
  Loss objective_;
  bool frozen_ = false;
  int batch_ = 0;
  double loss_ = 0.0, rmsle_ = 0.0, labelled_ = 0.0;
  std::vector<Work> work_;
  bool transposed_stale_ = false;
  std::vector<T> gradient_;
  std::vector<double> sums_;
  std::vector<std::vector<T>> transposed_;
};

}  // namespace hallucinate::train
