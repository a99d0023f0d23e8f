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

namespace hallucinate::train {

class WorkerPool {
 public:
  explicit WorkerPool(int threads) : size_(threads < 1 ? 1 : threads) {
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

  // Inside a job: returns once every thread of the team has arrived. A waiter spins for some tens
  // of microseconds (longer than the usual imbalance between threads, shorter than a wake-up
  // through the kernel costs when repeated ~20 times per batch), then sleeps, so that on a busy machine it
  // hands its core to the thread it is waiting for instead of competing with it.
  void barrier() {
    if (size_ == 1) return;
    const unsigned phase = phase_.load();
    if (arrived_.fetch_add(1) == size_ - 1) {
      arrived_.store(0);
      phase_.store(phase + 1);
      if (sleepers_.load() > 0) {
        { std::lock_guard<std::mutex> lock(barrier_mutex_); }
        barrier_wake_.notify_all();
      }
      return;
    }
    for (int spin = 0; spin < 100000; ++spin)
      if (phase_.load(std::memory_order_acquire) != phase) return;
    std::unique_lock<std::mutex> lock(barrier_mutex_);
    sleepers_.fetch_add(1);
    barrier_wake_.wait(lock, [&] { return phase_.load() != phase; });
    sleepers_.fetch_sub(1);
  }

 private:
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
  std::atomic<int> arrived_{0};
  std::atomic<unsigned> phase_{0};
  std::atomic<int> sleepers_{0};
  std::mutex barrier_mutex_;
  std::condition_variable barrier_wake_;
  const std::function<void(int)>* job_ = nullptr;
  bool stop_ = false;
};

}  // namespace hallucinate::train
