#include "cli/exit_codes.hpp"

#include <iostream>

#include "engine/core/error.hpp"

namespace demlab::cli {

int report_failure(const std::string& command, const std::exception& e) {
  std::ostream& err = std::cerr;
  const std::string head = "demlab " + command + ": ";
  if (dynamic_cast<const InputError*>(&e)) {
    err << head << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (const auto* i = dynamic_cast<const Interrupted*>(&e)) {
    err << head << e.what() << "\n";
    return kExitSignalBase + i->signal();
  }
  if (dynamic_cast<const TargetMissed*>(&e)) {
    err << head << e.what() << "\n";
    return kExitTargetMissed;
  }
  if (dynamic_cast<const RunFailed*>(&e)) {
    err << head << e.what() << "\n";
    return kExitRunFailed;
  }
  if (dynamic_cast<const SimulationError*>(&e)) {
    err << head << "simulation failed: " << e.what() << "\n";
    return kExitRunFailed;
  }
  err << head << "error: " << e.what() << "\n";
  return kExitRunFailed;
}

}  // namespace demlab::cli
