// demlab bench --vs prepare|run|copy: the demlab side of the side-by-side
// benchmark (bench/vs/): its options, then one call into bench/vs/problems.
#include <iostream>
#include <nlohmann/json.hpp>

#include "bench/timing.hpp"
#include "bench/vs/problems.hpp"
#include "bench/vs/specimen_file.hpp"
#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "engine/core/error.hpp"
#include "engine/core/thread_pool.hpp"

namespace demlab::cli {
namespace {

void prepare(const std::string& problem, int particles, uint64_t seed, const std::string& out) {
  if (problem != "packing" && problem != "block")
    input_error("bench --vs prepare: unknown --problem '", problem, "' (known: packing, block)");
  const int n = particles > 0 ? particles : (problem == "packing" ? 20000 : 10000);
  if (n < 50) input_error("bench --vs prepare: --particles ", n, ": expected at least 50");
  const auto t0 = bench::Clock::now();
  const bench::VsSpecimen s = problem == "packing" ? bench::prepare_packing(n, seed) : bench::prepare_block(n, seed);
  bench::write_vs_specimen(out, s);
  nlohmann::ordered_json j;
  j["prepared"] = s.problem;
  j["file"] = out;
  j["particles"] = s.x.size();
  j["bonds"] = s.bonds.size();
  for (const auto& [k, v] : s.params) j["param"][k] = v;
  for (const auto& [k, v] : s.info) j["info"][k] = v;
  j["seconds"] = bench::seconds_since(t0);
  std::cout << j.dump() << std::endl;
}

void run(const std::string& input, int64_t steps, int threads) {
  set_default_threads(threads);
  const bench::VsSpecimen s = bench::read_vs_specimen(input);
  const int64_t n_steps = steps > 0 ? steps : static_cast<int64_t>(s.param("steps"));
  if (n_steps < 1) input_error("bench --vs run: --steps ", n_steps, ": expected at least 1");
  const auto j = s.problem == "packing" ? bench::run_packing(s, n_steps, threads) : bench::run_block(s, n_steps, threads);
  std::cout << j.dump() << std::endl;
}

}  // namespace

int cmd_bench_vs(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string action, problem, input, out;
  int particles = -1, threads = 1;
  int64_t steps = -1;
  uint64_t seed = 1;
  CommandLine cl("bench --vs",
                 "demlab bench --vs prepare|run|copy [options]\n"
                 "  prepare: build and settle a problem, write its specimen file (--problem, --out)\n"
                 "  run:     time the problem of a specimen file in demlab, one JSON line (--input)\n"
                 "  copy:    read a specimen file and write it again (--input, --out)\n"
                 "bench/vs/run.py runs the whole comparison; see bench/vs/README.md");
  cl.add()("problem", po::value(&problem), "prepare: packing (issue 7 a) or block (issue 7 b)")(
      "particles", po::value(&particles)->default_value(-1), "prepare: particles (-1: 20000 packing, 10000 block)");
  cl.seed(&seed, "prepare: specimen seed");
  cl.add()("out", po::value(&out), "prepare, copy: the specimen file to write")(
      "input", po::value(&input), "run, copy: the specimen file to read")(
      "steps", po::value(&steps)->default_value(-1), "run: timed steps (-1: the file's 'param steps')");
  cl.threads(&threads, 1, "run: engine threads (results are the same for any count)");
  cl.positional("action", &action);
  if (!cl.parse(argc, argv)) return kExitOk;
  auto need = [&](const std::string& v, const char* opt) {
    if (v.empty()) input_error("bench --vs ", action, ": ", opt, " is required");
  };
  if (action == "prepare") {
    need(problem, "--problem");
    need(out, "--out");
    prepare(problem, particles, seed, out);
  } else if (action == "copy") {
    need(input, "--input");
    need(out, "--out");
    bench::write_vs_specimen(out, bench::read_vs_specimen(input));
  } else if (action == "run") {
    need(input, "--input");
    run(input, steps, threads);
  } else {
    input_error("bench --vs: ", action.empty() ? "no action given" : "unknown action '" + action + "'",
                " (known: prepare, run, copy; see demlab bench --vs --help)");
  }
  return kExitOk;
}

}  // namespace demlab::cli
