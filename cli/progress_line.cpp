#include "cli/progress_line.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "lua/run_context.hpp"

namespace demlab::cli {
namespace {

std::string human_time(double s) {
  char buf[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  if (s < 100) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 6000) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

}  // namespace

ProgressLine::ProgressLine(const lua::RunContext& ctx) : ctx_(ctx), on_(isatty(STDERR_FILENO)) {}

void ProgressLine::update(double fraction, const std::string& label) {
  if (!on_) return;
  const auto now = Clock::now();
  if (shown_ && now - last_ < std::chrono::milliseconds(200)) return;
  const double dt = std::chrono::duration<double>(now - last_).count();
  const double rate = shown_ && dt > 0 ? (ctx_.steps - last_steps_) / dt : 0.0;
  if (!shown_) start_ = now;
  rate_ = rate_ > 0 && rate > 0 ? 0.7 * rate_ + 0.3 * rate : rate;
  last_ = now;
  last_steps_ = ctx_.steps;
  shown_ = true;
  std::ostringstream os;
  os << label;
  char buf[64];
  std::snprintf(buf, sizeof buf, " | %.1fk steps/s", rate_ / 1000.0);
  os << buf;
  if (fraction >= 0.0 && fraction <= 1.0) {
    const double elapsed = std::chrono::duration<double>(now - phase_start(label, now, fraction)).count();
    std::snprintf(buf, sizeof buf, " | %3.0f%%", 100.0 * fraction);
    os << buf;
    if (fraction > 0.02) os << " | ETA " << human_time(elapsed * (1.0 - fraction) / fraction);
  }
  std::string line = os.str();
  if (line.size() < width_) line.append(width_ - line.size(), ' ');
  width_ = os.str().size();
  std::cerr << '\r' << line << std::flush;
  visible_ = true;
}

void ProgressLine::finish() {
  if (on_ && visible_) std::cerr << '\n';
  shown_ = false;
  visible_ = false;
}

void ProgressLine::clear() {
  if (!on_ || !visible_) return;
  std::cerr << '\r' << std::string(width_, ' ') << '\r' << std::flush;
  visible_ = false;
}

// ETA per phase: a phase starts when the label's first word changes or the fraction drops.
ProgressLine::Clock::time_point ProgressLine::phase_start(const std::string& label, Clock::time_point now, double fraction) {
  const std::string word = label.substr(0, label.find(' '));
  if (word != phase_ || fraction < last_fraction_) {
    phase_ = word;
    phase_start_ = now;
  }
  last_fraction_ = fraction;
  return phase_start_;
}

}  // namespace demlab::cli
