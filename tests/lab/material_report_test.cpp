// `demlab report c.h5 t.h5` on real runs of the shipped 2D protocols (100
// discs, two seeds of each test): the files say they are one material, so
// without --kind the report is the material report; c t and t c give the
// same summary.json; its E, ν, σc, σt are those of each run's own run report
// and σc, σt the peaks read off the run files' series here; with two seeds
// of each, the mean and the sample sd are worked out here from the four run
// reports.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

fs::path g_dir;

std::string run_path(const std::string& test, int seed) { return (g_dir / (test + std::to_string(seed) + ".h5")).string(); }

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// `demlab report ARGS --out DIR`, its summary.json; the command must succeed.
nlohmann::json report(const std::string& args, const std::string& name, std::string* printed = nullptr) {
  const fs::path out = g_dir / name;
  const auto [code, text] = test::shell(std::string(DEMLAB_BINARY) + " report " + args + " --out " + out.string());
  EXPECT_EQ(code, 0) << text;
  if (printed) *printed = text;
  return read_json(out / "summary.json");
}

// The peak stress magnitude along the loading direction, from the series.
double peak_by_hand(const std::string& path) {
  const RunRecord r = read_run_file(path);
  const double s = r.text.at("test") == "tension" ? 1.0 : -1.0;
  double peak = 0;
  for (double v : r.series.at("stress_axial"))
    if (std::isfinite(v)) peak = std::max(peak, s * v);
  return peak;
}

class MaterialReportOfRealRuns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_dir = fs::temp_directory_path() / ("demlab_material_lab_" + std::to_string(::getpid()));
    fs::remove_all(g_dir);
    fs::create_directories(g_dir);
    for (const char* test : {"compression", "tension"})
      for (int seed : {1, 2}) {
        const auto [code, out] = test::shell(std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR + "/tests_lab/uniaxial_" +
                                             test + "_2d.lua --set n=100 --seed " + std::to_string(seed) + " --out " +
                                             run_path(test, seed));
        ASSERT_EQ(code, 0) << out;
      }
  }
  static void TearDownTestSuite() { fs::remove_all(g_dir); }
};

TEST_F(MaterialReportOfRealRuns, OneCompressionAndOneTensionInEitherOrder) {
  const std::string c = run_path("compression", 1), t = run_path("tension", 1);
  std::string printed;
  const nlohmann::json ct = report(c + " " + t, "ct", &printed);
  const nlohmann::json tc = report(t + " " + c, "tc");
  EXPECT_NE(printed.find("material report of 2 run(s)"), std::string::npos) << printed;
  EXPECT_EQ(ct, tc);
  ASSERT_EQ(ct["kind"], "material");
  for (const char* key : {"E_prime", "nu_prime", "E", "nu", "sigma_c", "sigma_t", "sigma_c_over_sigma_t",
                          "elastic_limit_compression", "elastic_limit_tension"})
    EXPECT_TRUE(ct[key].is_number()) << key;
  const nlohmann::json rc = report(c, "run_c"), rt = report(t, "run_t");
  EXPECT_EQ(rc["kind"], "run");
  EXPECT_DOUBLE_EQ(ct["E"].get<double>(), rc["E"].get<double>());
  EXPECT_DOUBLE_EQ(ct["nu"].get<double>(), rc["nu"].get<double>());
  EXPECT_DOUBLE_EQ(ct["E_prime"].get<double>(), rc["E_prime"].get<double>());
  EXPECT_DOUBLE_EQ(ct["E_tension"].get<double>(), rt["E"].get<double>());
  EXPECT_DOUBLE_EQ(ct["elastic_limit_compression"].get<double>(), rc["elastic_limit_stress"].get<double>());
  EXPECT_DOUBLE_EQ(ct["elastic_limit_tension"].get<double>(), rt["elastic_limit_stress"].get<double>());
  const double sc = peak_by_hand(c), st = peak_by_hand(t);
  EXPECT_DOUBLE_EQ(ct["sigma_c"].get<double>(), sc);
  EXPECT_DOUBLE_EQ(ct["sigma_t"].get<double>(), st);
  EXPECT_DOUBLE_EQ(rc["sigma_c"].get<double>(), sc);
  EXPECT_DOUBLE_EQ(rt["sigma_t"].get<double>(), st);
  EXPECT_NEAR(ct["sigma_c_over_sigma_t"].get<double>(), sc / st, 1e-12 * sc / st);
  EXPECT_TRUE(ct["properties"]["E"]["sd"].is_null());
  // ν' as the property in the run report, not as the lateral fit's slope.
  std::ifstream md(g_dir / "run_c" / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  char nu[32];
  std::snprintf(nu, sizeof nu, "ν' = %.4g |", rc["nu_prime"].get<double>());
  EXPECT_NE(text.find(nu), std::string::npos) << nu;
}

TEST_F(MaterialReportOfRealRuns, TwoSeedsOfEachGiveMeanAndSampleSd) {
  const std::string c1 = run_path("compression", 1), c2 = run_path("compression", 2);
  const std::string t1 = run_path("tension", 1), t2 = run_path("tension", 2);
  const nlohmann::json m = report(t2 + " " + c1 + " " + t1 + " " + c2, "seeds");
  ASSERT_EQ(m["kind"], "material");
  const nlohmann::json r[] = {report(c1, "r_c1"), report(c2, "r_c2"), report(t1, "r_t1"), report(t2, "r_t2")};
  auto expect_stat = [&](const char* key, double a, double b) {
    SCOPED_TRACE(key);
    const auto& p = m["properties"][key];
    const double mean = (a + b) / 2, sd = std::abs(a - b) / std::sqrt(2.0);  // sample sd of two values
    EXPECT_NEAR(p["mean"].get<double>(), mean, 1e-12 * std::abs(mean));
    EXPECT_NEAR(p["sd"].get<double>(), sd, 1e-9 * std::abs(mean));
    EXPECT_EQ(p["n"], 2);
  };
  expect_stat("E", r[0]["E"].get<double>(), r[1]["E"].get<double>());
  expect_stat("nu", r[0]["nu"].get<double>(), r[1]["nu"].get<double>());
  expect_stat("E_tension", r[2]["E"].get<double>(), r[3]["E"].get<double>());
  expect_stat("sigma_c", peak_by_hand(c1), peak_by_hand(c2));
  expect_stat("sigma_t", peak_by_hand(t1), peak_by_hand(t2));
}

}  // namespace
}  // namespace demlab
