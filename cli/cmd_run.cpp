// demlab run PROTOCOL.lua: runs a lab protocol in the embedded Lua state and
// writes its run file. The file is written whatever happens once the
// protocol has started: status "complete" only when the script ran to its
// end, otherwise "incomplete" with the error message, so a failed run is
// never mistaken for a finished one.
#include <unistd.h>

#include <boost/program_options.hpp>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/io/run_file.hpp"
#include "engine/io/vtk.hpp"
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
  po::options_description opts("demlab run PROTOCOL.lua [options]\n\nRuns a lab protocol (Lua) and writes an HDF5 run file.\nOptions");
  std::vector<std::string> sets;
  std::string material, out, vtk, protocol;
  uint64_t seed = 1;
  bool unsafe_lua = false;
  opts.add_options()
      ("help,h", "show this help")
      ("material,m", po::value(&material), "material file (or a name from materials/); default: the embedded default material")
      ("set,s", po::value(&sets)->composing(), "protocol parameter name=value (repeatable); see the protocol's demlab.params")
      ("out,o", po::value(&out), "run file to write (default: <protocol name>.h5 in the current directory)")
      ("vtk", po::value(&vtk), "also write particle snapshots as VTK (.vtu + .pvd) into this directory")
      ("seed", po::value(&seed)->default_value(1), "random seed (specimen generation and anything else random)")
      ("unsafe-lua", po::bool_switch(&unsafe_lua),
       "lift the protocol sandbox: all Lua libraries (io, os, C modules) and file reads anywhere");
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
  if (protocol.empty()) {
    std::cerr << "demlab run: no protocol given\n\n" << opts << "\n";
    return 2;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(protocol, ec)) {
    std::cerr << "demlab run: protocol file '" << protocol << "' not found\n";
    return 2;
  }

  lua::RunContext ctx;
  ctx.sandboxed = !unsafe_lua;
  ctx.seed = seed;
  ctx.material = material;
  ctx.vtk_dir = vtk;
  ctx.protocol_path = protocol;
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "demlab run: --set " << s << ": expected name=value\n";
      return 2;
    }
    ctx.sets[s.substr(0, eq)] = s.substr(eq + 1);
  }
  const std::string stem = std::filesystem::path(protocol).stem().string();
  if (out.empty()) out = stem + ".h5";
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
  // incomplete); a second one kills.
  lua::interrupt_requested() = false;
  auto on_signal = [](int sig) {
    lua::interrupt_signal() = sig;
    if (lua::interrupt_requested().exchange(true)) std::_Exit(128 + sig);
  };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    lua::LuaState state(&ctx);
    state.run_file(protocol);
    rec.text["status"] = "complete";
  } catch (const lua::LuaError& e) {
    line.finish();
    rec.text["error"] = e.what();
    std::cerr << "demlab run: protocol failed: " << e.what() << "\n";
    if (!e.traceback().empty()) std::cerr << e.traceback() << "\n";
    code = 1;
  } catch (const std::exception& e) {
    line.finish();
    rec.text["error"] = e.what();
    std::cerr << "demlab run: error: " << e.what() << "\n";
    code = 1;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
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
    // Where to resume from. The checkpoint work (--checkpoint-every) sets
    // ctx.last_checkpoint to the last one written before the failure.
    const std::string cp = ctx.last_checkpoint.empty() ? "none" : ctx.last_checkpoint;
    rec.text["last_checkpoint"] = cp;
    std::cerr << "demlab run: last good checkpoint: "
              << (ctx.last_checkpoint.empty() ? "none (no checkpoint was written)" : cp) << "\n";
  }
  rec.text["sandbox"] = ctx.sandboxed ? "on" : "off (--unsafe-lua)";
  line.finish();
  // The clock is the one thing a pinned run (SOURCE_DATE_EPOCH) must not record.
  if (!reproducible_time()) rec.number["meta.wall_time"] = std::chrono::duration<double>(Clock::now() - t0).count();
  rec.number["meta.steps_total"] = static_cast<double>(ctx.steps);
  try {
    write_run_file(out, rec);
  } catch (const std::exception& e) {
    std::cerr << "demlab run: cannot write the run file: " << e.what() << "\n";
    return code ? code : 1;
  }
  if (code) std::cerr << "demlab run: wrote " << out << " (marked incomplete)\n";
  else std::cerr << "demlab run: wrote " << out << "\n";
  return code;
}

}  // namespace demlab::cli
