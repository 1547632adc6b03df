#include "study/jobs.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <map>
#include <set>
#include <thread>

#include "engine/core/error.hpp"
#include "engine/core/lock_file.hpp"

namespace demlab {
namespace {

// The signal that asked the jobs to stop (0: none). The handler only sets it;
// the loop below forwards it to the children.
volatile std::sig_atomic_t g_stop_signal = 0;

void on_stop_signal(int sig) { g_stop_signal = sig; }

// SIGINT and SIGTERM caught for the lifetime of a run_jobs call, without
// SA_RESTART so that a blocking waitpid returns at once.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// The lock names the child that writes, so an orphaned child still holds it.
void hand_lock_to(const std::string& path, pid_t child) {
  std::ofstream(path, std::ios::trunc) << child << "\n";
}

pid_t spawn(const Job& job) {
  std::vector<char*> args;
  for (const std::string& a : job.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) simulation_error("cannot fork a sub-run: ", std::strerror(errno));
  if (pid == 0) {
    const int fd = open(job.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(args[0], args.data());
    // exec failed (e.g. the program was rebuilt under a running sweep): the log says why.
    const std::string why = std::string("cannot execute ") + args[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, why.data(), why.size());
    _exit(127);
  }
  return pid;
}

}  // namespace

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, int parallel,
                                const std::function<void(const JobResult&)>& on_done, double start_limit_seconds) {
  if (parallel < 1) input_error("--jobs = ", parallel, ", expected >= 1");
  // The jobs share the cores: each sub-run's engine gets its part of them
  // (results do not depend on it), unless the user set DEMLAB_THREADS.
  if (!std::getenv("DEMLAB_THREADS")) {
    const int share = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / parallel);
    setenv("DEMLAB_THREADS", std::to_string(share).c_str(), 1);
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point began = Clock::now();
  auto may_start = [&] {
    return start_limit_seconds <= 0 || std::chrono::duration<double>(Clock::now() - began).count() < start_limit_seconds;
  };
  std::vector<JobResult> results(jobs.size());
  std::map<pid_t, std::pair<int, Clock::time_point>> running;
  std::set<int> killed;  // job indices killed for their timeout
  // Polled waits: time limits need them, and a stop signal may be taken by
  // another thread of this process, leaving a blocking waitpid asleep.
  StopSignals stop_signals;
  int forwarded = 0, stopped = 0, completed = 0;
  size_t next = 0;
  while ((next < jobs.size() && !g_stop_signal && may_start()) || !running.empty()) {
    if (g_stop_signal && !forwarded) {
      forwarded = g_stop_signal;
      for (const auto& [child, job] : running) ::kill(child, forwarded);
    }
    while (!g_stop_signal && next < jobs.size() && static_cast<int>(running.size()) < parallel && may_start()) {
      const int k = static_cast<int>(next++);
      if (!jobs[k].lock_path.empty()) {
        if (const long holder = take_lock(jobs[k].lock_path)) {
          results[k] = {k, -1, 0.0, false, true, holder};
          if (on_done) on_done(results[k]);
          continue;
        }
      }
      const pid_t child = spawn(jobs[k]);
      if (!jobs[k].lock_path.empty()) hand_lock_to(jobs[k].lock_path, child);
      running[child] = {k, Clock::now()};
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid < 0) {
      if (errno == EINTR) continue;
      simulation_error("waiting for sub-runs failed: ", std::strerror(errno));
    }
    if (pid == 0) {  // none finished: kill the overdue, look again shortly (or forward a stop signal)
      for (const auto& [child, job] : running) {
        const double limit = jobs[job.first].timeout_seconds;
        if (limit > 0 && !killed.count(job.first) &&
            std::chrono::duration<double>(Clock::now() - job.second).count() > limit) {
          ::kill(child, SIGKILL);
          killed.insert(job.first);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    JobResult r;
    r.index = it->second.first;
    r.seconds = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    r.timed_out = killed.count(r.index) != 0;
    running.erase(it);
    if (!jobs[r.index].lock_path.empty()) ::unlink(jobs[r.index].lock_path.c_str());
    results[r.index] = r;
    (forwarded ? stopped : completed) += 1;
    if (on_done) on_done(r);
  }
  if (g_stop_signal) {
    const int sig = g_stop_signal;
    throw Interrupted(sig, cat("interrupted (", sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal",
                               "): ", stopped, " run(s) stopped, ", completed, " complete, ", jobs.size() - next,
                               " not started; rerun the same command to resume"));
  }
  for (size_t k = next; k < jobs.size(); ++k) results[k] = {static_cast<int>(k), -1, 0.0, false, false, 0, true};
  return results;
}

std::string self_executable() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) simulation_error("cannot find the demlab executable (/proc/self/exe)");
  buf[n] = '\0';
  return buf;
}

}  // namespace demlab
