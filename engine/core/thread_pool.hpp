#pragma once
// A fixed team of worker threads for the step loop's parallel passes.
//
// run(blocks, fn) calls fn(b) for every block b in [0, blocks): thread t of
// T (the caller being thread 0) owns the contiguous share
// [t·blocks/T, (t+1)·blocks/T) and runs it from the front; a thread done
// with its own share takes blocks from the back of the others'. The shares
// keep each thread on the same particles pass after pass (their data stays
// in that core's cache), and the stealing evens out uneven blocks (a fixed
// split of ~20 contact blocks left one thread idle for a tenth of the pass).
// What a block computes must depend only on the block,
// never on which thread runs it; callers that sum keep one partial per block
// and add the partials in block order, so every result is the same for any
// thread count (and the same as with no pool at all).
//
// A pass is over when its last block has run, whoever ran it: the caller
// never waits for a worker that has nothing left to do. On a machine whose
// cores are taken by other work a worker may not be scheduled for
// milliseconds; the caller then runs the whole pass itself, as one thread
// would, instead of sleeping until the worker wakes to find the pass done.
// A worker joins a pass only by claiming a block of that same pass (each
// share's range carries the pass's tag), so one that wakes late can never
// run a block of a later pass with the earlier pass's function.
//
// Workers spin for a while (kSpinTime), then sleep on a condition variable:
// a step makes three passes with serial work between them (the walls, a
// Verlet rebuild) of up to a few hundred microseconds, so the spin saves the
// wake-up latency (tens of microseconds on a virtual machine), and sleeping
// keeps an idle simulation (a Lua protocol between steps, a shared machine)
// from burning a core. A worker that comes too late to claim any block of
// the passes it wakes for spins no more until it has claimed one again: the
// cores are busy elsewhere, and its spinning would take time from them and
// from the caller.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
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
  // What a worker needs of one pass, read under the mutex in one go.
  struct Pass {
    uint64_t generation = 0;
    Job job = nullptr;
    void* ctx = nullptr;
    int blocks = 0;
  };
  void dispatch(int blocks, Job job, void* ctx);
  void work(int thread);
  // Runs blocks of the pass until none is left to claim; the number run.
  int run_blocks(int thread, const Pass& pass);
  void run_block(const Pass& pass, int block);
  bool take_front(int share, uint64_t tag, int& block);
  bool take_back(int share, uint64_t tag, int& block);

  // The blocks [front, back) of a share not yet taken and the tag of their
  // pass, packed in one word so that the owner (from the front) and a thief
  // (from the back) claim with one compare-and-swap each. A cache line each:
  // no false sharing.
  struct alignas(64) Share {
    std::atomic<uint64_t> range{0};
  };

  const int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> blocks_done_{0};
  std::unique_ptr<Share[]> shares_;
  bool stop_ = false;
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  int blocks_ = 0;
  std::exception_ptr error_;
};

// fn(b) for every block b in [0, blocks): on the pool when there is one,
// else inline in block order. The callers' results do not depend on which.
template <class F>
void for_each_block(ThreadPool* pool, int blocks, F&& fn) {
  if (pool) {
    pool->run(blocks, fn);
  } else {
    for (int b = 0; b < blocks; ++b) fn(b);
  }
}

// Threads a new Simulation uses when none is asked for: the CLI's --threads,
// 1 unless set. Results do not depend on it (see above).
int default_threads();
void set_default_threads(int threads);
// What "as many as sensible" means for a run: $DEMLAB_THREADS when set (a
// sweep sets it for its sub-runs, to share the cores among its jobs), else
// every core. A malformed $DEMLAB_THREADS is an InputError naming it.
int automatic_threads();

}  // namespace demlab
