// Where the program reads its protocols and materials: the environment
// overrides in their documented order, and a build tree's binary (this test)
// reads the source tree it was built from.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "engine/core/data_dir.hpp"

namespace demlab {
namespace {

struct EnvGuard {
  explicit EnvGuard(const char* name) : name_(name) {
    if (const char* v = std::getenv(name)) saved_ = v, had_ = true;
  }
  ~EnvGuard() { had_ ? setenv(name_, saved_.c_str(), 1) : unsetenv(name_); }
  const char* name_;
  std::string saved_;
  bool had_ = false;
};

TEST(DataDir, OverridesComeFirstThenTheSourceTree) {
  EnvGuard d("DEMLAB_DATA_DIR"), l("DEMLAB_LUA_PATH"), m("DEMLAB_MATERIALS");
  unsetenv("DEMLAB_DATA_DIR");
  unsetenv("DEMLAB_LUA_PATH");
  unsetenv("DEMLAB_MATERIALS");
  EXPECT_TRUE(std::filesystem::equivalent(data_dir(), DEMLAB_SOURCE_DIR));  // no share/demlab beside tests/
  EXPECT_EQ(materials_dir(), data_dir() + "/materials");
  EXPECT_EQ(protocol_library_dir(), data_dir() + "/lua");
  setenv("DEMLAB_DATA_DIR", "/opt/x", 1);
  EXPECT_EQ(data_dir(), "/opt/x");
  EXPECT_EQ(materials_dir(), "/opt/x/materials");
  setenv("DEMLAB_MATERIALS", "/m", 1);
  setenv("DEMLAB_LUA_PATH", "/l", 1);
  EXPECT_EQ(materials_dir(), "/m");
  EXPECT_EQ(protocol_library_dir(), "/l");
}

}  // namespace
}  // namespace demlab
