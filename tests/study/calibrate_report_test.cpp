// The calibration report from a result built by hand (no virtual test run):
// summary.json carries every target under its stable keys with the values
// given, and the model with its reason. (Written after a crash: members of
// the ordered summary were held by reference while others were added.)
// The figures' scripts and data, read back: every target inside the axes
// with its own style and its tolerance band, the convergence in units of
// each target's tolerance, the chosen iteration named and marked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "engine/io/run_file.hpp"
#include "materials/material_file.hpp"
#include "reports/gnuplot.hpp"
#include "study/calibrate.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

// An iteration's result: E and ν as given, σc 190 MPa, σt 9.2 MPa.
Macro measured(double E, double nu) {
  Macro m;
  m.E = E;
  m.nu = nu;
  m.sigma_c = 1.9e8;
  m.sigma_t = 9.2e6;
  m.ok = true;
  return m;
}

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
  step.measured = measured(6.8e10, 0.25);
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

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// NAME.dat as gnuplot reads it: the blocks by their "# title" line, each a list of (x, y).
std::map<std::string, std::vector<std::pair<double, double>>> blocks(const fs::path& dat) {
  std::map<std::string, std::vector<std::pair<double, double>>> out;
  std::istringstream in(slurp(dat));
  std::string line, title;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      title = line.substr(2);
      out[title];
    } else if (!line.empty()) {
      std::istringstream xy(line);
      double x, y;
      xy >> x >> y;
      out[title].emplace_back(x, y);
    }
  }
  return out;
}

// The "with ..." clause of the series titled `title` in a script, "" if none.
std::string style_of(const std::string& gp, const std::string& title) {
  std::istringstream in(gp);
  std::string line;
  while (std::getline(in, line)) {
    const size_t t = line.find(" title " + gnuplot_quote(title));
    const size_t w = line.find(" with ");
    if (t != std::string::npos && w != std::string::npos && w < t) return line.substr(w + 6, t - w - 6);
  }
  return "";
}

// "set yrange [lo:hi]" of a script.
std::pair<double, double> range_of(const std::string& gp, const std::string& axis) {
  std::smatch m;
  if (!std::regex_search(gp, m, std::regex("set " + axis + "range \\[([-0-9.e+]+):([-0-9.e+]+)\\]"))) return {NAN, NAN};
  return {std::stod(m[1]), std::stod(m[2])};
}

// A chosen iteration whose compression peaks at 192 MPa against a σc target
// of 200 MPa (the case where autoscaling put the target on the top frame),
// three iterations with E off by -82 % at the first guess.
struct HandResult {
  fs::path dir;
  MaterialFile m = default_material();
  CalibrationOptions o;
  CalibrationResult res;

  explicit HandResult(const std::string& name) {
    dir = fs::temp_directory_path() / ("demlab_calfig_" + std::to_string(::getpid())) / name;
    fs::create_directories(dir);
    m.macro = {6.9e10, 0.26, 2e8, 9.3e6, NAN};
    o.out_dir = dir.string();
    o.seeds = 2;
    res.report_dir = dir.string();
    res.model = "plain law";
    res.calibrated = m;
    res.material_path = (dir / "m.json").string();
    res.uncalibrated = "params_3d left out: not calibrated";
    res.iterated = true;
    res.chosen_iteration = 1;
    res.targets = {{"E", 6.9e10, 6.8e10, 1e9, -0.0145, 0.03, true},
                   {"nu", 0.26, 0.25, 0.03, -0.01, 0.02, true},
                   {"sigma_c", 2e8, 1.92e8, 5e6, -0.04, 0.05, true},
                   {"sigma_t", 9.3e6, 9.2e6, 2e5, -0.0108, 0.05, true}};
    std::vector<Macro> final_runs(2);
    for (int k = 0; k < 2; ++k) {
      for (const char* test : {"compression", "tension"}) {
        testing::SyntheticCurve c;
        c.test = test;
        c.E_prime = 7e10;
        c.peak = std::string(test) == "compression" ? 1.92e8 : 9.2e6;
        const std::string path = (dir / (std::string(test) + std::to_string(k) + ".h5")).string();
        write_run_file(path, testing::make_synthetic_run(c));
        (std::string(test) == "compression" ? final_runs[k].compression_run : final_runs[k].tension_run) = path;
      }
      final_runs[k].ok = true;
    }
    res.final_runs = final_runs;
    // E: -82 %, -10 %, +1 %; ν: 0.30, 0.27, 0.25 (two seeds ±0.03 each).
    const double E[] = {0.18 * 6.9e10, 0.9 * 6.9e10, 1.01 * 6.9e10}, nu[] = {0.30, 0.27, 0.25};
    for (int it = 0; it < 3; ++it) {
      CalibrationStep s;
      s.iteration = it;
      s.params = m.params;
      s.measured = measured(E[it], nu[it]);
      for (double d : {0.03, -0.03}) {
        Macro seed = s.measured;
        seed.nu += d;
        s.seeds.push_back(seed);
      }
      res.steps.push_back(s);
    }
  }
};

TEST(CalibrateReport, EveryTargetSitsInsideItsFigureWithItsOwnStyleAndBand) {
  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  HandResult h("targets");
  write_calibration_report(h.res, h.m, h.o);
  const std::string c = slurp(h.dir / "stress_strain_compression.gp"), t = slurp(h.dir / "stress_strain_tension.gp");
  // σc ± 5 % = 210 MPa at the top of its band, σt ± 5 % = 9.765 MPa: each inside its y range, not on the frame.
  EXPECT_GT(range_of(c, "y").second, 210.0 * 1.05);
  EXPECT_GT(range_of(t, "y").second, 9.765 * 1.05);
  const std::string sc = style_of(c, "target σ_c = 200 MPa"), st = style_of(t, "target σ_t = 9.3 MPa");
  // 2D curves are plane strain: they rise with E′ = E/(1 − ν²) = 69/(1 − 0.26²) = 74.00 GPa.
  const std::string sE = style_of(c, "target E′ = E/(1 − ν²) = 74 GPa");
  ASSERT_FALSE(sc.empty()) << c;
  ASSERT_FALSE(st.empty()) << t;
  ASSERT_FALSE(sE.empty()) << c;
  EXPECT_NE(sc, st);
  EXPECT_NE(sc, sE);
  EXPECT_THAT(style_of(c, "target σ_c ± 5 %"), ::testing::HasSubstr("filledcurves"));
  EXPECT_THAT(style_of(t, "target σ_t ± 5 %"), ::testing::HasSubstr("filledcurves"));
  EXPECT_THAT(style_of(c, "target E′ ± 3 %"), ::testing::HasSubstr("filledcurves"));
  // The bands' data: σc from 190 to 210 MPa.
  const auto b = blocks(h.dir / "stress_strain_compression.dat");
  double lo = 1e300, hi = -1e300;
  for (const auto& [x, y] : b.at("target σ_c ± 5 %")) lo = std::min(lo, y), hi = std::max(hi, y);
  EXPECT_NEAR(lo, 190.0, 1e-9);
  EXPECT_NEAR(hi, 210.0, 1e-9);
  const auto& e_line = b.at("target E′ = E/(1 − ν²) = 74 GPa");
  ASSERT_EQ(e_line.size(), 2u);
  EXPECT_NEAR(e_line[1].second / e_line[1].first, 69e3 / (1 - 0.26 * 0.26) / 100, 1e-6);  // MPa per %
}

// A chosen iteration whose confined tests failed (no run file to draw) is
// reported with the friction target not measured and no confined figures.
TEST(CalibrateReport, AFailedConfinedTestDrawsNoConfinedFigure) {
  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  HandResult h("confined_failed");
  for (Macro& m : h.res.final_runs) {
    m.confined_run = (h.dir / "missing_confined.h5").string();
    m.confined_error = "the confined test failed (exit 1)";
    m.friction_angle = m.hoek_brown_mi = NAN;
  }
  h.res.targets.push_back({"friction_angle", 50.0, NAN, NAN, NAN, 2.0, false});
  h.res.friction_primary = "friction_angle";
  h.res.friction_parameter = "mu";
  write_calibration_report(h.res, h.m, h.o);
  EXPECT_TRUE(fs::exists(h.dir / "stress_strain_compression.png"));
  EXPECT_FALSE(fs::exists(h.dir / "stress_strain_confined.gp"));
  EXPECT_THAT(slurp(h.dir / "index.md"), ::testing::HasSubstr("| friction_angle | 50 | not measured |"));
}

TEST(CalibrateReport, ConvergenceIsEachErrorOverItsToleranceWithTheBandAndTheChosenIteration) {
  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  HandResult h("convergence");
  write_calibration_report(h.res, h.m, h.o);
  const auto b = blocks(h.dir / "convergence.dat");
  // E: (E/E_t − 1)/0.03 = −0.82/0.03, −0.1/0.03, 0.01/0.03; ν: (ν − 0.26)/0.02 = 2, 0.5, −0.5.
  const double E[] = {-0.82 / 0.03, -0.1 / 0.03, 0.01 / 0.03}, nu[] = {2.0, 0.5, -0.5};
  ASSERT_EQ(b.at("E (mean over seeds)").size(), 3u);
  ASSERT_EQ(b.at("ν (mean over seeds)").size(), 3u);
  for (int it = 0; it < 3; ++it) {
    EXPECT_NEAR(b.at("E (mean over seeds)")[it].second, E[it], 1e-6) << it;
    EXPECT_NEAR(b.at("ν (mean over seeds)")[it].second, nu[it], 1e-6) << it;
  }
  // The seeds' spread: ν ± 0.03 is ± 1.5 tolerances around the mean.
  bool seed_seen = false;
  for (const auto& [title, points] : b)
    for (const auto& [x, y] : points)
      if (x == 0 && std::abs(y - 3.5) < 1e-6) seed_seen = true;
  EXPECT_TRUE(seed_seen) << "the seed at ν = 0.33 (error/tolerance 3.5) is not drawn";
  double lo = 1e300, hi = -1e300;
  for (const auto& [x, y] : b.at("within tolerance (±1)")) lo = std::min(lo, y), hi = std::max(hi, y);
  EXPECT_EQ(lo, -1.0);
  EXPECT_EQ(hi, 1.0);
  for (const auto& [x, y] : b.at("chosen: iteration 1")) EXPECT_EQ(x, 1.0);
  const std::string gp = slurp(h.dir / "convergence.gp");
  EXPECT_GT(range_of(gp, "y").second, 0.82 / 0.03);
  EXPECT_LT(range_of(gp, "y").first, -0.82 / 0.03);
}

TEST(CalibrateReport, IndexNamesTheChosenIterationAndComparesNuSpreadWithItsTolerance) {
  HandResult h("index");
  write_calibration_report(h.res, h.m, h.o);
  const std::string md = slurp(h.dir / "index.md");
  EXPECT_THAT(md, ::testing::HasSubstr("**Chosen: iteration 1** of 3"));
  EXPECT_THAT(md, ::testing::HasSubstr("| **1 (chosen)** |"));
  // ν's sd 0.03 against its tolerance 0.02: 1.5 × the tolerance.
  EXPECT_THAT(md, ::testing::HasSubstr("ν over the seeds: sd 0.03 against the tolerance 0.02 (1.5 × the tolerance"));
  EXPECT_THAT(md, ::testing::Not(::testing::HasSubstr("DESIGN.md")));
  EXPECT_THAT(md, ::testing::HasSubstr("params_3d left out"));
  const nlohmann::json j = nlohmann::json::parse(slurp(h.dir / "summary.json"));
  EXPECT_EQ(j.at("chosen_iteration"), 1);
  EXPECT_NEAR(j.at("seed_spread_over_tolerance").at("nu").get<double>(), 1.5, 1e-12);
  EXPECT_EQ(j.at("iterations").at(0).at("seeds").size(), 2u);
}

}  // namespace
}  // namespace demlab
