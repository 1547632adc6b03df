#pragma once
// Two kinds of failure, kept apart because users act on them differently:
// InputError is bad set-up (a file, a field, a value) found before or while
// building a simulation; SimulationError is a run that went wrong (divergence,
// a broken invariant) and names the step and the particle.
#include <sstream>
#include <stdexcept>
#include <string>

namespace demlab {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// SIGINT or SIGTERM stopped the work; what() says what was kept. Exits 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Builds a message from streamable parts: input_error("field 'knc': got ", v, ", expected > 0").
template <class... Parts>
std::string cat(const Parts&... parts) {
  std::ostringstream os;
  os.precision(12);
  (os << ... << parts);
  return os.str();
}

template <class... Parts>
[[noreturn]] void input_error(const Parts&... parts) {
  throw InputError(cat(parts...));
}

template <class... Parts>
[[noreturn]] void simulation_error(const Parts&... parts) {
  throw SimulationError(cat(parts...));
}

}  // namespace demlab
