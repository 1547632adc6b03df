// demlab demo: the main job on embedded defaults — calibrating the default
// material (a granite) on the default small 2D specimen, end to end, ending
// with the path of the report. Accepts the options of `demlab calibrate`.
// Exits 0 once the report is written, also when a target was missed (the
// report and the last lines say which, and by how much).
#include "cli/commands.hpp"

namespace demlab::cli {

int cmd_demo(int argc, char** argv) {
  return calibrate_main(
      argc, argv,
      {"demo",
       "demlab demo [options]\n\n"
       "The main job on embedded defaults: calibrates the default material (a granite) on the default\n"
       "small 2D specimen and ends with the path of the report. Takes the options of demlab calibrate;\n"
       "exits 0 once the report is written, also when a target was missed (the report says which).",
       "default", false});
}

}  // namespace demlab::cli
