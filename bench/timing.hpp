#pragma once
// The benchmarks' one clock: wall time on the steady clock (never the
// system clock, which may jump while a case runs).
#include <chrono>

namespace demlab::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace demlab::bench
