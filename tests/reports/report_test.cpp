// The report plugins end to end on synthetic runs: each kind writes its
// folder (index.md, summary.json with the stable keys, PNGs that are PNGs of
// the stated size, the .gp beside each), and a bad file among many is
// reported and skipped, not fatal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "reports/gnuplot.hpp"
#include "reports/report.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using testing::make_synthetic_run;
using testing::SyntheticCurve;

fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("demlab_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

void expect_pngs(const fs::path& dir, const nlohmann::json& summary, int w, int h) {
  ASSERT_TRUE(summary["figures"].is_array());
  ASSERT_FALSE(summary["figures"].empty());
  for (const auto& name : summary["figures"]) {
    const fs::path png = dir / name.get<std::string>();
    const PngInfo info = read_png_header(png.string());
    EXPECT_TRUE(info.valid) << png;
    EXPECT_EQ(info.width, static_cast<std::uint32_t>(w)) << png;  // every figure at the size asked for
    EXPECT_EQ(info.height, static_cast<std::uint32_t>(h)) << png;
    EXPECT_TRUE(fs::exists(fs::path(png).replace_extension(".gp"))) << png;
  }
}

// A small sweep: K_T/K_nc and R_T/R_n vary, compression and tension for each.
RunSet sweep(const std::string& label, double scale) {
  RunSet set;
  set.label = label;
  for (int i = 0; i < 6; ++i) {
    for (const char* test : {"compression", "tension"}) {
      SyntheticCurve c;
      c.test = test;
      const double kt_kn = 0.2 + 0.3 * i;
      c.nu_prime = 1.0 / (2.0 + 3.0 * kt_kn) / (1.0 - 1.0 / (2.0 + 3.0 * kt_kn));  // ν' from ν = 1/(2 + 3 x)
      c.E_prime = scale * (0.5 + 0.1 * i) * 1e10;
      c.peak = std::string(test) == "compression" ? scale * (30e6 + 2e6 * i) : scale * (8e6 + 0.5e6 * i);
      c.params["kt"] = kt_kn * 1e10;
      c.params["rt"] = (1 + i) * 1e4;
      c.source = label + "_" + test + std::to_string(i) + ".h5";
      set.runs.push_back(make_synthetic_run(c));
    }
  }
  return set;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  }
};

TEST_F(ReportTest, RunReport) {
  const fs::path dir = scratch("run");
  ReportRequest req;
  req.out_dir = dir.string();
  req.options.width = 700;
  req.options.height = 500;
  RunSet set;
  set.runs.push_back(make_synthetic_run(SyntheticCurve{}));
  req.sets.push_back(set);
  const ReportResult res = write_report("run", req);
  EXPECT_EQ(res.runs_used, 1u);
  ASSERT_TRUE(fs::exists(dir / "index.md"));
  const nlohmann::json j = read_json(dir / "summary.json");
  for (const char* key : {"E_prime", "nu_prime", "E", "nu", "sigma_c"}) {
    ASSERT_TRUE(j[key].is_number()) << key;
    EXPECT_TRUE(std::isfinite(j[key].get<double>())) << key;
  }
  EXPECT_TRUE(j["sigma_t"].is_null());
  EXPECT_NEAR(j["E_prime"].get<double>(), 20e9, 1e-9 * 20e9);
  EXPECT_NEAR(j["nu"].get<double>(), 0.2, 1e-10);
  EXPECT_EQ(j["figures"].size(), 4u);  // stress-strain, lateral, bonds, energies
  expect_pngs(dir, j, 700, 500);
  std::ifstream md(dir / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("![Stress–strain"), std::string::npos);
  EXPECT_NE(text.find("plane strain"), std::string::npos);
  fs::remove_all(dir);
}

TEST_F(ReportTest, RelationsReportSkipsABadFileAmongMany) {
  const fs::path dir = scratch("relations");
  const fs::path files = scratch("relations_in");
  // Real run files on disk, plus one missing, one garbage and one incomplete.
  std::vector<std::string> paths;
  for (const RunRecord& r : sweep("A", 1.0).runs) {
    paths.push_back((files / fs::path(r.source).filename()).string());
    write_run_file(paths.back(), r);
  }
  paths.push_back((files / "missing.h5").string());
  std::ofstream((files / "garbage.h5").string()) << "not hdf5";
  paths.push_back((files / "garbage.h5").string());
  RunRecord broken = make_synthetic_run(SyntheticCurve{});
  broken.text["status"] = "incomplete";
  broken.text["error"] = "protocol.lua:3: diverged";
  write_run_file((files / "broken.h5").string(), broken);
  paths.push_back((files / "broken.h5").string());
  RunRecord flat = make_synthetic_run(SyntheticCurve{});
  for (double& v : flat.series["stress_axial"]) v = 0.0;  // reads fine, has no linear part
  write_run_file((files / "flat.h5").string(), flat);
  paths.push_back((files / "flat.h5").string());

  ReportRequest req;
  req.out_dir = dir.string();
  req.sets.push_back(load_run_set("sweep A", paths));
  EXPECT_EQ(req.sets[0].runs.size(), 13u);
  EXPECT_EQ(req.sets[0].skipped.size(), 3u);
  const ReportResult res = write_report("relations", req);
  EXPECT_EQ(res.runs_used, 12u);
  ASSERT_EQ(res.skipped.size(), 4u);
  const nlohmann::json j = read_json(dir / "summary.json");
  EXPECT_EQ(j["skipped"].size(), 4u);
  EXPECT_EQ(j["runs"].size(), 12u);
  EXPECT_EQ(j["pairs"].get<int>(), 6);
  const auto& hyp = j["fits"]["nu_vs_KT_Kn.compression"];
  EXPECT_EQ(hyp["model"], "hyperbola");
  EXPECT_NEAR(hyp["coefficients"]["a1"].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(hyp["coefficients"]["a2"].get<double>(), 3.0, 1e-6);
  EXPECT_TRUE(j["analytic"]["eq91"]["mean_abs_rel_error"].is_number());
  expect_pngs(dir, j, 900, 600);
  std::ifstream md(dir / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("Skipped inputs"), std::string::npos);
  EXPECT_NE(text.find("missing.h5"), std::string::npos);
  EXPECT_NE(text.find("protocol.lua:3: diverged"), std::string::npos);
  EXPECT_NE(text.find("flat.h5"), std::string::npos);
  EXPECT_NE(text.find("never becomes negative"), std::string::npos);
  fs::remove_all(dir);
  fs::remove_all(files);
}

TEST_F(ReportTest, CompareReport) {
  const fs::path dir = scratch("compare");
  ReportRequest req;
  req.out_dir = dir.string();
  req.sets = {sweep("A", 1.0), sweep("B", 1.1)};
  write_report("compare", req);
  const nlohmann::json j = read_json(dir / "summary.json");
  ASSERT_EQ(j["sets"].size(), 2u);
  EXPECT_NEAR(j["relative_difference"]["E_prime"].get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(j["relative_difference"]["sigma_c"].get<double>(), 0.1, 1e-9);
  EXPECT_TRUE(j["sets"][0]["mean"]["nu"].is_number());
  expect_pngs(dir, j, 900, 600);
  fs::remove_all(dir);
}

TEST(ReportKinds, UnknownKindListsTheKnownOnes) {
  try {
    find_report("nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: run, material, relations, compare"), std::string::npos) << e.what();
  }
  ReportRequest req;
  req.out_dir = "/tmp/unused";
  req.sets.resize(1);
  EXPECT_THROW(write_report("compare", req), InputError);
}

}  // namespace
}  // namespace demlab
