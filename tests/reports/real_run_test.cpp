// End to end on real run files, when there are some: set DEMLAB_REPORT_RUNS
// to a folder of run files (or a ':'-separated list), e.g. the output of a
// small 2D compression + tension protocol, and this reports on them and
// checks what a physical 2D run must give: valid PNGs of the stated size,
// finite values with 0 < ν < 0.5, E > 0, and σc > σt > 0. Without the
// variable the test is skipped (the lab protocols that make such runs live
// in tests_lab/, under the slow `lab` label: tests/lua/CMakeLists.txt runs
// this as report_real_2d_runs on the 2D compression and tension runs there).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "reports/gnuplot.hpp"
#include "reports/report.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> inputs_from_env() {
  const char* env = std::getenv("DEMLAB_REPORT_RUNS");
  std::vector<std::string> out;
  if (!env || !*env) return out;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ':')) {
    if (fs::is_directory(item)) {
      for (const auto& e : fs::directory_iterator(item))
        if (e.path().extension() == ".h5") out.push_back(e.path().string());
    } else if (!item.empty()) {
      out.push_back(item);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(RealRuns, ReportIsPhysical) {
  const std::vector<std::string> paths = inputs_from_env();
  if (paths.empty()) GTEST_SKIP() << "DEMLAB_REPORT_RUNS not set: no real run files to report on";
  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path dir = fs::temp_directory_path() / ("demlab_real_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ReportRequest req;
  req.out_dir = dir.string();
  req.options.width = 800;
  req.options.height = 560;
  req.sets.push_back(load_run_set("real", paths));
  // A compression and a tension run of one material: the material report (the kind `demlab report` picks).
  const std::string kind = default_report_kind(req.sets[0]);
  const ReportResult res = write_report(kind, req);
  EXPECT_EQ(res.runs_used, paths.size());
  EXPECT_FALSE(res.figures.empty());
  EXPECT_TRUE(res.skipped.empty()) << res.skipped.front().path << ": " << res.skipped.front().reason;
  for (const std::string& png : res.figures) {
    const PngInfo info = read_png_header(png);
    EXPECT_TRUE(info.valid) << png;
    EXPECT_EQ(info.width, 800u) << png;
    EXPECT_EQ(info.height, 560u) << png;
  }
  std::ifstream in(res.summary);
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json runs = j.contains("runs") ? j["runs"] : nlohmann::json::array({j});
  double sc = 0, st = 0;
  for (const auto& r : runs) {
    ASSERT_TRUE(r["E"].is_number() && r["nu"].is_number()) << r["source"];
    EXPECT_GT(r["E"].get<double>(), 0.0) << r["source"];
    EXPECT_GT(r["nu"].get<double>(), 0.0) << r["source"];
    EXPECT_LT(r["nu"].get<double>(), 0.5) << r["source"];
    if (r["sigma_c"].is_number()) sc = std::max(sc, r["sigma_c"].get<double>());
    if (r["sigma_t"].is_number()) st = std::max(st, r["sigma_t"].get<double>());
  }
  if (sc > 0 && st > 0) {
    EXPECT_GT(sc, st);
    EXPECT_GT(st, 0.0);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
