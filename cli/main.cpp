// The demlab command: dispatches to the sub-commands in cli/cmd_*.cpp and
// turns every error they throw into a message on stderr and the exit status
// of cli/exit_codes.hpp, here and nowhere else.
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/man_page.hpp"
#include "engine/core/data_dir.hpp"
#include "engine/core/error.hpp"
#include "engine/core/version.hpp"
#include "engine/io/run_file.hpp"
#include "engine/laws/registry.hpp"
#include "materials/laws/builtin_laws.hpp"
#include "materials/laws/cimne_bonded_lanes.hpp"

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
    {"estimate", &demlab::cli::cmd_estimate, "micro parameters for E and nu (sigma_c, sigma_t) at once, from the fitted relations"},
    {"sweep", &demlab::cli::cmd_sweep, "Monte Carlo / stratified / Latin-hypercube studies (local jobs or MPI)"},
    {"regress", &demlab::cli::cmd_regress, "run a regression suite against its baselines (tests_lab/nightly), or update them"},
    {"bench", &demlab::cli::cmd_bench, "engine throughput benchmarks, one JSON line per case"},
    {"laws", &demlab::cli::cmd_laws, "the contact laws and their parameters (units, bounds, radius scaling, groups)"},
    {"export", &demlab::cli::cmd_export, "a run file's series and attributes as CSV (series.csv, meta.csv)"},
};

// Text broken at spaces into lines of at most `width` characters, the
// continuation lines indented by `indent` (the first line's indent is the caller's).
void print_wrapped(std::ostream& os, const std::string& text, size_t indent, size_t width) {
  size_t col = indent, start = 0;
  while (start < text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const size_t len = end - start;
    if (col > indent && col + 1 + len > width) {
      os << "\n" << std::string(indent, ' ');
      col = indent;
    } else if (col > indent) {
      os << ' ';
      ++col;
    }
    os << text.substr(start, len);
    col += len;
    start = end + 1;
  }
  os << "\n";
}

// The top-level help, in the headings of every command's --help (cli/command_line.hpp).
void usage(std::ostream& os) {
  os << "demlab " << demlab::kVersion << " (" << demlab::kGitRevision << ") — a virtual DEM laboratory\n\n"
     << "Usage: demlab <command> [options]   (demlab <command> --help for its options)\n"
     << "       demlab --help | --version | --man\n";
  demlab::cli::section(os, "Commands");
  for (const Command& c : kCommands) os << "  " << c.name << std::string(10 - std::strlen(c.name), ' ') << c.help << "\n";
  demlab::cli::section(os, "Options");
  os << "  -h [ --help ]  show this help\n"
     << "  --version      the program's version and the data folder it reads protocols and materials from\n"
     << "  --man          the manual page (roff), made of these help texts\n";
  demlab::cli::section(os, "Exit status (every command; docs/exit-codes.md)");
  for (const auto& row : demlab::cli::kExitCodeTable) {
    os << "  " << row.code << std::string(8 - std::strlen(row.code), ' ');
    print_wrapped(os, row.meaning, 10, 100);
  }
}

// Each command's --help, captured from std::cout, into the manual page.
void write_man(std::ostream& os) {
  std::vector<demlab::cli::ManSection> sections;
  for (const Command& c : kCommands) {
    std::ostringstream help;
    std::streambuf* saved = std::cout.rdbuf(help.rdbuf());
    char name[32], flag[] = "--help";
    std::snprintf(name, sizeof name, "%s", c.name);
    char* args[] = {name, flag, nullptr};
    try {
      c.run(2, args);
    } catch (...) {
      std::cout.rdbuf(saved);
      throw;
    }
    std::cout.rdbuf(saved);
    sections.push_back({c.name, c.help, help.str()});
  }
  std::ostringstream overview;
  usage(overview);
  demlab::cli::write_man_page(os, demlab::kVersion, overview.str(), sections);
}

// The one place a command's error becomes a message and an exit status.
int run_command(const Command& c, int argc, char** argv) {
  try {
    return c.run(argc, argv);
  } catch (const std::exception& e) {
    return demlab::cli::report_failure(c.name, e);
  }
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
      return demlab::cli::kExitBadInput;
    }
  }
  if (const char* simd = std::getenv("DEMLAB_SIMD"); simd && *simd) {
    const std::string v = simd;
    if (v != "auto" && v != "off") {
      std::cerr << "demlab: error: DEMLAB_SIMD='" << v << "': expected auto or off\n";
      return demlab::cli::kExitBadInput;
    }
    demlab::set_bonded_lanes_enabled(v == "auto");
  }
  if (argc < 2) {
    usage(std::cerr);
    return demlab::cli::kExitBadInput;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--man") {
    write_man(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "demlab " << demlab::kVersion << " (" << demlab::kGitRevision << ")\n"
              << "data: " << demlab::data_dir() << " (protocol library, tests_lab protocols, materials)\n";
    return 0;
  }
  for (const Command& c : kCommands)
    if (name == c.name) return run_command(c, argc - 1, argv + 1);
  std::cerr << "demlab: unknown command '" << name << "'\n\n";
  usage(std::cerr);
  return demlab::cli::kExitBadInput;
}
