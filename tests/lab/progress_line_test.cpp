// The progress line of `demlab run` is erased before the protocol prints, so
// a protocol's line never lands on top of the bar. The line is only drawn on
// a terminal: script(1) gives the run one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

TEST(ProgressLine, IsClearedBeforeTheProtocolPrints) {
  if (test::shell("command -v script").first != 0) GTEST_SKIP() << "script(1) not installed";
  const fs::path dir = fs::temp_directory_path() / ("demlab_progress_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path lua = dir / "p.lua";
  std::ofstream(lua) << "demlab.progress(0.25, \"phase one\")\nprint(\"after the bar\")\n";
  const std::string cmd = std::string(DEMLAB_BINARY) + " run " + lua.string() + " --out " + (dir / "p.h5").string();
  const auto [code, out] = test::shell("script -qec '" + cmd + "' /dev/null");
  ASSERT_EQ(code, 0) << out;
  const auto bar = out.find("phase one");
  ASSERT_NE(bar, std::string::npos) << out;
  const auto text = out.find("after the bar", bar);
  ASSERT_NE(text, std::string::npos) << out;
  // Between the bar and the text: a carriage return, blanks over the bar, a carriage return.
  const std::string between = out.substr(bar, text - bar);
  const auto first = between.find('\r');
  ASSERT_NE(first, std::string::npos) << between;
  const auto last = between.rfind('\r');
  ASSERT_GT(last, first) << between;
  EXPECT_EQ(between.find_first_not_of(' ', first + 1), last) << between;
  EXPECT_GE(last - first - 1, std::string("phase one").size());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
