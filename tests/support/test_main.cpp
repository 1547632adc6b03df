// gtest's main, after registering the built-in contact laws (the engine's
// registry starts empty; cli/main.cpp does the same for the demlab command).
#include <gtest/gtest.h>

#include "materials/laws/builtin_laws.hpp"

int main(int argc, char** argv) {
  demlab::register_builtin_laws(demlab::law_registry());
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
