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
  shares_ = std::make_unique<Share[]>(threads_);
  workers_.reserve(threads_ - 1);
  for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { work(t); });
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

namespace {
constexpr uint64_t pack(uint32_t front, uint32_t back) { return static_cast<uint64_t>(back) << 32 | front; }
constexpr uint32_t front_of(uint64_t r) { return static_cast<uint32_t>(r); }
constexpr uint32_t back_of(uint64_t r) { return static_cast<uint32_t>(r >> 32); }
}  // namespace

bool ThreadPool::take_front(int share, int& block) {
  std::atomic<uint64_t>& range = shares_[share].range;
  uint64_t r = range.load(std::memory_order_relaxed);
  while (front_of(r) < back_of(r)) {
    if (range.compare_exchange_weak(r, pack(front_of(r) + 1, back_of(r)), std::memory_order_relaxed)) {
      block = static_cast<int>(front_of(r));
      return true;
    }
  }
  return false;
}

bool ThreadPool::take_back(int share, int& block) {
  std::atomic<uint64_t>& range = shares_[share].range;
  uint64_t r = range.load(std::memory_order_relaxed);
  while (front_of(r) < back_of(r)) {
    if (range.compare_exchange_weak(r, pack(front_of(r), back_of(r) - 1), std::memory_order_relaxed)) {
      block = static_cast<int>(back_of(r) - 1);
      return true;
    }
  }
  return false;
}

void ThreadPool::run_blocks(int thread) {
  auto run = [this](int b) {
    try {
      job_(ctx_, b);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  };
  int b;
  while (take_front(thread, b)) run(b);
  for (int k = 1; k < threads_; ++k) {
    const int victim = (thread + k) % threads_;
    while (take_back(victim, b)) run(b);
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
    for (int t = 0; t < threads_; ++t) {
      const auto begin = static_cast<uint32_t>(static_cast<int64_t>(blocks) * t / threads_);
      const auto end = static_cast<uint32_t>(static_cast<int64_t>(blocks) * (t + 1) / threads_);
      shares_[t].range.store(pack(begin, end), std::memory_order_relaxed);
    }
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  run_blocks(0);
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

void ThreadPool::work(int thread) {
  uint64_t seen = 0;
  for (;;) {
    spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_acquire);
    }
    run_blocks(thread);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace demlab
