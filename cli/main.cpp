// The demlab command: dispatches to the sub-commands in cli/cmd_*.cpp and
// turns every error into a message on stderr and a non-zero exit.
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/core/version.hpp"
#include "engine/io/run_file.hpp"
#include "engine/laws/registry.hpp"
#include "materials/laws/builtin_laws.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* help;
};

const Command kCommands[] = {
    {"demo", &demlab::cli::cmd_demo, "the main job: calibrate the embedded default material on the default 2D specimen"},
    {"run", &demlab::cli::cmd_run, "run a lab protocol (Lua) and write an HDF5 run file"},
    {"report", &demlab::cli::cmd_report, "extract macro properties from run files and draw a report"},
    {"calibrate", &demlab::cli::cmd_calibrate, "micro parameters for a material's macro targets (E, nu, sigma_c, sigma_t)"},
    {"sweep", &demlab::cli::cmd_sweep, "Monte Carlo / stratified / Latin-hypercube studies (local jobs or MPI)"},
    {"regress", &demlab::cli::cmd_regress, "run a regression suite against its baselines (tests_lab/nightly), or update them"},
    {"bench", &demlab::cli::cmd_bench, "engine throughput benchmarks, one JSON line per case"},
    {"laws", &demlab::cli::cmd_laws, "the contact laws and their parameters (units, bounds, radius scaling, groups)"},
};

void usage(std::ostream& os) {
  os << "demlab " << demlab::kVersion << " (" << demlab::kGitRevision << ") — a virtual DEM laboratory\n\n"
     << "usage: demlab <command> [options]   (demlab <command> --help for its options)\n\ncommands:\n";
  for (const Command& c : kCommands) os << "  " << c.name << std::string(10 - std::strlen(c.name), ' ') << c.help << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  demlab::skip_hdf5_exit_cleanup();  // before any HDF5 use
  demlab::register_builtin_laws(demlab::law_registry());
  if (const char* plugins = std::getenv("DEMLAB_LAW_PLUGINS")) {
    try {
      demlab::load_law_plugins(plugins);
    } catch (const demlab::InputError& e) {
      std::cerr << "demlab: error: DEMLAB_LAW_PLUGINS: " << e.what() << "\n";
      return 2;
    }
  }
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "demlab " << demlab::kVersion << " (" << demlab::kGitRevision << ")\n";
    return 0;
  }
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const demlab::InputError& e) {
      std::cerr << "demlab " << name << ": error: " << e.what() << "\n";
      return 2;
    } catch (const demlab::SimulationError& e) {
      std::cerr << "demlab " << name << ": simulation failed: " << e.what() << "\n";
      return 3;
    } catch (const std::exception& e) {
      std::cerr << "demlab " << name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "demlab: unknown command '" << name << "'\n\n";
  usage(std::cerr);
  return 2;
}
