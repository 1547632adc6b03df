// demlab bench: engine throughput, one JSON line per run of each case and,
// with --repeat K > 1, one more line per case with the median over the K runs
// and the spread (max − min)/median, a measure of the machine's noise.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/cases.hpp"
#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "engine/core/error.hpp"
#include "engine/core/thread_pool.hpp"
#include "materials/laws/cimne_bonded_lanes.hpp"


namespace demlab::cli {
namespace {

nlohmann::ordered_json to_json(const bench::CaseResult& r) {
  nlohmann::ordered_json j;
  j["case"] = r.name;
  j["dim"] = r.dim;
  j["threads"] = r.threads;
  j["simd"] = bonded_lanes_enabled() ? "avx2" : "off";  // $DEMLAB_SIMD
  j["particles"] = r.particles;
  j["contacts"] = r.contacts;
  j["mean_contacts"] = std::round(r.mean_contacts);
  j["bonds"] = r.bonds;
  j["steps"] = r.steps;
  j["rebuilds"] = r.rebuilds;
  j["setup_seconds"] = std::round(r.setup_seconds * 1e3) / 1e3;
  j["wall_seconds"] = std::round(r.wall_seconds * 1e4) / 1e4;
  j["particle_steps_per_s"] = std::round(r.particle_steps_per_s);
  j["bytes_per_particle"] = std::round(r.bytes_per_particle);
  return j;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// "all", or the one case of that name; InputError listing the known ones.
std::vector<const bench::CaseInfo*> select_cases(const std::string& name) {
  std::vector<const bench::CaseInfo*> run;
  if (name == "all") {
    for (const auto& c : bench::cases()) run.push_back(&c);
  } else if (const bench::CaseInfo* c = bench::find_case(name)) {
    run.push_back(c);
  } else {
    std::string known;
    for (const auto& k : bench::cases()) known += (known.empty() ? "" : ", ") + std::string(k.name);
    input_error("unknown bench case '", name, "' (known: ", known, ")");
  }
  return run;
}

// One JSON line per run and, with repeat > 1, the median line with the spread.
void run_case(const bench::CaseInfo& c, const bench::CaseOptions& opt, int repeat) {
  std::vector<double> rates, secs;
  nlohmann::ordered_json last;
  for (int k = 0; k < repeat; ++k) {
    bench::CaseOptions o = opt;
    if (k + 1 < repeat) o.dump.clear();  // the state of the last run only
    const bench::CaseResult r = c.run(o);
    last = to_json(r);
    if (repeat > 1) last["run"] = k + 1;
    std::cout << last.dump() << std::endl;
    rates.push_back(r.particle_steps_per_s);
    secs.push_back(r.wall_seconds);
  }
  if (repeat < 2) return;
  nlohmann::ordered_json m = last;
  m.erase("run");
  m["median_of"] = repeat;
  const double med = median(rates);
  m["wall_seconds"] = std::round(median(secs) * 1e4) / 1e4;
  m["particle_steps_per_s"] = std::round(med);
  m["spread"] = std::round((*std::max_element(rates.begin(), rates.end()) -
                            *std::min_element(rates.begin(), rates.end())) / med * 1e3) / 1e3;
  std::cout << m.dump() << std::endl;
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--vs") return cmd_bench_vs(argc - 1, argv + 1);  // bench/vs/
  namespace po = boost::program_options;
  std::string case_name = "all";
  bench::CaseOptions opt;
  int repeat = 1;
  CommandLine cl("bench",
                 "demlab bench [options]\n\n"
                 "Engine throughput benchmarks, one JSON line per case (demlab bench --vs --help: the\n"
                 "side-by-side comparison of bench/vs/).");
  cl.add()("case", po::value(&case_name)->default_value("all"), "a case name, or 'all'")
      ("steps", po::value(&opt.steps)->default_value(-1), "timed steps per run (-1: the case's default)")
      ("particles", po::value(&opt.particles)->default_value(20000), "particles per specimen")
      ("repeat", po::value(&repeat)->default_value(1), "runs per case; > 1 adds a median line");
  cl.threads(&opt.threads, 1, "engine threads (results are the same for any count)");
  cl.seed(&opt.seed, "specimen seed");
  cl.add()("dump", po::value(&opt.dump), "write the final state of the last run to this file (for checking physics)");
  if (!cl.parse(argc, argv)) {
    section(std::cout, "Cases");
    for (const auto& c : bench::cases())
      std::cout << "  " << c.name << " (default " << c.default_steps << " steps): " << c.help << "\n";
    return kExitOk;
  }
  if (opt.particles < 2) input_error("--particles ", opt.particles, ": expected at least 2");
  if (repeat < 1) input_error("--repeat ", repeat, ": expected at least 1");
  set_default_threads(opt.threads);
  for (const bench::CaseInfo* c : select_cases(case_name)) run_case(*c, opt, repeat);
  return kExitOk;
}

}  // namespace demlab::cli
