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
// A share's word: the pass's tag (the low 24 bits of its generation) and the
// block range [front, back), 20 bits each. A tag repeats after 16.7 million
// passes (hours of stepping), so a worker that wakes late cannot mistake a
// later pass for its own.
constexpr int kBlockBits = 20;
constexpr uint64_t kBlockMask = (uint64_t{1} << kBlockBits) - 1;
constexpr int kMaxPooledBlocks = static_cast<int>(kBlockMask);
constexpr uint64_t tag_of_generation(uint64_t generation) { return generation & 0xffffff; }
constexpr uint64_t pack(uint64_t tag, uint64_t front, uint64_t back) {
  return tag << (2 * kBlockBits) | back << kBlockBits | front;
}
constexpr uint64_t tag_of(uint64_t r) { return r >> (2 * kBlockBits); }
constexpr uint64_t front_of(uint64_t r) { return r & kBlockMask; }
constexpr uint64_t back_of(uint64_t r) { return (r >> kBlockBits) & kBlockMask; }
}  // namespace

bool ThreadPool::take_front(int share, uint64_t tag, int& block) {
  std::atomic<uint64_t>& range = shares_[share].range;
  uint64_t r = range.load(std::memory_order_relaxed);
  while (tag_of(r) == tag && front_of(r) < back_of(r)) {
    if (range.compare_exchange_weak(r, pack(tag, front_of(r) + 1, back_of(r)), std::memory_order_relaxed)) {
      block = static_cast<int>(front_of(r));
      return true;
    }
  }
  return false;
}

bool ThreadPool::take_back(int share, uint64_t tag, int& block) {
  std::atomic<uint64_t>& range = shares_[share].range;
  uint64_t r = range.load(std::memory_order_relaxed);
  while (tag_of(r) == tag && front_of(r) < back_of(r)) {
    if (range.compare_exchange_weak(r, pack(tag, front_of(r), back_of(r) - 1), std::memory_order_relaxed)) {
      block = static_cast<int>(back_of(r) - 1);
      return true;
    }
  }
  return false;
}

void ThreadPool::run_block(const Pass& pass, int block) {
  try {
    pass.job(pass.ctx, block);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
  if (blocks_done_.fetch_add(1, std::memory_order_acq_rel) + 1 == pass.blocks) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_.notify_one();
  }
}

int ThreadPool::run_blocks(int thread, const Pass& pass) {
  const uint64_t tag = tag_of_generation(pass.generation);
  int ran = 0, b;
  while (take_front(thread, tag, b)) run_block(pass, b), ++ran;
  for (int k = 1; k < threads_; ++k) {
    const int victim = (thread + k) % threads_;
    while (take_back(victim, tag, b)) run_block(pass, b), ++ran;
  }
  return ran;
}

void ThreadPool::dispatch(int blocks, Job job, void* ctx) {
  // Beyond the tag's block range (a billion particles) the pass runs inline:
  // the same results, one thread.
  if (threads_ == 1 || blocks <= 1 || blocks > kMaxPooledBlocks) {
    for (int b = 0; b < blocks; ++b) job(ctx, b);
    return;
  }
  Pass pass;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    ctx_ = ctx;
    blocks_ = blocks;
    error_ = nullptr;
    blocks_done_.store(0, std::memory_order_relaxed);
    const uint64_t generation = generation_.load(std::memory_order_relaxed) + 1;
    const uint64_t tag = tag_of_generation(generation);
    for (int t = 0; t < threads_; ++t) {
      const auto begin = static_cast<uint64_t>(static_cast<int64_t>(blocks) * t / threads_);
      const auto end = static_cast<uint64_t>(static_cast<int64_t>(blocks) * (t + 1) / threads_);
      shares_[t].range.store(pack(tag, begin, end), std::memory_order_relaxed);
    }
    generation_.store(generation, std::memory_order_release);
    pass = {generation, job, ctx, blocks};
  }
  wake_.notify_all();
  run_blocks(0, pass);
  const auto all_done = [this, blocks] { return blocks_done_.load(std::memory_order_acquire) == blocks; };
  if (!spin_until(all_done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, all_done);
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
  bool late = false;  // claimed no block of the last pass it woke for
  for (;;) {
    if (!late) spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; });
    Pass pass;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      if (stop_) return;
      pass = {generation_.load(std::memory_order_relaxed), job_, ctx_, blocks_};
    }
    seen = pass.generation;
    late = run_blocks(thread, pass) == 0;
  }
}

}  // namespace demlab
