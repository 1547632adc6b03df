#pragma once
// The demlab sub-commands. Each lives in its own cli/cmd_*.cpp and takes the
// arguments after the sub-command name (argv[0] is the sub-command). It
// returns kExitOk and reports every failure by throwing (cli/exit_codes.hpp):
// main maps the error to the documented exit status.
#include <string>

namespace demlab::cli {

int cmd_run(int argc, char** argv);
int cmd_report(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_bench_vs(int argc, char** argv);  // demlab bench --vs (bench/vs/)
int cmd_demo(int argc, char** argv);
int cmd_sweep(int argc, char** argv);
int cmd_calibrate(int argc, char** argv);
int cmd_estimate(int argc, char** argv);
int cmd_regress(int argc, char** argv);
int cmd_laws(int argc, char** argv);
int cmd_export(int argc, char** argv);
// calibrate and demo: one command with two faces.
struct CalibrateCommand {
  const char* name;              // for messages and --help
  std::string usage;             // the first lines of --help
  std::string default_material;  // when no MATERIAL is given
  // A missed target is exit 4 (TargetMissed) for calibrate; the demo's job is
  // the report, which says what was missed, so it exits 0.
  bool missed_is_failure;
};
int calibrate_main(int argc, char** argv, const CalibrateCommand& command);

}  // namespace demlab::cli
