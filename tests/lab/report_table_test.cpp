// `demlab report RESULTS.csv`: a sweep's table stands for its runs in the seed
// report. The shipped 2D atlas draws its report with no run file, and every
// option or input the table path cannot honour is refused with exit 2 before
// any work, the file, line or option named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using test::shell;

const std::string kAtlas = std::string(DEMLAB_SOURCE_DIR) + "/materials/relations_2d.csv";

std::string report(const std::string& args) { return std::string(DEMLAB_BINARY) + " report " + args + " 2>&1"; }

TEST(ReportTable, TheShippedAtlasDrawsItsSeedReportFromItsTable) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_report_table_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto [code, out] = shell(report(kAtlas + " --out " + dir.string()));
  ASSERT_EQ(code, 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("seed report of 1082 run(s)"));
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  // Counted from the table itself: 600 compression rows, 482 tension rows with tension.ok = 1.
  EXPECT_EQ(j["compression_runs"].get<int>(), 600);
  EXPECT_EQ(j["tension_runs"].get<int>(), 482);
  EXPECT_EQ(j["pairs"].get<int>(), 482);
  EXPECT_THAT(j["notes"][1].get<std::string>(), ::testing::HasSubstr("tension: 482 run(s) read, 118 row(s) without"));
  fs::remove_all(dir);
}

TEST(ReportTable, WhatATableCannotServeIsRefusedBeforeAnyWork) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_report_table_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream atlas(kAtlas);
  std::string head, row;
  std::getline(atlas, head), std::getline(atlas, row);
  std::ofstream(dir / "cut.csv") << head << "\n" << row << "\n" << row.substr(0, row.size() / 2) << "\n";
  const std::pair<std::string, std::string> cases[] = {
      {"run.h5 --dim 3", "--dim, --law and --radius describe a results table's runs"},
      {kAtlas + " --kind material", "--kind material: a results table"},
      {kAtlas + " --dim 4", "--dim = 4, expected 2 or 3"},
      {kAtlas + " " + kAtlas + " --dim 2 --dim 2 --dim 3", "--dim given 3 times for 2 results table(s)"},
      {kAtlas + " --law hertz", "unknown contact law 'hertz'"},
      {kAtlas + " --radius -1", "--radius = -1 m, expected > 0"},
      {(dir / "missing.csv").string(), "missing.csv': cannot be read"},
      {(dir / "cut.csv").string(), "cut.csv' line 3:"},
  };
  for (const auto& [args, message] : cases) {
    const fs::path out = dir / "out";
    const auto [code, text] = shell(report(args + " --out " + out.string()));
    EXPECT_EQ(code, 2) << args << "\n" << text;
    EXPECT_THAT(text, ::testing::HasSubstr(message)) << args;
    EXPECT_FALSE(fs::exists(out / "index.md")) << args;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
