// Checkpoint and restart through the demlab binary (docs/checkpoint.md "Checkpoint and
// restart"). With the clock pinned (SOURCE_DATE_EPOCH) a run killed with
// SIGKILL at a random moment and continued with --restart writes the same
// run file, byte for byte, as the run that was never interrupted; so does a
// run stopped by SIGTERM (which writes a final checkpoint and an incomplete
// run file). A damaged, truncated or mismatched checkpoint is refused with a
// message naming the file and what is wrong, and a non-zero exit.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "engine/io/run_file.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kProtocol = std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_2d.lua";
const std::string kCustom = std::string(DEMLAB_SOURCE_DIR) + "/tests/checkpoint/own_loop.lua";

fs::path work_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("demlab_ckpt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Starts `demlab run ARGS...`, stdout and stderr to log.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (!f || ::dup2(::fileno(stdout), 2) < 0) ::_exit(120);
    std::vector<char*> argv;
    static std::string bin = DEMLAB_BINARY, run = "run";
    argv.push_back(bin.data());
    argv.push_back(run.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(121);
  }
  return pid;
}

// Exit status, or 1000 + signal when killed.
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

int run(const std::vector<std::string>& args, const fs::path& log) { return wait_for(spawn(args, log)); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

bool same_bytes(const fs::path& a, const fs::path& b) {
  const std::string x = slurp(a), y = slurp(b);
  return !x.empty() && x == y;
}

void wait_until_exists(const fs::path& p, pid_t pid) {
  for (int k = 0; k < 6000 && !fs::exists(p); ++k) {
    int status;
    if (::waitpid(pid, &status, WNOHANG) == pid) FAIL() << "the run ended before writing " << p;
    std::this_thread::sleep_for(5ms);
  }
}

// The small 2D compression test these cases continue: about 2 s on the development machine.
std::vector<std::string> small(const fs::path& out) {
  return {kProtocol, "--set", "n=120", "--set", "rows=60", "--out", out.string()};
}

// The reference: one run, never interrupted, no checkpointing.
const fs::path& reference() {
  static fs::path ref;
  if (ref.empty()) {
    const fs::path d = work_dir("ref");
    ref = d / "ref.h5";
    EXPECT_EQ(run(small(ref), d / "ref.log"), 0) << slurp(d / "ref.log");
  }
  return ref;
}

TEST(Restart, KilledAtARandomStepThenRestartedGivesTheSameRunFile) {
  const fs::path ref = reference();
  const fs::path d = work_dir("kill");
  std::random_device rd;
  const unsigned seed = rd();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> delay_ms(0, 1200);
  bool killed = false;
  for (int attempt = 0; attempt < 4 && !killed; ++attempt) {
    const fs::path ck = d / "run.ckpt";
    fs::remove(ck);
    fs::remove(d / "killed.h5");  // an earlier attempt that ran to its end wrote one
    std::vector<std::string> args = small(d / "killed.h5");
    args.insert(args.end(), {"--checkpoint-every", "3000", "--checkpoint", ck.string()});
    const pid_t pid = spawn(args, d / "killed.log");
    wait_until_exists(ck, pid);
    const int wait = delay_ms(rng) >> attempt;  // shorter if the run finished first
    std::this_thread::sleep_for(std::chrono::milliseconds(wait));
    ::kill(pid, SIGKILL);
    const int code = wait_for(pid);
    killed = code == 1000 + SIGKILL;
    if (!killed) continue;
    SCOPED_TRACE("killed " + std::to_string(wait) + " ms after the first checkpoint (random seed " +
                 std::to_string(seed) + ")");
    EXPECT_FALSE(fs::exists(d / "killed.h5")) << "a run killed with SIGKILL wrote no run file";
    const fs::path out = d / "restarted.h5";
    ASSERT_EQ(run({"--restart", ck.string(), "--out", out.string()}, d / "restart.log"), 0) << slurp(d / "restart.log");
    EXPECT_TRUE(same_bytes(ref, out)) << "restarted run file differs from the uninterrupted one: " << ref << " " << out;
    const RunRecord rec = read_run_file(out.string());
    EXPECT_TRUE(rec.complete());
  }
  EXPECT_TRUE(killed) << "the run always finished before the kill; make it longer";
}

TEST(Restart, EveryCheckpointOfARunRestartsToTheSameRunFile) {
  // Restarting a copy of the first and of a later checkpoint of one run:
  // the position inside a phase differs, the result must not.
  const fs::path ref = reference();
  const fs::path d = work_dir("each");
  const fs::path ck = d / "run.ckpt";
  std::vector<std::string> args = small(d / "full.h5");
  args.insert(args.end(), {"--checkpoint-every", "4000", "--checkpoint", ck.string(), "--keep-checkpoint"});
  const pid_t pid = spawn(args, d / "full.log");
  wait_until_exists(ck, pid);
  fs::copy_file(ck, d / "first.ckpt");
  ASSERT_EQ(wait_for(pid), 0) << slurp(d / "full.log");
  EXPECT_TRUE(same_bytes(ref, d / "full.h5")) << "checkpointing changed the result of the run itself";
  EXPECT_NE(slurp(d / "first.ckpt"), slurp(ck)) << "only one checkpoint was written";
  for (const char* c : {"first.ckpt", "run.ckpt"}) {
    const fs::path out = d / (std::string(c) + ".h5");
    ASSERT_EQ(run({"--restart", (d / c).string(), "--out", out.string(), "--checkpoint", (d / "again.ckpt").string()},
                  d / "restart.log"),
              0)
        << slurp(d / "restart.log");
    EXPECT_TRUE(same_bytes(ref, out)) << c << ": restarted run file differs from the uninterrupted one";
  }
}

// A run that ends well leaves its run file and no checkpoint beside it (a
// stale copy of the same run); --keep-checkpoint keeps it (the test above).
TEST(Restart, ACompleteRunRemovesItsCheckpoint) {
  const fs::path d = work_dir("removed");
  const fs::path ck = d / "run.ckpt";
  std::vector<std::string> args = small(d / "done.h5");
  args.insert(args.end(), {"--checkpoint-every", "3000", "--checkpoint", ck.string()});
  ASSERT_EQ(run(args, d / "done.log"), 0) << slurp(d / "done.log");
  EXPECT_TRUE(read_run_file((d / "done.h5").string()).complete());
  EXPECT_FALSE(fs::exists(ck)) << slurp(d / "done.log");
  EXPECT_NE(slurp(d / "done.log").find("removed the checkpoint " + ck.string()), std::string::npos) << slurp(d / "done.log");
}

TEST(Restart, SigtermWritesAFinalCheckpointThatRestartsToTheSameRunFile) {
  const fs::path ref = reference();
  const fs::path d = work_dir("term");
  const fs::path ck = d / "run.ckpt";
  // a trigger that never comes due: the only checkpoint is the one SIGTERM writes
  std::vector<std::string> args = small(d / "term.h5");
  args.insert(args.end(), {"--checkpoint-every", "1h", "--checkpoint", ck.string()});
  // The signal must land while the protocol runs: after the handler is in
  // place, before the (short) run ends. How long that takes depends on the
  // machine's load, so shorter delays are tried until one interrupts the run.
  int code = -1;
  for (const auto delay : {700ms, 350ms, 150ms, 60ms, 25ms}) {
    fs::remove(ck);
    fs::remove(d / "term.h5");
    const pid_t pid = spawn(args, d / "term.log");
    std::this_thread::sleep_for(delay);
    ::kill(pid, SIGTERM);
    code = wait_for(pid);
    if (code == 128 + SIGTERM) break;
  }
  ASSERT_EQ(code, 128 + SIGTERM) << "no delay interrupted the run: " << slurp(d / "term.log");
  ASSERT_TRUE(fs::exists(ck)) << slurp(d / "term.log");
  const RunRecord inc = read_run_file((d / "term.h5").string());
  EXPECT_FALSE(inc.complete());
  EXPECT_NE(inc.text_attr("error").find("interrupted (SIGTERM)"), std::string::npos) << inc.text_attr("error");
  EXPECT_NE(slurp(d / "term.log").find("--restart " + ck.string()), std::string::npos) << slurp(d / "term.log");
  const fs::path out = d / "restarted.h5";
  ASSERT_EQ(run({"--restart", ck.string(), "--out", out.string()}, d / "restart.log"), 0) << slurp(d / "restart.log");
  EXPECT_TRUE(same_bytes(ref, out));
}

// A protocol of its own: its own stepping loop, select with a function,
// run_until with a predicate, rows, snapshots (also as VTK), two simulations.
TEST(Restart, OwnSteppingLoopRestartsToTheSameRunFile) {
  const fs::path d = work_dir("own");
  ASSERT_EQ(run({kCustom, "--out", (d / "ref.h5").string(), "--vtk", (d / "vtk_ref").string()}, d / "ref.log"), 0)
      << slurp(d / "ref.log");
  const fs::path ck = d / "run.ckpt";
  const pid_t pid = spawn({kCustom, "--out", (d / "killed.h5").string(), "--checkpoint-every", "1500", "--checkpoint",
                           ck.string(), "--vtk", (d / "vtk").string()},
                          d / "killed.log");
  wait_until_exists(ck, pid);
  std::this_thread::sleep_for(100ms);
  ::kill(pid, SIGKILL);
  ASSERT_EQ(wait_for(pid), 1000 + SIGKILL) << "the run ended before the kill; make it longer";
  const fs::path out = d / "restarted.h5";
  ASSERT_EQ(run({"--restart", ck.string(), "--out", out.string()}, d / "restart.log"), 0) << slurp(d / "restart.log");
  EXPECT_TRUE(same_bytes(d / "ref.h5", out));
  const RunRecord rec = read_run_file(out.string());
  EXPECT_GE(rec.snapshots.size(), 2u);
  // the VTK folder of the restart (the killed run's, from the checkpoint) is the uninterrupted run's
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(d / "vtk_ref")) {
    ++files;
    EXPECT_TRUE(same_bytes(e.path(), d / "vtk" / e.path().filename())) << e.path().filename();
  }
  EXPECT_EQ(files, rec.snapshots.size() + 1) << "a .vtu per snapshot and the .pvd";
}

class Refused : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = work_dir("refused");
    std::vector<std::string> args = small(dir_ / "good.h5");
    args.insert(args.end(), {"--checkpoint-every", "3000", "--checkpoint", (dir_ / "good.ckpt").string()});
    const pid_t pid = spawn(args, dir_ / "good.log");
    wait_until_exists(dir_ / "good.ckpt", pid);
    ::kill(pid, SIGKILL);
    wait_for(pid);
    good_ = slurp(dir_ / "good.ckpt");
  }
  // Restarts from `bytes` written to NAME; expects the exit status and a message matching every regex.
  void expect_refused(const std::string& name, const std::string& bytes, const std::vector<std::string>& extra,
                      const std::vector<std::string>& regexes) {
    const fs::path ck = dir_ / name;
    std::ofstream(ck, std::ios::binary) << bytes;
    std::vector<std::string> args = {"--restart", ck.string(), "--out", (dir_ / (name + ".h5")).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const fs::path log = dir_ / (name + ".log");
    EXPECT_EQ(run(args, log), 2) << slurp(log);
    const std::string text = slurp(log);
    EXPECT_NE(text.find(ck.string()), std::string::npos) << "the message names no file: " << text;
    for (const std::string& re : regexes) EXPECT_NE(text.find(re), std::string::npos) << re << " not in: " << text;
    EXPECT_FALSE(fs::exists(dir_ / (name + ".h5"))) << "a refused restart wrote a run file";
  }
  static fs::path dir_;
  static std::string good_;
};
fs::path Refused::dir_;
std::string Refused::good_;

TEST_F(Refused, Truncated) {
  ASSERT_GT(good_.size(), 1000u);
  expect_refused("truncated.ckpt", good_.substr(0, good_.size() / 2), {}, {"damaged or truncated"});
  expect_refused("cut_one.ckpt", good_.substr(0, good_.size() - 1), {}, {"damaged or truncated"});
}

TEST_F(Refused, Corrupted) {
  std::string bad = good_;
  bad[bad.size() / 3] ^= 0x10;
  expect_refused("flipped.ckpt", bad, {}, {"damaged or truncated"});
}

TEST_F(Refused, EmptyOrNotACheckpoint) {
  expect_refused("empty.ckpt", "", {}, {"not a demlab checkpoint"});
  expect_refused("other.ckpt", slurp(kProtocol), {}, {"not a demlab checkpoint"});
}

TEST_F(Refused, Missing) {
  const fs::path ck = dir_ / "no_such.ckpt";
  const fs::path log = dir_ / "missing.log";
  EXPECT_EQ(run({"--restart", ck.string()}, log), 2);
  EXPECT_NE(slurp(log).find(ck.string() + "': cannot open it"), std::string::npos) << slurp(log);
}

TEST_F(Refused, MismatchedParameters) {
  expect_refused("set.ckpt", good_, {"--set", "n=121", "--set", "rows=60"},
                 {"it was written for --set n=120 rows=60, not n=121 rows=60"});
  expect_refused("seed.ckpt", good_, {"--seed", "2"}, {"it was written for --seed 1, not 2"});
  expect_refused("material.ckpt", good_, {"--material", "sandstone_berea"},
                 {"it was written for --material '', not 'sandstone_berea'"});
}

TEST_F(Refused, ChangedProtocol) {
  // the same protocol from another file whose text differs by a comment
  const fs::path copy = dir_ / "changed.lua";
  std::ofstream(copy) << slurp(kProtocol) << "-- changed\n";
  expect_refused("changed.ckpt", good_, {copy.string()}, {"changed.lua' is missing or changed since"});
}

TEST(CheckpointEvery, BadValuesAreRefusedBeforeAnyWork) {
  const fs::path d = work_dir("every");
  for (const char* v : {"0", "-5", "abc", "5x", "10.5", "0s", "s"}) {
    const fs::path log = d / "log";
    EXPECT_EQ(run({kProtocol, "--checkpoint-every", v, "--out", (d / "x.h5").string()}, log), 2) << v;
    EXPECT_NE(slurp(log).find(std::string("--checkpoint-every ") + v + ": expected a number of steps"),
              std::string::npos)
        << slurp(log);
    EXPECT_FALSE(fs::exists(d / "x.h5"));
  }
}

}  // namespace
}  // namespace demlab
