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
#include <string>
#include <map>
#include <set>
#include <thread>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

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
    _exit(127);  // exec failed; the log stays empty and the code says why
  }
  return pid;
}

}  // namespace

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, int parallel,
                                const std::function<void(const JobResult&)>& on_done) {
  if (parallel < 1) input_error("--jobs = ", parallel, ", expected >= 1");
  // The jobs share the cores: each sub-run's engine gets its part of them
  // (results do not depend on it), unless the user set DEMLAB_THREADS.
  if (!std::getenv("DEMLAB_THREADS")) {
    const int share = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / parallel);
    setenv("DEMLAB_THREADS", std::to_string(share).c_str(), 1);
  }
  using Clock = std::chrono::steady_clock;
  std::vector<JobResult> results(jobs.size());
  std::map<pid_t, std::pair<int, Clock::time_point>> running;
  std::set<int> killed;  // job indices killed for their timeout
  // Blocking waits unless some job has a time limit, which needs polling.
  const bool timed = std::any_of(jobs.begin(), jobs.end(), [](const Job& j) { return j.timeout_seconds > 0; });
  size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      running[spawn(jobs[next])] = {static_cast<int>(next), Clock::now()};
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, timed ? WNOHANG : 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      simulation_error("waiting for sub-runs failed: ", std::strerror(errno));
    }
    if (pid == 0) {  // none finished: kill the overdue, look again shortly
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
    results[r.index] = r;
    if (on_done) on_done(r);
  }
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
