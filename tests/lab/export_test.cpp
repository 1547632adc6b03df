// demlab export RUN.h5 --csv DIR: series.csv headed "name [unit]" with every
// value read back to the same double, meta.csv with key,value,unit for every
// root attribute; a damaged file or a missing --csv is exit 2 and writes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Export : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demlab_export_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::pair<int, std::string> demlab(const std::string& args) const {
    return test::shell(std::string(DEMLAB_BINARY) + " export " + args);
  }
  fs::path dir_;
};

TEST_F(Export, SeriesAndMetaAsCsvWithUnits) {
  RunRecord r;
  r.text["status"] = "complete";
  r.text["law"] = "cimne_bonded";
  r.number["dim"] = 2;
  r.set_param("knc", 1.6e11, "N/m^2");
  r.set_meta("dt", 5.5082440756115439e-08, "s");
  r.set_text("note", "a, \"quoted\"\nnote");
  const double third = 1.0 / 3.0;
  r.add_row({{"time", 0.0}, {"stress_axial", -third * 1e6}, {"extra", 2.0}});
  r.add_row({{"time", 1e-6}, {"stress_axial", -2e6}});  // extra not sampled: NaN
  const fs::path run = dir_ / "run.h5";
  write_run_file(run.string(), r);

  const auto [code, out] = demlab(run.string() + " --csv " + (dir_ / "csv").string());
  ASSERT_EQ(code, 0) << out;
  const auto rows = test::csv_rows(slurp(dir_ / "csv" / "series.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"time [s]", "stress_axial [Pa]", "extra"}));
  EXPECT_EQ(std::strtod(rows[1][1].c_str(), nullptr), -third * 1e6);  // 17 digits: the same double
  EXPECT_EQ(rows[2][2], "NaN");

  const std::string meta = slurp(dir_ / "csv" / "meta.csv");
  EXPECT_EQ(meta.rfind("key,value,unit\n", 0), 0u) << meta;
  EXPECT_NE(meta.find("\ndim,2,1\n"), std::string::npos) << meta;
  EXPECT_NE(meta.find("\nparam.knc,160000000000,N/m^2\n"), std::string::npos) << meta;
  EXPECT_NE(meta.find("\nmeta.dt,5.5082440756115439e-08,s\n"), std::string::npos) << meta;
  EXPECT_NE(meta.find("\nlaw,cimne_bonded,\n"), std::string::npos) << meta;
  EXPECT_NE(meta.find("\ntext.note,\"a, \"\"quoted\"\"\nnote\",\n"), std::string::npos) << meta;
}

TEST_F(Export, DamagedFileOrMissingCsvIsExit2AndWritesNothing) {
  RunRecord r;
  r.text["status"] = "complete";
  r.add_row({{"time", 0.0}});
  const fs::path run = dir_ / "run.h5";
  write_run_file(run.string(), r);
  fs::resize_file(run, fs::file_size(run) / 2);
  auto [code, out] = demlab(run.string() + " --csv " + (dir_ / "csv").string());
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("damaged run file '" + run.string() + "'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "csv"));
  std::tie(code, out) = demlab(run.string());
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("--csv DIR is required"), std::string::npos) << out;
}

}  // namespace
}  // namespace demlab
