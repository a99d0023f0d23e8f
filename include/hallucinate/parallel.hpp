// SecondCore: one helper thread that computes half of every inference (infer_part 1 of 2, split.hpp)
// while the caller computes the other half, for a ring of 720 beams or any network too slow for one
// core. Set-up (the constructor starts the thread) allocates; infer() and hallucinate() do not, and
// give the same bits as Network::infer. The halves share nothing but the input and the output: each
// recomputes the halo rows it needs, so the two threads meet only at the start and at the end of an
// inference. The helper's half goes to whichever thread claims it first: a caller that has finished
// its own half and finds the helper's unclaimed (the helper descheduled, e.g. by another process on
// the second core) computes it itself, so two cores never take longer than one plus the claim; only
// a helper that has claimed its half is waited for, and then by yielding, not burning, the core.
// Between scans the helper spins for `idle_spin` and then sleeps on a
// condition variable, so it costs no core at 25 Hz; waking it takes the kernel's wake-up latency,
// which the caller can hide by calling wake() when a scan is expected.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "split.hpp"
#include "spin.hpp"

namespace hallucinate {

class SecondCore {
 public:
  explicit SecondCore(std::chrono::microseconds idle_spin = std::chrono::microseconds(200))
      : idle_spin_(idle_spin), helper_([this] { serve(); }) {}
  ~SecondCore() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_one();
    helper_.join();
  }
  SecondCore(const SecondCore&) = delete;
  SecondCore& operator=(const SecondCore&) = delete;

  static constexpr int parts = 2;  // what process() in scan/hallucinator.hpp asks a runner

  // Scaled in, scaled out, as Network::infer; `split` holds both halves' activations for this call.
  // One caller thread per SecondCore.
  template <class S>
  void infer(const Network<S>& net, const typename S::scalar* in, typename S::scalar* out,
             SplitWorkspace<S, 2>& split) noexcept {
    run(net, in, typename S::scalar(1), out, typename S::scalar(1), split);
  }
  // Metres in, metres out, as Network::hallucinate.
  template <class S>
  void hallucinate(const Network<S>& net, const typename S::scalar* in, typename S::scalar* out,
                   SplitWorkspace<S, 2>& split) noexcept {
    using T = typename S::scalar;
    run(net, in, T(1) / net.max_range(), out, net.max_range(), split);
  }
  // Starts the helper spinning again for `idle_spin` (e.g. shortly before the next scan is due).
  void wake() noexcept {
    wakes_.value.fetch_add(1, std::memory_order_seq_cst);
    if (sleeping_.load(std::memory_order_seq_cst)) notify();
  }
  // The helper thread, e.g. to give it the control loop's real-time priority (pthread_setschedparam).
  std::thread::native_handle_type helper_thread() { return helper_.native_handle(); }
  // How many inferences so far found the helper not started and ran both halves on the caller.
  unsigned long caller_took_helper_half() const noexcept {
    return caller_took_.value.load(std::memory_order_relaxed);
  }

 private:
  using Counter = CacheLineCounter;
  static void wait_until(const std::atomic<unsigned long>& v, unsigned long at_least) noexcept {
    for (int spins = 0; v.load(std::memory_order_acquire) < at_least; ++spins) {
      if (spins < 1024) {
        cpu_relax();
      } else {
        std::this_thread::yield();  // the partner was descheduled: let it run
      }
    }
  }

  // The helper's half. Written by the caller before it bumps `ticket` on the same cache line, so the
  // helper gets the job with the line that tells it there is one. `claimed` is the last ticket whose
  // helper half a thread has taken (compare-and-swap from ticket - 1: exactly one thread wins).
  struct alignas(64) Post {
    std::atomic<unsigned long> ticket{0};
    std::atomic<unsigned long> claimed{0};
    void (*part)(const Post&) noexcept = nullptr;
    const void* net = nullptr;
    const void* in = nullptr;
    void* out = nullptr;
    void* split = nullptr;
    double in_scale = 1, out_scale = 1;
  };

  template <class S, int Part>
  static void run_part(const Post& job) noexcept {
    using T = typename S::scalar;
    infer_part<Part, 2>(*static_cast<const Network<S>*>(job.net), static_cast<const T*>(job.in), T(job.in_scale),
                        static_cast<T*>(job.out), T(job.out_scale), *static_cast<SplitWorkspace<S, 2>*>(job.split));
  }

  template <class S>
  void run(const Network<S>& net, const typename S::scalar* in, typename S::scalar in_scale,
           typename S::scalar* out, typename S::scalar out_scale, SplitWorkspace<S, 2>& split) noexcept {
    post_.part = &run_part<S, 1>;
    post_.net = &net;
    post_.in = in;
    post_.out = out;
    post_.split = &split;
    post_.in_scale = double(in_scale);  // exact: a float or double round-trips through double
    post_.out_scale = double(out_scale);
    const unsigned long ticket = post_.ticket.load(std::memory_order_relaxed) + 1;
    post_.ticket.store(ticket, std::memory_order_seq_cst);  // publishes the job
    if (sleeping_.load(std::memory_order_seq_cst)) notify();
    infer_part<0, 2>(net, in, in_scale, out, out_scale, split);
    if (claim(ticket)) {
      infer_part<1, 2>(net, in, in_scale, out, out_scale, split);  // the helper has not started: do its half
      caller_took_.value.fetch_add(1, std::memory_order_relaxed);
    } else {
      wait_until(finished_.value, ticket);
    }
  }

  bool claim(unsigned long ticket) noexcept {
    unsigned long expected = ticket - 1;
    return post_.claimed.compare_exchange_strong(expected, ticket, std::memory_order_acq_rel,
                                                 std::memory_order_acquire);
  }

  void notify() noexcept {
    { std::lock_guard<std::mutex> lock(mutex_); }
    wake_.notify_one();
  }

  void serve() noexcept {
    unsigned long seen = 0, seen_wakes = 0;
    for (;;) {
      auto spin_until = std::chrono::steady_clock::now() + idle_spin_;
      int spins = 0;
      while (post_.ticket.load(std::memory_order_acquire) == seen && !stop_.load(std::memory_order_acquire)) {
        cpu_relax();
        if (++spins % 256 == 0 && std::chrono::steady_clock::now() > spin_until) {
          std::unique_lock<std::mutex> lock(mutex_);
          sleeping_.store(true, std::memory_order_seq_cst);
          wake_.wait(lock, [&] {
            return post_.ticket.load(std::memory_order_seq_cst) != seen || stop_.load() ||
                   wakes_.value.load(std::memory_order_seq_cst) != seen_wakes;
          });
          sleeping_.store(false, std::memory_order_seq_cst);
          seen_wakes = wakes_.value.load(std::memory_order_seq_cst);
          spin_until = std::chrono::steady_clock::now() + idle_spin_;  // woken: spin again
        }
      }
      if (stop_.load(std::memory_order_acquire)) return;
      seen = post_.ticket.load(std::memory_order_acquire);
      if (!claim(seen)) continue;  // the caller took this half; it reads no more of this job
      post_.part(post_);
      finished_.value.store(seen, std::memory_order_release);
    }
  }

  std::chrono::microseconds idle_spin_;
  Post post_;                 // the job handed to the helper, and how many so far
  Counter finished_;          // jobs the helper has finished
  Counter wakes_;             // wake() calls
  Counter caller_took_;       // inferences whose helper half the caller computed
  std::atomic<bool> sleeping_{false}, stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread helper_;  // last: starts after every member above exists
};

}  // namespace hallucinate
