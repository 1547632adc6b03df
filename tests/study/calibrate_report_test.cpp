// The calibration report from a result built by hand (no virtual test run):
// summary.json carries every target under its stable keys with the values
// given, and the model with its reason. (Written after a crash: members of
// the ordered summary were held by reference while others were added.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "materials/material_file.hpp"
#include "study/calibrate.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

TEST(CalibrateReport, SummaryHoldsEveryTargetAndTheModel) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_calreport_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  MaterialFile m = default_material();
  CalibrationOptions o;
  o.dim = 2;
  o.out_dir = dir.string();
  CalibrationResult res;
  res.report_dir = dir.string();
  res.model = "strength extension on (kr = 1, mr = 10)";
  res.model_reason = "target sigma_c/sigma_t = 21.51 is beyond the plain law's reach of 2.96";
  res.calibrated = m;
  res.material_path = (dir / "m.json").string();
  res.targets = {{"E", 6.9e10, 6.8e10, 1e9, -0.0145, 0.03, true},
                 {"nu", 0.26, 0.25, 0.01, -0.01, 0.02, true},
                 {"sigma_c", 2e8, 1.9e8, 5e6, -0.05, 0.05, true},
                 {"sigma_t", 9.3e6, 9.2e6, 2e5, -0.0108, 0.05, true},
                 {"E_tension", 7e10, 7.1e10, 1e9, 0.0143, 0.03, true}};
  CalibrationStep step;
  step.params = m.params;
  step.measured = {6.8e10, 0.25, 1.9e8, 9.2e6, 0, true, "", "", ""};
  res.steps = {step, step, step};
  write_calibration_report(res, m, o);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("model"), res.model);
  EXPECT_EQ(j.at("model_reason"), res.model_reason);
  for (const TargetResult& t : res.targets) {
    EXPECT_EQ(j.at("targets").at(t.key), t.target) << t.key;
    EXPECT_EQ(j.at("achieved").at(t.key).at("mean"), t.mean) << t.key;
    EXPECT_EQ(j.at("within_tolerance").at(t.key), true) << t.key;
  }
  EXPECT_EQ(j.at("iterations").size(), 3u);
  std::ifstream md(dir / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, ::testing::HasSubstr("Model: strength extension on (kr = 1, mr = 10)"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
