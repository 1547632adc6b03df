// demlab run PROTOCOL.lua: runs a lab protocol in the embedded Lua state and
// writes its run file. The file is written whatever happens once the
// protocol has started: status "complete" only when the script ran to its
// end, otherwise "incomplete" with the error message, so a failed run is
// never mistaken for a finished one.
#include <unistd.h>

#include <boost/program_options.hpp>
#include <atomic>
#include <csignal>
#include <ctime>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/core/version.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/run_file.hpp"
#include "engine/io/vtk.hpp"
#include "lua/checkpoint.hpp"
#include "lua/lua_state.hpp"
#include "lua/run_context.hpp"
#include "lua/sandbox.hpp"

namespace demlab::cli {
namespace {

namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

std::string human_time(double s) {
  char buf[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  if (s < 100) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 6000) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

// The progress line on stderr: "label | 12.3k steps/s | 45% | ETA 20 s",
// redrawn at most 5 times a second; nothing when stderr is not a terminal.
class ProgressLine {
 public:
  explicit ProgressLine(const lua::RunContext& ctx) : ctx_(ctx), on_(isatty(STDERR_FILENO)) {}
  void update(double fraction, const std::string& label) {
    if (!on_) return;
    const auto now = Clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(200)) return;
    const double dt = std::chrono::duration<double>(now - last_).count();
    const double rate = shown_ && dt > 0 ? (ctx_.steps - last_steps_) / dt : 0.0;
    if (!shown_) start_ = now;
    rate_ = rate_ > 0 && rate > 0 ? 0.7 * rate_ + 0.3 * rate : rate;
    last_ = now;
    last_steps_ = ctx_.steps;
    shown_ = true;
    std::ostringstream os;
    os << label;
    char buf[64];
    std::snprintf(buf, sizeof buf, " | %.1fk steps/s", rate_ / 1000.0);
    os << buf;
    if (fraction >= 0.0 && fraction <= 1.0) {
      const double elapsed = std::chrono::duration<double>(now - phase_start(label, now, fraction)).count();
      std::snprintf(buf, sizeof buf, " | %3.0f%%", 100.0 * fraction);
      os << buf;
      if (fraction > 0.02) os << " | ETA " << human_time(elapsed * (1.0 - fraction) / fraction);
    }
    std::string line = os.str();
    if (line.size() < width_) line.append(width_ - line.size(), ' ');
    width_ = os.str().size();
    std::cerr << '\r' << line << std::flush;
  }
  void finish() {
    if (on_ && shown_) std::cerr << '\n';
    shown_ = false;
  }

 private:
  // ETA per phase: a phase starts when the label's first word changes or the fraction drops.
  Clock::time_point phase_start(const std::string& label, Clock::time_point now, double fraction) {
    const std::string word = label.substr(0, label.find(' '));
    if (word != phase_ || fraction < last_fraction_) {
      phase_ = word;
      phase_start_ = now;
    }
    last_fraction_ = fraction;
    return phase_start_;
  }
  const lua::RunContext& ctx_;
  bool on_, shown_ = false;
  Clock::time_point start_, last_, phase_start_;
  int64_t last_steps_ = 0;
  double rate_ = 0.0, last_fraction_ = 0.0;
  size_t width_ = 0;
  std::string phase_;
};

}  // namespace

int cmd_run(int argc, char** argv) {
  // A protocol's print() lines reach a log file (a batch job's output) as
  // they are printed, not when a 4 KiB buffer fills or the run ends.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  po::options_description opts("demlab run PROTOCOL.lua [options]\n\nRuns a lab protocol (Lua) and writes an HDF5 run file.\nOptions");
  std::vector<std::string> sets;
  std::string material, out, vtk, protocol, checkpoint_every, checkpoint_file, restart;
  uint64_t seed = 1;
  int threads = 0;
  bool unsafe_lua = false;
  opts.add_options()
      ("help,h", "show this help")
      ("material,m", po::value(&material), "material file (or a name from materials/); default: the embedded default material")
      ("set,s", po::value(&sets)->composing(), "protocol parameter name=value (repeatable); see the protocol's demlab.params")
      ("out,o", po::value(&out), "run file to write (default: <protocol name>.h5 in the current directory)")
      ("vtk", po::value(&vtk), "also write particle snapshots as VTK (.vtu + .pvd) into this directory")
      ("seed", po::value(&seed)->default_value(1), "random seed (specimen generation and anything else random)")
      ("threads", po::value(&threads)->default_value(0),
       "engine threads; 0: $DEMLAB_THREADS, else every core (results are the same for any count)")
      ("unsafe-lua", po::bool_switch(&unsafe_lua),
       "lift the protocol sandbox: all Lua libraries (io, os, C modules) and file reads anywhere")
      ("checkpoint-every", po::value(&checkpoint_every),
       "write a checkpoint every N steps (5000) or wall seconds (30s, 10m, 1h); SIGINT/SIGTERM then write a final one")
      ("checkpoint", po::value(&checkpoint_file), "the checkpoint file (default: <run file>.ckpt)")
      ("restart", po::value(&restart),
       "continue the run a checkpoint file holds (protocol, --set, --seed and --material come from it); "
       "the result is identical to the uninterrupted run");
  po::options_description hidden;
  hidden.add_options()("protocol", po::value(&protocol));
  po::options_description all;
  all.add(opts).add(hidden);
  po::positional_options_description pos;
  pos.add("protocol", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "demlab run: " << e.what() << "\n\n" << opts << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << opts << "\n";
    return 0;
  }
  // --restart: the run's identity comes from the checkpoint; what is given again must match it
  std::shared_ptr<lua::Checkpointing> ck;
  std::map<std::string, std::string> set_map;
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "demlab run: --set " << s << ": expected name=value\n";
      return 2;
    }
    set_map[s.substr(0, eq)] = s.substr(eq + 1);
  }
  if (!restart.empty()) {
    try {
      ck = std::make_shared<lua::Checkpointing>(lua::Checkpointing::read(restart));
    } catch (const std::exception& e) {
      std::cerr << "demlab run: cannot restart: " << e.what() << "\n";
      return 2;
    }
    const lua::RunIdentity& id = ck->identity();
    auto refuse = [&](const std::string& what) {
      std::cerr << "demlab run: cannot restart from checkpoint '" << restart << "': " << what << "\n";
      return 2;
    };
    auto join = [](const std::map<std::string, std::string>& m) {
      std::string s;
      for (const auto& [k, v] : m) s += (s.empty() ? "" : " ") + k + "=" + v;
      return s.empty() ? std::string("none") : s;
    };
    if (id.program_version != kVersion || id.git_revision != kGitRevision)
      return refuse("it was written by demlab " + id.program_version + " (" + id.git_revision + "), this is " + kVersion +
                    " (" + kGitRevision + "); a restart continues bit for bit only on the program that began the run");
    if (protocol.empty()) protocol = id.protocol;
    if (vm.count("seed") && !vm["seed"].defaulted() && seed != id.seed)
      return refuse("it was written for --seed " + std::to_string(id.seed) + ", not " + std::to_string(seed));
    seed = id.seed;
    if (vm.count("material") && material != id.material)
      return refuse("it was written for --material '" + id.material + "', not '" + material + "'");
    material = id.material;
    if (!set_map.empty() && set_map != id.sets)
      return refuse("it was written for --set " + join(id.sets) + ", not " + join(set_map) +
                    " (give no --set to take the checkpoint's)");
    set_map = id.sets;
    if (unsafe_lua == id.sandboxed)
      return refuse(std::string("it was written ") + (id.sandboxed ? "in the sandbox" : "with --unsafe-lua") +
                    "; give the same setting");
    if (vtk.empty()) vtk = id.vtk_dir;
    if (out.empty()) out = id.out;
    if (checkpoint_every.empty()) checkpoint_every = id.checkpoint_every;
    if (checkpoint_file.empty()) checkpoint_file = id.checkpoint_path;
    {
      std::ifstream in(protocol);
      std::ostringstream os;
      os << in.rdbuf();
      if (!in || fnv1a(os.str()) != id.protocol_hash)
        return refuse("the protocol '" + protocol + "' is missing or changed since the checkpoint was written");
    }
    if (lua::library_hash(lua::library_dir()) != id.library_hash)
      return refuse("the protocol library (" + lua::library_dir() + "/demlab/*.lua) changed since the checkpoint was written");
    try {
      const std::string mpath = lua::material_path(material);
      if ((mpath.empty() ? 0 : lua::file_hash(mpath)) != id.material_hash)
        return refuse("the material file '" + mpath + "' changed since the checkpoint was written");
    } catch (const std::exception& e) {
      return refuse(e.what());
    }
  }
  if (protocol.empty()) {
    std::cerr << "demlab run: no protocol given\n\n" << opts << "\n";
    return 2;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(protocol, ec)) {
    std::cerr << "demlab run: protocol file '" << protocol << "' not found\n";
    return 2;
  }

  if (threads < 0) {
    std::cerr << "demlab run: --threads " << threads << ": expected >= 1, or 0 for automatic\n";
    return 2;
  }
  set_default_threads(threads > 0 ? threads : automatic_threads());

  lua::RunContext ctx;
  ctx.sandboxed = !unsafe_lua;
  ctx.seed = seed;
  ctx.material = material;
  ctx.vtk_dir = vtk;
  ctx.protocol_path = protocol;
  ctx.sets = set_map;
  const std::string stem = std::filesystem::path(protocol).stem().string();
  if (out.empty()) out = stem + ".h5";
  // Checkpointing (lua/checkpoint.hpp): on with --checkpoint-every or --checkpoint, and on a restart.
  if (ck || !checkpoint_every.empty() || !checkpoint_file.empty()) {
    int64_t every_steps = 0;
    double every_seconds = 0.0;
    try {
      if (!checkpoint_every.empty()) lua::parse_checkpoint_every(checkpoint_every, every_steps, every_seconds);
    } catch (const std::exception& e) {
      std::cerr << "demlab run: " << e.what() << "\n";
      return 2;
    }
    if (checkpoint_file.empty()) checkpoint_file = out + ".ckpt";
    lua::RunIdentity id;
    id.program_version = kVersion;
    id.git_revision = kGitRevision;
    id.protocol = protocol;
    id.protocol_hash = lua::file_hash(protocol);
    id.library_hash = lua::library_hash(lua::library_dir());
    id.material = material;
    try {
      const std::string mpath = lua::material_path(material);
      id.material_hash = mpath.empty() ? 0 : lua::file_hash(mpath);
    } catch (const std::exception&) {
      id.material_hash = 0;  // demlab.material reports it when the protocol asks
    }
    id.sets = set_map;
    id.seed = seed;
    id.sandboxed = !unsafe_lua;
    id.vtk_dir = vtk;
    id.out = out;
    id.checkpoint_every = checkpoint_every;
    id.checkpoint_path = checkpoint_file;
    if (ck) {
      ck->set_identity(id);
      ck->set_trigger(checkpoint_file, every_steps, every_seconds);
    } else {
      ck = std::make_shared<lua::Checkpointing>(checkpoint_file, every_steps, every_seconds, id);
    }
    ctx.checkpoint = ck;
  }
  // What a sandboxed protocol may read: its own folder, the protocol library,
  // the materials, the folder of a --material file the user named, the output folders.
  {
    namespace fs = std::filesystem;
    auto folder_of = [](const std::string& p) { return fs::absolute(p).parent_path().string(); };
    ctx.readable_dirs = {folder_of(protocol), lua::library_dir(), lua::materials_dir(), folder_of(out)};
    if (!material.empty() && fs::is_regular_file(material)) ctx.readable_dirs.push_back(folder_of(material));
    if (!vtk.empty()) ctx.readable_dirs.push_back(fs::absolute(vtk).string());
  }

  RunRecord& rec = ctx.record;
  {
    std::ifstream in(protocol);
    std::ostringstream os;
    os << in.rdbuf();
    rec.text["protocol_source"] = os.str();
  }
  rec.text["protocol"] = stem;
  stamp_provenance(rec);  // created = SOURCE_DATE_EPOCH when set (run_file.hpp: reproducibility)
  rec.text["status"] = "incomplete";
  rec.text["error"] = "";
  rec.text["test"] = "";
  rec.number["seed"] = static_cast<double>(seed);
  for (const auto& [k, v] : ctx.sets) rec.text["set." + k] = v;

  ProgressLine line(ctx);
  ctx.progress = [&line](double f, const std::string& label) { line.update(f, label); };
  std::unique_ptr<VtkSeriesWriter> vtk_writer;
  if (!vtk.empty()) {
    vtk_writer = std::make_unique<VtkSeriesWriter>(vtk, stem);
    ctx.vtk_writer = [&vtk_writer](const Snapshot& s) { vtk_writer->add(s); };
  }

  int code = 0;
  const auto t0 = Clock::now();
  // SIGINT or SIGTERM stops a protocol at its next Lua instruction count or
  // after the current 1000 steps (the run file is then written, marked
  // incomplete); a second one kills, if it comes at least half a second after
  // the first. Sooner, it is the same request delivered twice: `timeout` and
  // batch schedulers signal both the process and its process group, and a
  // run killed by that echo would end with no run file and no message.
  lua::interrupt_requested() = false;
  static std::atomic<int64_t> first_signal_ns{0};
  auto on_signal = [](int sig) {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
    const int64_t ns = static_cast<int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
    if (!lua::interrupt_requested().exchange(true)) {
      lua::interrupt_signal() = sig;
      first_signal_ns = ns;
      return;
    }
    if (ns - first_signal_ns >= 500000000) std::_Exit(128 + sig);
  };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // Installed until the run file is written and reported: the echo of the
  // first signal can arrive after the protocol has already stopped.
  struct DefaultSignalsOnReturn {
    ~DefaultSignalsOnReturn() {
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
    }
  } restore_signals;
  // A failure names the last checkpoint written, the state to go back to
  // (e.g. after a divergence, with a smaller time step or another material).
  auto with_checkpoint = [&ctx](const std::string& msg) {
    const std::string last = ctx.last_checkpoint();
    if (last.empty()) return msg;
    return msg + " [last good checkpoint: " + last + " at step " + std::to_string(ctx.checkpoint->last_written_step()) +
           "; continue with demlab run --restart " + last + "]";
  };
  std::string failure;
  try {
    lua::LuaState state(&ctx);
    state.run_file(protocol);
    if (ck) ck->check_finished();
    rec.text["status"] = "complete";
  } catch (const lua::LuaError& e) {
    line.finish();
    failure = e.what();
    rec.text["error"] = with_checkpoint(e.what());
    if (!ck || !ck->replaying()) {
      std::cerr << "demlab run: protocol failed: " << rec.text["error"] << "\n";
      if (!e.traceback().empty()) std::cerr << e.traceback() << "\n";
    }
    code = 1;
  } catch (const std::exception& e) {
    line.finish();
    failure = e.what();
    rec.text["error"] = with_checkpoint(e.what());
    if (!ck || !ck->replaying()) std::cerr << "demlab run: error: " << rec.text["error"] << "\n";
    code = 1;
  }
  // A restart that failed before it reached its checkpoint leaves the files as they were.
  if (ck && ck->replaying()) {
    std::cerr << "demlab run: cannot restart from checkpoint '" << restart << "': " << failure << "\n";
    return 2;
  }
  if (code == 0 && !ctx.divergence.empty()) {
    // The protocol caught the divergence (pcall) and went on: its numbers after it are not a result.
    line.finish();
    rec.text["status"] = "incomplete";
    rec.text["error"] = "the simulation diverged and the protocol went on: " + ctx.divergence;
    std::cerr << "demlab run: error: " << rec.text["error"] << "\n";
    code = 1;
  }
  if (lua::interrupt_requested()) code = 128 + lua::interrupt_signal();  // as a shell reports it
  if (code) {
    // Where to resume from (the error message names it too, with its step).
    const std::string cp = ctx.last_checkpoint();
    rec.text["last_checkpoint"] = cp.empty() ? "none" : cp;
    std::cerr << "demlab run: last good checkpoint: " << (cp.empty() ? "none (no checkpoint was written)" : cp) << "\n";
  }
  rec.text["sandbox"] = ctx.sandboxed ? "on" : "off (--unsafe-lua)";
  line.finish();
  // The clock is the one thing a pinned run (SOURCE_DATE_EPOCH) must not record.
  if (!reproducible_time())
    rec.number["meta.wall_time"] = std::chrono::duration<double>(Clock::now() - t0).count() +
                                   (ck && !restart.empty() ? ck->elapsed_at_checkpoint() : 0.0);
  rec.number["meta.steps_total"] = static_cast<double>(ctx.steps);
  try {
    write_run_file(out, rec);
  } catch (const std::exception& e) {
    std::cerr << "demlab run: cannot write the run file: " << e.what() << "\n";
    return code ? code : 1;
  }
  if (code) std::cerr << "demlab run: wrote " << out << " (marked incomplete)\n";
  else std::cerr << "demlab run: wrote " << out << "\n";
  if (ck && ck->written() > 0)
    std::cerr << "demlab run: " << ck->written() << " checkpoint(s) written; the last: " << ck->last_written() << " at step "
              << ck->last_written_step() << ", " << ck->last_size() << " bytes (" << ck->last_raw_size() << " before deflate) in " << ck->last_seconds() << " s"
              << (code ? "; continue with demlab run --restart " + ck->last_written() : std::string()) << "\n";
  return code;
}

}  // namespace demlab::cli
