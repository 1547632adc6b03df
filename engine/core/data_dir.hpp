#pragma once
// Where demlab's data lives: the protocol library (lua/demlab/*.lua), the
// shipped protocols (tests_lab/) and the materials with their relation tables
// (materials/). In order:
//   1. $DEMLAB_DATA_DIR, when set;
//   2. an installed program's <prefix>/share/demlab, found beside the running
//      executable (<prefix>/bin/demlab), when it holds lua/demlab/lab.lua;
//   3. the source tree the program was built from (a build tree's binary).
#include <string>

namespace demlab {

std::string data_dir();
// $DEMLAB_LUA_PATH, else data_dir()/lua: the folder holding demlab/*.lua.
std::string protocol_library_dir();
// $DEMLAB_MATERIALS, else data_dir()/materials.
std::string materials_dir();

}  // namespace demlab
