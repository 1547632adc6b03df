// Sub-run execution: exit codes, logs, concurrency limit.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "study/jobs.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

TEST(Jobs, ExitCodesAndLogsAreKeptPerJob) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_jobs_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Job> jobs;
  for (int k = 0; k < 5; ++k)
    jobs.push_back({{"/bin/sh", "-c", "echo job" + std::to_string(k) + "; exit " + std::to_string(k)},
                    (dir / ("log" + std::to_string(k))).string()});
  int done = 0;
  const auto results = run_jobs(jobs, 2, [&](const JobResult&) { ++done; });
  EXPECT_EQ(done, 5);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(results[k].index, k);
    EXPECT_EQ(results[k].exit_code, k);
    std::ifstream in(dir / ("log" + std::to_string(k)));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "job" + std::to_string(k));
  }
  fs::remove_all(dir);
}

// A start limit of 0.2 s with one job at a time and jobs of 0.5 s: the first
// starts and finishes (it is not cut short), no other starts.
TEST(Jobs, NoJobStartsAfterTheStartLimit) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_jobs_limit_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Job> jobs;
  for (int k = 0; k < 3; ++k) jobs.push_back({{"/bin/sh", "-c", "sleep 0.5; exit 7"}, (dir / "log").string()});
  int done = 0;
  const auto results = run_jobs(jobs, 1, [&](const JobResult&) { ++done; }, 0.2);
  EXPECT_EQ(done, 1);
  EXPECT_FALSE(results[0].not_started);
  EXPECT_EQ(results[0].exit_code, 7);
  EXPECT_GE(results[0].seconds, 0.5);
  for (int k = 1; k < 3; ++k) {
    EXPECT_TRUE(results[k].not_started) << k;
    EXPECT_EQ(results[k].exit_code, -1) << k;
    EXPECT_EQ(results[k].index, k);
  }
  fs::remove_all(dir);
}

TEST(Jobs, NeverMoreThanTheLimitAtOnce) {
  // Each job appends "+" on start and "-" on end to a shared file; with a
  // limit of 2, the running count read from the file never exceeds 2.
  const fs::path dir = fs::temp_directory_path() / ("demlab_jobs2_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string trace = (dir / "trace").string();
  std::vector<Job> jobs;
  for (int k = 0; k < 6; ++k)
    jobs.push_back({{"/bin/sh", "-c", "echo + >> " + trace + "; sleep 0.05; echo - >> " + trace}, (dir / "log").string()});
  run_jobs(jobs, 2);
  std::ifstream in(trace);
  int running = 0, worst = 0;
  std::string s;
  while (in >> s) {
    running += s == "+" ? 1 : -1;
    worst = std::max(worst, running);
  }
  EXPECT_EQ(running, 0);
  EXPECT_LE(worst, 2);
  EXPECT_GE(worst, 1);
  fs::remove_all(dir);
}

TEST(Jobs, AJobOverItsTimeoutIsKilledTheOthersFinish) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_jobs3_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Job> jobs = {{{"/bin/sleep", "30"}, (dir / "slow").string(), 0.3},
                           {{"/bin/sh", "-c", "sleep 0.1; exit 3"}, (dir / "fast").string(), 10.0}};
  const auto t0 = std::chrono::steady_clock::now();
  const auto results = run_jobs(jobs, 2);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(results[0].timed_out);
  EXPECT_EQ(results[0].exit_code, 128 + 9);  // SIGKILL
  EXPECT_GE(results[0].seconds, 0.3);
  EXPECT_LT(wall, 10.0);  // not the 30 s of the sleep
  EXPECT_FALSE(results[1].timed_out);
  EXPECT_EQ(results[1].exit_code, 3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
