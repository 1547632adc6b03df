#pragma once
// The progress line of `demlab run` on stderr: "label | 12.3k steps/s | 45% |
// ETA 20 s", redrawn at most 5 times a second, and nothing at all when stderr
// is not a terminal (a batch job's log would fill with carriage returns).
#include <chrono>
#include <cstdint>
#include <string>

namespace demlab::lua {
struct RunContext;
}

namespace demlab::cli {

class ProgressLine {
 public:
  explicit ProgressLine(const lua::RunContext& ctx);
  void update(double fraction, const std::string& label);  // fraction in [0, 1], < 0 if unknown
  void finish();  // ends the line, so what is printed next starts on its own
  void clear();   // erases the line (before other output); the next update draws it again

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point phase_start(const std::string& label, Clock::time_point now, double fraction);
  const lua::RunContext& ctx_;
  bool on_, shown_ = false;
  bool visible_ = false;  // the line is on the screen now
  Clock::time_point start_, last_, phase_start_;
  int64_t last_steps_ = 0;
  double rate_ = 0.0, last_fraction_ = 0.0;
  size_t width_ = 0;
  std::string phase_;
};

}  // namespace demlab::cli
