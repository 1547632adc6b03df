// gtest's main, after registering the built-in contact laws (the engine's
// registry starts empty; cli/main.cpp does the same for the demlab command)
// and turning off libhdf5's clean-up at exit (engine/io/run_file.hpp).
#include <gtest/gtest.h>

#include "engine/io/run_file.hpp"
#include "materials/laws/builtin_laws.hpp"

int main(int argc, char** argv) {
  demlab::skip_hdf5_exit_cleanup();  // as cli/main.cpp: the tests of damaged run files leave libhdf5 unable to tidy up
  demlab::register_builtin_laws(demlab::law_registry());
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
