// SecondCore: one helper thread that computes half of every inference (Network::infer_part 1 of 2)
// while the caller computes the other half, for a ring of 720 beams or any network too slow for one
// core. Set-up (the constructor starts the thread) allocates; infer() and hallucinate() do not, and
// give the same bits as Network::infer. The two halves meet between layers (8 meetings for the
// default shape) by spinning on two counters; a partner that is late (descheduled on a busy
// machine) makes the other yield its core instead of burning it. Between scans the helper spins for
// `idle_spin` and then sleeps on a condition variable, so it costs no core at 25 Hz; waking it takes
// the kernel's wake-up latency, which the caller can hide by calling wake() when a scan is expected.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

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

  // Scaled in, scaled out, as Network::infer; `ws` is used by both threads for this call. One caller
  // thread per SecondCore.
  template <class Net>
  void infer(const Net& net, const typename Net::scalar* in, typename Net::scalar* out,
             typename Net::Workspace& ws) noexcept {
    run<Net, false>(net, in, out, ws);
  }
  // Metres in, metres out, as Network::hallucinate.
  template <class Net>
  void hallucinate(const Net& net, const typename Net::scalar* in, typename Net::scalar* out,
                   typename Net::Workspace& ws) noexcept {
    run<Net, true>(net, in, out, ws);
  }
  // Starts the helper spinning again for `idle_spin` (e.g. shortly before the next scan is due).
  void wake() noexcept {
    wakes_.value.fetch_add(1, std::memory_order_seq_cst);
    if (sleeping_.load(std::memory_order_seq_cst)) notify();
  }
  // The helper thread, e.g. to give it the control loop's real-time priority (pthread_setschedparam).
  std::thread::native_handle_type helper_thread() { return helper_.native_handle(); }

 private:
  // Each counter is written by one thread only: at a meeting each side bumps its own and waits for
  // the other's, so the line it waits on moves once per meeting (a shared counter both sides
  // increment would bounce three times).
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
  struct Meet {
    Counter* mine;
    const Counter* other;
    unsigned long count;
    void operator()() noexcept {
      ++count;
      mine->value.store(count, std::memory_order_release);
      wait_until(other->value, count);
    }
  };

  struct Job {
    void (*part)(const Job&, Meet&) noexcept = nullptr;
    const void* net = nullptr;
    const void* in = nullptr;
    void* out = nullptr;
    void* ws = nullptr;
  };

  template <class Net, bool Metres, int Part>
  static void run_part(const Job& job, Meet& meet) noexcept {
    const Net& net = *static_cast<const Net*>(job.net);
    using T = typename Net::scalar;
    const T* in = static_cast<const T*>(job.in);
    T* out = static_cast<T*>(job.out);
    auto& ws = *static_cast<typename Net::Workspace*>(job.ws);
    if constexpr (Metres) {
      net.template hallucinate_part<Part, 2>(in, out, ws, meet);
    } else {
      net.template infer_part<Part, 2>(in, out, ws, meet);
    }
  }

  template <class Net, bool Metres>
  void run(const Net& net, const typename Net::scalar* in, typename Net::scalar* out,
           typename Net::Workspace& ws) noexcept {
    job_.part = &run_part<Net, Metres, 1>;
    job_.net = &net;
    job_.in = in;
    job_.out = out;
    job_.ws = &ws;
    const unsigned long ticket = posted_.value.load(std::memory_order_relaxed) + 1;
    posted_.value.store(ticket, std::memory_order_seq_cst);  // publishes job_
    if (sleeping_.load(std::memory_order_seq_cst)) notify();
    Meet meet{&caller_met_, &helper_met_, caller_met_.value.load(std::memory_order_relaxed)};
    run_part<Net, Metres, 0>(job_, meet);
    wait_until(finished_.value, ticket);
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
      while (posted_.value.load(std::memory_order_acquire) == seen && !stop_.load(std::memory_order_acquire)) {
        cpu_relax();
        if (++spins % 256 == 0 && std::chrono::steady_clock::now() > spin_until) {
          std::unique_lock<std::mutex> lock(mutex_);
          sleeping_.store(true, std::memory_order_seq_cst);
          wake_.wait(lock, [&] {
            return posted_.value.load(std::memory_order_seq_cst) != seen || stop_.load() ||
                   wakes_.value.load(std::memory_order_seq_cst) != seen_wakes;
          });
          sleeping_.store(false, std::memory_order_seq_cst);
          seen_wakes = wakes_.value.load(std::memory_order_seq_cst);
          spin_until = std::chrono::steady_clock::now() + idle_spin_;  // woken: spin again
        }
      }
      if (stop_.load(std::memory_order_acquire)) return;
      seen = posted_.value.load(std::memory_order_acquire);
      Meet meet{&helper_met_, &caller_met_, helper_met_.value.load(std::memory_order_relaxed)};
      job_.part(job_, meet);
      finished_.value.store(seen, std::memory_order_release);
    }
  }

  std::chrono::microseconds idle_spin_;
  Job job_{};
  Counter posted_, finished_;        // jobs handed to the helper, jobs it has finished
  Counter caller_met_, helper_met_;  // meetings each side has reached, over all jobs
  Counter wakes_;                    // wake() calls
  std::atomic<bool> sleeping_{false}, stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread helper_;  // last: starts after every member above exists
};

}  // namespace hallucinate
