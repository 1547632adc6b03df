#include "cli/run_session.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/exit_codes.hpp"
#include "cli/progress_line.hpp"
#include "cli/protocol_check.hpp"
#include "engine/core/error.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/core/version.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/run_file.hpp"
#include "engine/io/vtk.hpp"
#include "lua/checkpoint.hpp"
#include "lua/lua_state.hpp"
#include "lua/sandbox.hpp"
#include "materials/material_file.hpp"

namespace demlab::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string join_sets(const std::map<std::string, std::string>& m) {
  std::string s;
  for (const auto& [k, v] : m) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s.empty() ? std::string("none") : s;
}

// The folder a file is to be written into exists and may be written: a run
// that cannot write its result must not spend an hour finding that out.
void check_writable_folder(const std::string& file, const char* option) {
  const fs::path dir = fs::absolute(file).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    input_error(option, " ", file, ": the folder '", dir.string(), "' does not exist");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    input_error(option, " ", file, ": the folder '", dir.string(), "' is not writable");
}

// SIGINT or SIGTERM stops a protocol at its next Lua instruction count or
// after the current 1000 steps (the run file is then written, marked
// incomplete); a second one kills, if it comes at least half a second after
// the first. Sooner, it is the same request delivered twice: `timeout` and
// batch schedulers signal both the process and its process group, and a
// run killed by that echo would end with no run file and no message.
// Installed until the run file is written: the echo of the first signal can
// arrive after the protocol has already stopped.
class SignalGuard {
 public:
  SignalGuard() {
    lua::interrupt_requested() = false;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
  }
  ~SignalGuard() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  static void on_signal(int sig) {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
    const int64_t ns = static_cast<int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
    if (!lua::interrupt_requested().exchange(true)) {
      lua::interrupt_signal() = sig;
      first_signal_ns() = ns;
      return;
    }
    if (ns - first_signal_ns() >= 500000000) std::_Exit(kExitSignalBase + sig);
  }
  static std::atomic<int64_t>& first_signal_ns() {
    static std::atomic<int64_t> ns{0};
    return ns;
  }
};

// Whether a Lua file holds anything but white space and comments ("--" to
// the end of the line, "--[[ ... ]]" and "--[==[ ... ]==]" blocks).
bool has_statement(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t i = 0; i < t.size();) {
    if (std::isspace(static_cast<unsigned char>(t[i]))) {
      ++i;
    } else if (t.compare(i, 2, "--") == 0) {
      std::size_t j = i + 2, level = 0;
      if (j < t.size() && t[j] == '[') {
        std::size_t k = j + 1;
        while (k < t.size() && t[k] == '=') ++k;
        if (k < t.size() && t[k] == '[') level = k - j;  // '[' '='* '[': a block of that level
      }
      if (level > 0) {
        const std::string close = "]" + std::string(level - 1, '=') + "]";
        const std::size_t end = t.find(close, j + level + 1);
        i = end == std::string::npos ? t.size() : end + close.size();
      } else {
        const std::size_t end = t.find('\n', j);
        i = end == std::string::npos ? t.size() : end + 1;
      }
    } else {
      return true;
    }
  }
  return false;
}

}  // namespace

RunSession::RunSession(RunRequest request) : r_(std::move(request)) {}
RunSession::~RunSession() = default;

void RunSession::run() {
  if (!r_.restart.empty()) take_restart_identity();
  check_inputs();
  set_up_context();
  set_up_checkpoint();
  set_up_sandbox();
  // A restart's --set are the checkpoint's, checked by the run that wrote it.
  if (r_.restart.empty()) check_set_names(r_.protocol, ctx_);
  stamp_record();
  SignalGuard guard;
  run_protocol();
  write();
}

void RunSession::refuse_restart(const std::string& why) const {
  input_error("cannot restart from checkpoint '", r_.restart, "': ", why);
}

// --restart: the run's identity comes from the checkpoint; what is given again must match it.
void RunSession::take_restart_identity() {
  try {
    ck_ = std::make_shared<lua::Checkpointing>(lua::Checkpointing::read(r_.restart));
  } catch (const std::exception& e) {
    input_error("cannot restart: ", e.what());
  }
  const lua::RunIdentity& id = ck_->identity();
  if (id.program_version != kVersion || id.git_revision != kGitRevision)
    refuse_restart("it was written by demlab " + id.program_version + " (" + id.git_revision + "), this is " + kVersion +
                   " (" + kGitRevision + "); a restart continues bit for bit only on the program that began the run");
  if (r_.protocol.empty()) r_.protocol = id.protocol;
  if (r_.seed_given && r_.seed != id.seed)
    refuse_restart("it was written for --seed " + std::to_string(id.seed) + ", not " + std::to_string(r_.seed));
  r_.seed = id.seed;
  if (r_.material_given && r_.material != id.material)
    refuse_restart("it was written for --material '" + id.material + "', not '" + r_.material + "'");
  r_.material = id.material;
  if (!r_.sets.empty() && r_.sets != id.sets)
    refuse_restart("it was written for --set " + join_sets(id.sets) + ", not " + join_sets(r_.sets) +
                   " (give no --set to take the checkpoint's)");
  r_.sets = id.sets;
  if (r_.unsafe_lua == id.sandboxed)
    refuse_restart(std::string("it was written ") + (id.sandboxed ? "in the sandbox" : "with --unsafe-lua") +
                   "; give the same setting");
  if (r_.vtk.empty()) r_.vtk = id.vtk_dir;
  if (r_.out.empty()) r_.out = id.out;
  if (r_.checkpoint_every.empty()) r_.checkpoint_every = id.checkpoint_every;
  if (r_.checkpoint_file.empty()) r_.checkpoint_file = id.checkpoint_path;
  {
    std::ifstream in(r_.protocol);
    if (!in || fnv1a(read_text(r_.protocol)) != id.protocol_hash)
      refuse_restart("the protocol '" + r_.protocol + "' is missing or changed since the checkpoint was written");
  }
  if (lua::library_hash(lua::library_dir()) != id.library_hash)
    refuse_restart("the protocol library (" + lua::library_dir() + "/demlab/*.lua) changed since the checkpoint was written");
  std::string mpath;
  uint64_t hash = 0;
  try {
    mpath = lua::material_path(r_.material);
    hash = mpath.empty() ? 0 : lua::file_hash(mpath);
  } catch (const std::exception& e) {
    refuse_restart(e.what());
  }
  if (hash != id.material_hash) refuse_restart("the material file '" + mpath + "' changed since the checkpoint was written");
}

// Everything that can be known wrong before the protocol starts is refused
// here, so exit 2 always means that nothing was run and nothing was written.
void RunSession::check_inputs() {
  if (r_.protocol.empty()) input_error("no protocol given (usage: demlab run PROTOCOL.lua [options])");
  std::error_code ec;
  if (!fs::is_regular_file(r_.protocol, ec)) input_error("protocol file '", r_.protocol, "' not found");
  if (!has_statement(r_.protocol))
    input_error("protocol file '", r_.protocol, "' is empty: nothing but white space and comments");
  stem_ = fs::path(r_.protocol).stem().string();
  if (r_.out.empty()) r_.out = stem_ + ".h5";
  check_writable_folder(r_.out, "--out");
  if (!r_.vtk.empty()) VtkSeriesWriter(r_.vtk, stem_);  // creates the folder now: a bad one stops before any work
  // The material the protocol will read (demlab.material): missing or malformed is bad input.
  if (const std::string mpath = lua::material_path(r_.material); !mpath.empty()) read_material_file(mpath);
}

// What the protocol sees of the command line (lua/run_context.hpp), and the engine's thread count.
void RunSession::set_up_context() {
  set_default_threads(r_.threads > 0 ? r_.threads : automatic_threads());
  ctx_.sandboxed = !r_.unsafe_lua;
  ctx_.seed = r_.seed;
  ctx_.material = r_.material;
  ctx_.vtk_dir = r_.vtk;
  ctx_.protocol_path = r_.protocol;
  ctx_.sets = r_.sets;
}

// Checkpointing (lua/checkpoint.hpp): on with --checkpoint-every or --checkpoint, and on a restart.
void RunSession::set_up_checkpoint() {
  if (!ck_ && r_.checkpoint_every.empty() && r_.checkpoint_file.empty()) return;
  int64_t every_steps = 0;
  double every_seconds = 0.0;
  if (!r_.checkpoint_every.empty()) {
    try {
      lua::parse_checkpoint_every(r_.checkpoint_every, every_steps, every_seconds);
    } catch (const std::exception& e) {
      input_error(e.what());
    }
  }
  if (r_.checkpoint_file.empty()) r_.checkpoint_file = r_.out + ".ckpt";
  check_writable_folder(r_.checkpoint_file, "--checkpoint");
  lua::RunIdentity id;
  id.program_version = kVersion;
  id.git_revision = kGitRevision;
  id.protocol = r_.protocol;
  id.protocol_hash = lua::file_hash(r_.protocol);
  id.library_hash = lua::library_hash(lua::library_dir());
  id.material = r_.material;
  const std::string mpath = lua::material_path(r_.material);  // checked by check_inputs
  id.material_hash = mpath.empty() ? 0 : lua::file_hash(mpath);
  id.sets = r_.sets;
  id.seed = r_.seed;
  id.sandboxed = !r_.unsafe_lua;
  id.vtk_dir = r_.vtk;
  id.out = r_.out;
  id.checkpoint_every = r_.checkpoint_every;
  id.checkpoint_path = r_.checkpoint_file;
  if (ck_) {
    ck_->set_identity(id);
    ck_->set_trigger(r_.checkpoint_file, every_steps, every_seconds);
  } else {
    ck_ = std::make_shared<lua::Checkpointing>(r_.checkpoint_file, every_steps, every_seconds, id);
  }
  ctx_.checkpoint = ck_;
}

// What a sandboxed protocol may read: its own folder, the protocol library,
// the materials, the folder of a --material file the user named, the output
// folders, and the packing cache the user named (--set packing_cache=DIR).
void RunSession::set_up_sandbox() {
  auto folder_of = [](const std::string& p) { return fs::absolute(p).parent_path().string(); };
  ctx_.readable_dirs = {folder_of(r_.protocol), lua::library_dir(), lua::materials_dir(), folder_of(r_.out)};
  if (!r_.material.empty() && fs::is_regular_file(r_.material)) ctx_.readable_dirs.push_back(folder_of(r_.material));
  if (!r_.vtk.empty()) ctx_.readable_dirs.push_back(fs::absolute(r_.vtk).string());
  if (auto it = ctx_.sets.find("packing_cache"); it != ctx_.sets.end() && !it->second.empty())
    ctx_.readable_dirs.push_back(fs::absolute(it->second).string());
}

void RunSession::stamp_record() {
  RunRecord& rec = ctx_.record;
  rec.text["protocol_source"] = read_text(r_.protocol);
  rec.text["protocol"] = stem_;
  stamp_provenance(rec);  // created = SOURCE_DATE_EPOCH when set (run_file.hpp: reproducibility)
  rec.text["status"] = "incomplete";
  rec.text["error"] = "";
  rec.text["test"] = "";
  rec.number["seed"] = static_cast<double>(r_.seed);
  for (const auto& [k, v] : ctx_.sets) rec.set_setting(k, v);
}

// A failure names the last checkpoint written, the state to go back to
// (e.g. after a divergence, with a smaller time step or another material).
std::string RunSession::with_checkpoint(const std::string& msg) const {
  const std::string last = ctx_.last_checkpoint();
  if (last.empty()) return msg;
  return msg + " [last good checkpoint: " + last + " at step " + std::to_string(ctx_.checkpoint->last_written_step()) +
         "; continue with demlab run --restart " + last + "]";
}

void RunSession::fail(const std::string& why) {
  ctx_.record.text["status"] = "incomplete";
  ctx_.record.text["error"] = why;
  failed_ = true;
}

void RunSession::run_protocol() {
  ProgressLine line(ctx_);
  ctx_.progress = [&line](double f, const std::string& label) { line.update(f, label); };
  ctx_.before_output = [&line] { line.clear(); };
  const auto t0 = Clock::now();
  std::string failure;
  try {
    lua::LuaState state(&ctx_);
    state.run_file(r_.protocol);
    if (ck_) ck_->check_finished();
    ctx_.record.text["status"] = "complete";
  } catch (const lua::LuaError& e) {
    line.finish();
    failure = e.what();
    fail(with_checkpoint(e.what()));
    if (!(ck_ && ck_->replaying())) {
      std::cerr << "demlab run: protocol failed: " << ctx_.record.text["error"] << "\n";
      if (!e.traceback().empty()) std::cerr << e.traceback() << "\n";
    }
  } catch (const std::exception& e) {
    line.finish();
    failure = e.what();
    fail(with_checkpoint(e.what()));
    if (!(ck_ && ck_->replaying())) std::cerr << "demlab run: error: " << ctx_.record.text["error"] << "\n";
  }
  // A restart that failed before it reached its checkpoint leaves the files as they were.
  if (ck_ && ck_->replaying()) refuse_restart(failure);
  if (!failed_ && !ctx_.divergence.empty()) {
    // The protocol caught the divergence (pcall) and went on: its numbers after it are not a result.
    line.finish();
    fail("the simulation diverged and the protocol went on: " + ctx_.divergence);
    std::cerr << "demlab run: error: " << ctx_.record.text["error"] << "\n";
  }
  if (lua::interrupt_requested()) signal_ = lua::interrupt_signal();
  line.finish();
  ctx_.progress = nullptr;  // they refer to the line, which ends here
  ctx_.before_output = nullptr;
  seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
}

void RunSession::write() {
  RunRecord& rec = ctx_.record;
  const bool stopped = failed_ || signal_;
  if (stopped) {
    // Where to resume from (the error message names it too, with its step).
    const std::string cp = ctx_.last_checkpoint();
    rec.text["last_checkpoint"] = cp.empty() ? "none" : cp;
    std::cerr << "demlab run: last good checkpoint: " << (cp.empty() ? "none (no checkpoint was written)" : cp) << "\n";
  }
  rec.text["sandbox"] = ctx_.sandboxed ? "on" : "off (--unsafe-lua)";
  // The clock is the one thing a pinned run (SOURCE_DATE_EPOCH) must not record.
  if (!reproducible_time())
    rec.set_meta("wall_time", seconds_ + (ck_ && !r_.restart.empty() ? ck_->elapsed_at_checkpoint() : 0.0));
  rec.set_meta("steps_total", static_cast<double>(ctx_.steps));
  std::string closing = "wrote " + r_.out + (stopped ? " (marked incomplete)" : "");
  try {
    write_run_file(r_.out, rec);
  } catch (const std::exception& e) {
    closing = std::string("cannot write the run file: ") + e.what();
    if (!stopped) throw RunFailed(closing);
  }
  if (!stopped) std::cerr << "demlab run: " << closing << "\n";
  write_vtk();
  if (ck_ && ck_->written() > 0)
    std::cerr << "demlab run: " << ck_->written() << " checkpoint(s) written; the last: " << ck_->last_written()
              << " at step " << ck_->last_written_step() << ", " << ck_->last_size() << " bytes ("
              << ck_->last_raw_size() << " before deflate) in " << ck_->last_seconds() << " s"
              << (stopped ? "; continue with demlab run --restart " + ck_->last_written() : std::string()) << "\n";
  if (signal_) throw Interrupted(signal_, closing);  // as a shell reports it
  if (failed_) throw RunFailed(closing);
  remove_checkpoint();
}

// The VTK series is written from the record when the protocol has ended, so
// that the snapshots a protocol dropped again (demlab.uniaxial keeps its peak
// and thins its snapshots to the test's actual length) never reach the folder,
// and a restarted run writes the folder of the uninterrupted one.
void RunSession::write_vtk() const {
  if (r_.vtk.empty()) return;
  const auto& snaps = ctx_.record.snapshots;
  try {
    const std::string pvd = write_vtk_series(r_.vtk, stem_, snaps);
    if (snaps.empty()) {
      std::cerr << "demlab run: warning: --vtk " << r_.vtk << ": the protocol took no snapshot (sim:snapshot), so "
                << pvd << " lists none\n";
      return;
    }
    std::string steps;
    for (const Snapshot& s : snaps) steps += (steps.empty() ? "" : ", ") + std::to_string(s.step);
    std::cerr << "demlab run: wrote " << snaps.size() << " VTK snapshot(s) to " << pvd << " (steps " << steps << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "demlab run: warning: cannot write the VTK series: " << e.what() << "\n";
  }
}

// A complete run file makes the checkpoint it was written beside a stale copy of the same run.
void RunSession::remove_checkpoint() const {
  if (!ck_ || ck_->written() == 0 || r_.keep_checkpoint) return;
  std::error_code ec;
  if (fs::remove(ck_->last_written(), ec))
    std::cerr << "demlab run: removed the checkpoint " << ck_->last_written()
              << " (the run is complete; --keep-checkpoint keeps it)\n";
  else if (ec)
    std::cerr << "demlab run: warning: cannot remove the checkpoint " << ck_->last_written() << ": " << ec.message() << "\n";
}

}  // namespace demlab::cli
