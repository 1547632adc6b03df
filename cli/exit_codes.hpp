#pragma once
// The exit status of every demlab command, in one table. Scripts, batch
// schedulers and demlab itself (sweep, calibrate and regress run `demlab run`
// as children) act on it, so a status means the same whichever command gives
// it: 2 says "fix the command line or the files, nothing was done", 1 says
// "the work began and failed, look at what it wrote". docs/exit-codes.md is
// this table for readers; `demlab --help` prints it from here.
//
// A command reports failure by throwing, never by printing and returning a
// number: InputError and SimulationError (engine/core/error.hpp) and the
// three errors below. main (cli/main.cpp) catches them and report_failure()
// prints the message and gives the status of this table.
#include <exception>
#include <stdexcept>
#include <string>

#include "engine/core/error.hpp"

namespace demlab::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitRunFailed = 1,
  kExitBadInput = 2,
  kExitIncomplete = 3,
  kExitTargetMissed = 4,
  kExitSignalBase = 128,  // + the signal number, as a shell reports a process a signal ended
};

struct ExitCodeRow {
  const char* code;
  const char* meaning;
};

inline constexpr ExitCodeRow kExitCodeTable[] = {
    {"0", "success"},
    {"1", "the work began and failed: a protocol error or a divergence (the run file is written, marked "
          "incomplete, with the error), a virtual test of a calibration that gave no result, a regression "
          "case outside its tolerance"},
    {"2", "bad input, found before any work: options, --set, protocol, material or checkpoint files, "
          "an output folder that cannot be written, a damaged run file; nothing was run or written"},
    {"3", "demlab sweep --stop-after reached its time limit before every run had started: the results table "
          "is written, its runs not started marked complete = 0; rerun to continue"},
    {"4", "demlab calibrate ran to its end but missed a target (the report says which and by how much)"},
    {"128+N", "stopped by signal N (130: SIGINT, 143: SIGTERM); a run file, if any, is marked incomplete"},
};

// The work began and failed; what() is the closing line (the details were
// printed as they happened, e.g. the protocol's error and traceback).
class RunFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A calibration finished without meeting every target.
class TargetMissed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using demlab::Interrupted;  // engine/core/error.hpp: sweeps raise it too

// The one mapping from a command's error to its message on stderr ("demlab
// COMMAND: ...") and its exit status; main uses it, and a sweep rank before
// MPI_Abort (cli/cmd_sweep.cpp).
int report_failure(const std::string& command, const std::exception& e);

}  // namespace demlab::cli
