#include "engine/core/thread_pool.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>

#include "engine/core/error.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define DEMLAB_CPU_RELAX() _mm_pause()
#else
#define DEMLAB_CPU_RELAX() std::this_thread::yield()
#endif

namespace demlab {
namespace {

// Longer than the serial gap between two passes of one step, short enough
// not to matter when the cores are shared with other work. Timed, not
// counted: a pause instruction lasts 10 to 140 cycles depending on the CPU.
constexpr auto kSpinTime = std::chrono::microseconds(300);

// Spins until done() or kSpinTime has passed; true if done() came true.
template <class Done>
bool spin_until(Done done) {
  const auto until = std::chrono::steady_clock::now() + kSpinTime;
  for (;;) {
    for (int s = 0; s < 64; ++s) {
      if (done()) return true;
      DEMLAB_CPU_RELAX();
    }
    if (std::chrono::steady_clock::now() >= until) return done();
  }
}

std::atomic<int> g_default_threads{1};

}  // namespace

int default_threads() { return g_default_threads.load(std::memory_order_relaxed); }
void set_default_threads(int threads) { g_default_threads.store(std::max(1, threads), std::memory_order_relaxed); }

int automatic_threads() {
  if (const char* env = std::getenv("DEMLAB_THREADS"); env && *env) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (*end != '\0' || n < 1 || n > 1024)
      input_error("DEMLAB_THREADS = '", env, "': expected a whole number of threads from 1 to 1024");
    return static_cast<int>(n);
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

ThreadPool::ThreadPool(int threads) : threads_(std::max(1, threads)) {
  workers_.reserve(threads_ - 1);
  for (int t = 1; t < threads_; ++t) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void ThreadPool::run_blocks() {
  for (int b; (b = next_block_.fetch_add(1, std::memory_order_relaxed)) < blocks_;) {
    try {
      job_(ctx_, b);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void ThreadPool::dispatch(int blocks, Job job, void* ctx) {
  if (threads_ == 1 || blocks <= 1) {
    for (int b = 0; b < blocks; ++b) job(ctx, b);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    ctx_ = ctx;
    blocks_ = blocks;
    error_ = nullptr;
    pending_.store(threads_ - 1, std::memory_order_relaxed);
    next_block_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  run_blocks();
  if (!spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; })) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
  }
  std::exception_ptr error;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    error = error_;
  }
  if (error) std::rethrow_exception(error);
}

void ThreadPool::work() {
  uint64_t seen = 0;
  for (;;) {
    spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_acquire);
    }
    run_blocks();
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace demlab
