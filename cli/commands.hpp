#pragma once
// The demlab sub-commands. Each lives in its own cli/cmd_*.cpp and takes the
// arguments after the sub-command name (argv[0] is the sub-command). It
// returns the process exit code; InputError and SimulationError thrown out of
// it are reported by main with a non-zero exit.
#include <string>

namespace demlab::cli {

int cmd_run(int argc, char** argv);
int cmd_report(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_demo(int argc, char** argv);
int cmd_sweep(int argc, char** argv);
int cmd_calibrate(int argc, char** argv);
int cmd_regress(int argc, char** argv);
int cmd_laws(int argc, char** argv);
// calibrate with a default material name, shared by demo.
// missed_exit: the exit status when a target is missed (calibrate: 4; the
// demo: 0, its job being the report, which says what was missed).
int calibrate_main(int argc, char** argv, const std::string& default_material_name, int missed_exit);

}  // namespace demlab::cli
