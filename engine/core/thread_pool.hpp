#pragma once
// A fixed team of worker threads for the step loop's parallel passes.
//
// run(blocks, fn) calls fn(b) for every block b in [0, blocks): the threads
// (the calling one among them) claim the blocks in turn from a shared
// counter, so a thread that drew the lighter blocks takes more of them (a
// fixed split of ~20 uneven contact blocks left one thread idle for a tenth
// of the pass). What a block computes must depend only on the block,
// never on which thread runs it; callers that sum keep one partial per block
// and add the partials in block order, so every result is the same for any
// thread count (and the same as with no pool at all).
//
// Workers spin for a while (kSpinTime), then sleep on a condition variable:
// a step makes three passes with serial work between them (the walls, a
// Verlet rebuild) of up to a few hundred microseconds, so the spin saves the
// wake-up latency (tens of microseconds on a virtual machine), and sleeping
// keeps an idle simulation (a Lua protocol between steps, a shared machine)
// from burning a core.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace demlab {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return threads_; }

  // Blocks until every block has run. An exception thrown by fn on any
  // thread is rethrown here (the first one; the other blocks still run).
  template <class F>
  void run(int blocks, F&& fn) {
    auto call = [](void* ctx, int b) { (*static_cast<std::remove_reference_t<F>*>(ctx))(b); };
    dispatch(blocks, call, &fn);
  }

 private:
  using Job = void (*)(void*, int);
  void dispatch(int blocks, Job job, void* ctx);
  void work();
  void run_blocks();

  const int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<int> next_block_{0};
  bool stop_ = false;
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  int blocks_ = 0;
  std::exception_ptr error_;
};

// Threads a new Simulation uses when none is asked for: the CLI's --threads,
// 1 unless set. Results do not depend on it (see above).
int default_threads();
void set_default_threads(int threads);
// What "as many as sensible" means for a run: $DEMLAB_THREADS when set (a
// sweep sets it for its sub-runs, to share the cores among its jobs), else
// every core. A malformed $DEMLAB_THREADS is an InputError naming it.
int automatic_threads();

}  // namespace demlab
