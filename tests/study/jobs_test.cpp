// Batch hygiene of run_jobs (study/jobs.hpp), with /bin/sleep as the jobs:
// SIGINT is forwarded to the running children, which are waited for, and
// the call ends with Interrupted counting them; a lock held by a live process
// keeps its job from starting, a stale one is taken over and removed after.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "engine/core/error.hpp"
#include "study/jobs.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("demlab_jobs_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

Job sleeper(const fs::path& dir, const std::string& name, const char* seconds) {
  Job j;
  j.argv = {"/bin/sleep", seconds};
  j.log_path = (dir / (name + ".log")).string();
  return j;
}

TEST(Jobs, SigintIsForwardedToTheChildrenAndCounted) {
  const fs::path d = scratch("sigint");
  const std::vector<Job> jobs = {sleeper(d, "a", "20"), sleeper(d, "b", "20"), sleeper(d, "c", "20")};
  std::thread signaller([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    ::kill(::getpid(), SIGINT);
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::string message;
  int signal = 0;
  try {
    run_jobs(jobs, 2);
  } catch (const Interrupted& e) {
    message = e.what();
    signal = e.signal();
  }
  signaller.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(signal, SIGINT);
  EXPECT_THAT(message, ::testing::HasSubstr("2 run(s) stopped, 0 complete, 1 not started; rerun the same command"));
  EXPECT_LT(seconds, 15.0) << "the 20 s children were waited out instead of stopped";
  errno = 0;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1) << "a child was left behind";
  EXPECT_EQ(errno, ECHILD);
}

TEST(Jobs, ALiveLockKeepsItsJobFromStartingAStaleOneIsTakenOver) {
  const fs::path d = scratch("locks");
  // A live holder: a child of ours, sleeping.
  const pid_t holder = ::fork();
  if (holder == 0) {
    ::execl("/bin/sleep", "sleep", "30", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::ofstream(d / "live.lock") << holder << "\n";
  // A stale holder: a process that has ended and been reaped.
  const pid_t gone = ::fork();
  if (gone == 0) _exit(0);
  ::waitpid(gone, nullptr, 0);
  std::ofstream(d / "stale.lock") << gone << "\n";

  Job live = sleeper(d, "live", "0"), stale = sleeper(d, "stale", "0");
  live.lock_path = (d / "live.lock").string();
  stale.lock_path = (d / "stale.lock").string();
  const auto results = run_jobs({live, stale}, 2);
  EXPECT_TRUE(results[0].locked);
  EXPECT_EQ(results[0].locker_pid, holder);
  EXPECT_TRUE(fs::exists(d / "live.lock")) << "another process's lock was removed";
  EXPECT_FALSE(results[1].locked);
  EXPECT_EQ(results[1].exit_code, 0);
  EXPECT_FALSE(fs::exists(d / "stale.lock")) << "the lock taken over is released when its job ends";
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
}

}  // namespace
}  // namespace demlab
