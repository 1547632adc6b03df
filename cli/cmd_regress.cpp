// demlab regress SUITE_DIR [--update -m WHY] [--out DIR] [--junit FILE]: runs
// a regression suite (study/regress.hpp), prints each case's table, writes
// the report and the JUnit file, and exits 1 when anything is outside its
// tolerance or could not be compared.
#include <algorithm>
#include <iostream>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "engine/core/error.hpp"
#include "study/regress.hpp"

namespace demlab::cli {

int cmd_regress(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string suite_path;
  RegressOptions o;
  bool list = false;
  o.jobs = CommandLine::local_cores();
  CommandLine cl("regress",
                 "demlab regress SUITE_DIR [options]\n\n"
                 "Runs every case of a regression suite (SUITE_DIR/suite.json; tests_lab/nightly is the nightly one),\n"
                 "compares its macro properties and curves with SUITE_DIR/baselines/<case>.json within the suite's\n"
                 "tolerances, prints a table per case, writes OUT/index.md (with figures of the cases that moved) and\n"
                 "exits 1 when anything is outside tolerance, a run failed, or a baseline is missing or unreadable.");
  cl.add()("out,o", po::value(&o.out_dir), "report folder, with runs/ and logs/ (default: <suite name>_regress)")(
      "junit", po::value(&o.junit_path), "also write a JUnit XML file (one testcase per case) for CI dashboards");
  cl.jobs(&o.jobs, "runs at once (default: the local cores)");
  cl.add()("quick", po::bool_switch(&o.quick), "only the cases marked \"quick\" (what ctest runs)")(
      "case", po::value(&o.only)->composing(), "only this case (repeatable)")(
      "update", po::bool_switch(&o.update), "rewrite the baselines from this run (after a deliberate change)")(
      "message,m", po::value(&o.message), "with --update: why the baselines change (stored in each baseline)")(
      "by", po::value(&o.by), "with --update: who accepts them (default: $DEMLAB_USER, else $USER)")(
      "list", po::bool_switch(&list), "list the suite's cases and exit")(
      "quiet,q", po::bool_switch(&o.quiet), "no progress lines");
  cl.positional("suite", &suite_path);
  if (!cl.parse(argc, argv)) return kExitOk;
  if (suite_path.empty()) input_error("no suite given (usage: demlab regress SUITE_DIR [--update -m WHY] [--out DIR] [--junit FILE])");
  if (!o.update && (cl.given("message") || cl.given("by"))) input_error("--message and --by go with --update");
  check_writable_dir(o.out_dir, "--out");
  const Suite suite = read_suite(suite_path);
  if (list) {
    for (const RegressCase& c : suite.cases)
      std::cout << c.name << (c.quick ? "  [quick]" : "") << "  " << c.description << "\n";
    return 0;
  }
  // Not an error (the suite still says what to run), but a renamed case leaves its old baseline behind.
  for (const std::string& f : suite.orphan_baselines)
    std::cerr << "demlab regress: warning: baseline '" << f << "' belongs to no case of the suite\n";
  const RegressSummary summary = run_regress(suite, o);
  for (const CaseOutcome& c : summary.cases) std::cout << "\n" << format_case_table(c);
  const auto files = write_regress_report(suite, summary, o);
  std::cout << "\nregress '" << suite.name << "': " << summary.cases.size() << " cases, " << summary.passed
            << " passed, " << summary.failed << " failed, " << summary.errors << " errors in "
            << static_cast<int>(summary.seconds + 0.5) << " s" << (o.update ? " (baselines updated)" : "")
            << "\nreport: " << files.front() << "\n";
  if (!o.junit_path.empty()) std::cout << "junit: " << o.junit_path << "\n";
  if (summary.exit_code() != 0)
    throw RunFailed(std::to_string(summary.failed) + " case(s) outside tolerance, " + std::to_string(summary.errors) +
                    " could not be compared (see " + files.front() + ")");
  return kExitOk;
}

}  // namespace demlab::cli
