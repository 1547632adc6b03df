#pragma once
// Running many virtual tests at once: each test is a child process
// (`demlab run …`), at most `jobs` at a time, its stdout and stderr kept in
// a log file beside its run file. Separate processes keep a crash or a Lua
// error in one sample from taking the sweep down, and let a killed sweep be
// resumed by looking at which run files are complete.
//
// SIGINT and SIGTERM while jobs run are forwarded to every running child;
// the children are waited for (a `demlab run` marks its file incomplete and
// keeps its checkpoint), no new job starts, and run_jobs throws Interrupted
// ("interrupted: 2 runs stopped, 14 complete; rerun the same command to
// resume"). A job with a lock_path holds that lock file (holding the child's
// pid) while it runs: a job whose lock another live process holds is not
// started (locked = true), so a rerun never starts a sample that an earlier
// process still writes; a lock whose process is gone is taken over.
#include <functional>
#include <string>
#include <vector>

namespace demlab {

struct Job {
  std::vector<std::string> argv;  // argv[0] is the program path
  std::string log_path;           // stdout+stderr go here
  double timeout_seconds = 0.0;   // > 0: killed (SIGKILL) when it runs longer; 0: no limit
  std::string lock_path;          // "" or the lock file held while it runs (e.g. <run file>.lock)
};

struct JobResult {
  int index = 0;         // position in the job list
  int exit_code = 0;     // 128 + signal number when killed by a signal
  double seconds = 0.0;
  bool timed_out = false;  // killed for exceeding its timeout (exit_code 128 + SIGKILL)
  bool locked = false;     // not run: another live process (locker_pid) holds its lock
  long locker_pid = 0;
  bool not_started = false;  // not run: the start limit had passed (exit_code -1)
};

// Runs the jobs, at most `jobs` concurrently, and calls on_done (in the
// calling thread) as each finishes. Returns all results in job order.
// start_limit_seconds > 0: no job starts later than that after the call
// (the running ones finish); the rest come back not_started, without on_done.
std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, int parallel,
                                const std::function<void(const JobResult&)>& on_done = {},
                                double start_limit_seconds = 0.0);

// The path of the running executable (/proc/self/exe), to launch sub-runs.
std::string self_executable();

}  // namespace demlab
