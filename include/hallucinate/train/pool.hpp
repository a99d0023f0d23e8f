// A fixed team of threads that run one job together, with a barrier the job can wait on.
// Training waits at a barrier a few dozen times per mini-batch (every BatchNorm needs the whole
// batch's statistics), so waits spin briefly before yielding the core.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "../spin.hpp"

namespace hallucinate::train {

class WorkerPool {
 public:
  explicit WorkerPool(int threads) : size_(threads < 1 ? 1 : threads), arrivals_(static_cast<std::size_t>(size_)) {
    for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { serve(t); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    for (auto& th : threads_) th.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const noexcept { return size_; }

  // Runs job(thread) on every thread of the team (thread 0 is the caller) and returns when all are done.
  void run(const std::function<void(int)>& job) {
    if (size_ == 1) {
      job(0);
      return;
    }
    job_ = &job;
    done_.store(0, std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    job(0);
    wait_until([&] { return done_.load(std::memory_order_acquire) == size_ - 1; });
  }

  // Inside a job (thread t): returns once every thread of the team has arrived. Each thread counts
  // its arrivals on a cache line of its own and waits until every other count has caught up, so
  // a barrier costs one line transfer per partner instead of a shared counter bouncing between
  // all of them. A waiter spins for some tens of microseconds (longer than the usual imbalance,
  // shorter than a wake-up through the kernel costs when repeated ~20 times per batch), then
  // sleeps, so that on a busy machine it hands its core to the thread it is waiting for.
  void barrier(int t) {
    if (size_ == 1) return;
    const unsigned long target = arrivals_[static_cast<std::size_t>(t)].value.load(std::memory_order_relaxed) + 1;
    arrivals_[static_cast<std::size_t>(t)].value.store(target, std::memory_order_seq_cst);
    if (sleepers_.value.load(std::memory_order_seq_cst) > 0) {
      { std::lock_guard<std::mutex> lock(barrier_mutex_); }
      barrier_wake_.notify_all();
    }
    auto all_arrived = [&] {
      for (int u = 0; u < size_; ++u)
        if (arrivals_[static_cast<std::size_t>(u)].value.load(std::memory_order_acquire) < target) return false;
      return true;
    };
    for (int spin = 0; spin < 20000; ++spin) {
      if (all_arrived()) return;
      cpu_relax();
    }
    std::unique_lock<std::mutex> lock(barrier_mutex_);
    sleepers_.value.fetch_add(1, std::memory_order_seq_cst);
    barrier_wake_.wait(lock, all_arrived);
    sleepers_.value.fetch_sub(1, std::memory_order_seq_cst);
  }

 private:
  using Slot = CacheLineCounter;
  template <class Ready>
  static void wait_until(Ready&& ready) noexcept {
    for (int spin = 0; !ready(); ++spin)
      if (spin > 4000) std::this_thread::yield();
  }

  void serve(int t) {
    unsigned seen = 0;
    while (true) {
      // Spin a little (the next mini-batch usually follows at once), then sleep.
      for (int spin = 0; spin < 20000 && generation_.load(std::memory_order_acquire) == seen; ++spin) {
      }
      if (generation_.load(std::memory_order_acquire) == seen) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      }
      seen = generation_.load(std::memory_order_acquire);
      if (stop_) return;
      (*job_)(t);
      done_.fetch_add(1, std::memory_order_acq_rel);
    }
  }

  int size_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<unsigned> generation_{0};
  std::atomic<int> done_{0};
  std::vector<Slot> arrivals_;  // barriers each thread has reached
  Slot sleepers_;               // threads asleep in a barrier
  std::mutex barrier_mutex_;
  std::condition_variable barrier_wake_;
  const std::function<void(int)>* job_ = nullptr;
  bool stop_ = false;
};

}  // namespace hallucinate::train
