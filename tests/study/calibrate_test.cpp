// Calibration against a synthetic target: the macro properties that a known
// micro parameter set produces on a small 2D specimen are handed to
// `calibrate` with a deliberately wrong first guess; the parameters it
// returns must reproduce the targets within the stated tolerances.
// And a target the model cannot reach (ν = −0.3) must end with a message
// naming it and the closest value reached.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/io/run_file.hpp"
#include "engine/laws/registry.hpp"
#include "materials/material_file.hpp"
#include "materials/material_write.hpp"
#include "reports/extract.hpp"
#include "study/calibrate.hpp"
#include "study/jobs.hpp"
#include "study/micro_groups.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::map<std::string, std::string> kSmall = {{"n", "200"}};

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("demlab_calib_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

MaterialFile synthetic_truth() {
  MaterialFile m = default_material();
  m.name = "synthetic";
  m.params = {{"knc", 6e10}, {"knt", 6e10}, {"kt", 1.8e10}, {"rn", 3e4}, {"rt", 3e4}, {"mu", 0.5}, {"xi", 0.1}};
  return m;
}

// The macro properties of the truth, measured by the same virtual tests.
MacroTargets measure(const MaterialFile& truth, const fs::path& dir) {
  fs::create_directories(dir);
  const std::string mat = (dir / "truth.json").string();
  write_material_file(mat, truth);
  std::vector<Job> jobs;
  for (const char* test : {"compression", "tension"}) {
    Job j;
    j.argv = {DEMLAB_BINARY, "run", std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_" + test + "_2d.lua",
              "--material", mat, "--seed", "1", "--out", (dir / (std::string(test) + ".h5")).string()};
    for (const auto& [k, v] : kSmall) j.argv.insert(j.argv.end(), {"--set", k + "=" + v});
    j.log_path = (dir / (std::string(test) + ".log")).string();
    jobs.push_back(j);
  }
  for (const JobResult& r : run_jobs(jobs, 2)) EXPECT_EQ(r.exit_code, 0) << "see " << jobs[r.index].log_path;
  const RunProperties c = extract(read_run_file((dir / "compression.h5").string()));
  const RunProperties t = extract(read_run_file((dir / "tension.h5").string()));
  MacroTargets macro;
  macro.E = c.E;
  macro.nu = c.nu;
  macro.sigma_c = c.peak_stress;
  macro.sigma_t = t.peak_stress;
  return macro;
}

CalibrationOptions small_options(const fs::path& dir) {
  CalibrationOptions o;
  o.dim = 2;
  o.out_dir = dir.string();
  o.set = kSmall;
  o.seeds = 1;
  o.max_tests = 20;
  o.quiet = true;
  o.demlab_exe = DEMLAB_BINARY;
  o.relation_table = "";  // start from the material's (deliberately wrong) parameters
  return o;
}

// small_options with a budget and the plain law (the bounded runs below).
CalibrationOptions plain_options(const fs::path& dir, int max_tests) {
  CalibrationOptions o = small_options(dir);
  o.max_tests = max_tests;
  o.extension = ExtensionMode::off;
  return o;
}

TEST(Calibrate, RecoversASyntheticTarget) {
  const fs::path dir = scratch("synthetic");
  const MaterialFile truth = synthetic_truth();
  MaterialFile target = truth;
  target.macro = measure(truth, dir);
  ASSERT_GT(target.macro.E, 0);
  ASSERT_GT(target.macro.sigma_c, target.macro.sigma_t);
  // The material's own parameters are off by factors of 2 in every group;
  // calibrate starts from the shipped relation table, as it does for users.
  // (From the factor-2 guess itself it can land on another branch — ν
  // raised by early shear-bond failure at K_T/K_nc ≈ 0.11, R_T/R_n ≈ 19 —
  // where σc/σt stays at 2.6 against the truth's 3.3: measured, not hidden.)
  target.params = apply_micro_groups(law_schema(truth.law), truth.params, truth.reference_radius,
                                     {{"knc", 3e10}, {"kt_knc", 0.5}, {"knc_r_rn", 1000.0}, {"rt_rn", 1.5}});
  target.params["knt"] = 3e10;
  CalibrationOptions o = small_options(dir / "run");
  o.relation_table = "auto";
  const CalibrationResult res = calibrate(target, o);
  EXPECT_THAT(res.first_guess, ::testing::HasSubstr("relations_2d.csv"));
  for (const TargetResult& r : res.targets)
    EXPECT_TRUE(r.within) << r.key << ": target " << r.target << ", achieved " << r.mean << " (error " << r.error << ")";
  EXPECT_TRUE(res.converged);
  EXPECT_LE(res.virtual_tests, 20);
  // It stops at the first iteration that meets every target, and chooses it.
  for (size_t k = 0; k + 1 < res.steps.size(); ++k) {
    const Macro& m = res.steps[k].measured;
    const bool met = std::abs(m.E / target.macro.E - 1) <= o.tol_E && std::abs(m.nu - target.macro.nu) <= o.tol_nu &&
                     std::abs(m.sigma_c / target.macro.sigma_c - 1) <= o.tol_sigma &&
                     std::abs(m.sigma_t / target.macro.sigma_t - 1) <= o.tol_sigma;
    EXPECT_FALSE(met) << "iteration " << k << " met every target, yet the search went on";
  }
  EXPECT_EQ(res.chosen_iteration, res.steps.back().iteration);
  // The material file it wrote, run again here by the test itself, must
  // reproduce the targets: the claim checked end to end, not through
  // calibrate's own bookkeeping. (The parameters need not be the truth's:
  // four targets do not pin four groups uniquely — measured: a run converged
  // at K_nc ×1.5, K_T/K_nc ×0.24, R_T/R_n ×0.24 of the truth, with ν raised
  // by early shear-bond failure instead of by a low K_T.)
  EXPECT_TRUE(fs::exists(res.material_path));
  const MaterialFile back = read_material_file(res.material_path);
  EXPECT_EQ(back.params, res.calibrated.params);
  const MacroTargets again = measure(back, dir / "check");
  EXPECT_NEAR(again.E / target.macro.E, 1.0, o.tol_E);
  EXPECT_NEAR(again.nu, target.macro.nu, o.tol_nu);
  EXPECT_NEAR(again.sigma_c / target.macro.sigma_c, 1.0, o.tol_sigma);
  EXPECT_NEAR(again.sigma_t / target.macro.sigma_t, 1.0, o.tol_sigma);
}

// The example, ν = 0.49, is within reach here: from K_T/K_nc = 0.25
// the search met it at K_T/K_nc = 0.037 (ν = 0.489, plane strain). What
// bonded discs cannot give is a small or negative ν: raising K_T/K_nc to its
// bound (10) leaves ν well above -0.3, and calibrate must stop there and
// name ν with the closest value reached.
TEST(Calibrate, UnreachablePoissonRatioIsNamed) {
  const fs::path dir = scratch("unreachable");
  MaterialFile target = synthetic_truth();
  target.macro = {3e10, -0.3, 3e7, 5e6, NAN};
  CalibrationOptions o = small_options(dir);
  o.max_tests = 24;
  // The plain law's reach in ν. (σc/σt = 6 would switch the moment-carrying
  // bonds on, and with them ν went down to −0.13 at K_T/K_nc = 10: measured.)
  o.extension = ExtensionMode::off;
  const CalibrationResult res = calibrate(target, o);
  EXPECT_EQ(res.model, "plain law");
  EXPECT_FALSE(res.converged);
  std::string all;
  for (const auto& m : res.messages) all += m + "\n";
  EXPECT_THAT(all, HasSubstr("target nu = -0.3"));
  EXPECT_THAT(all, HasSubstr("closest reachable nu"));
  EXPECT_FALSE(res.targets.at(1).within);
  EXPECT_GT(res.targets.at(1).mean, 0.0);  // bonded discs with these laws stay non-auxetic
}

// A material that gives only the Brazilian strength: the tensile target is
// matched by the Brazilian protocol, and no direct tension test is run. The
// reported σt,BTS of each iteration is worked out here from its run file's
// force series and recorded geometry, 2 F_max/(π D t), not read from
// calibrate's bookkeeping. Bounded: one seed, 200 particles, two iterations.
TEST(Calibrate, ABrazilianTargetIsMatchedByTheBrazilianTest) {
  const fs::path dir = scratch("brazilian");
  MaterialFile m = synthetic_truth();
  m.macro = {4e10, 0.2, 3e7, NAN, NAN};
  m.macro.sigma_t_brazilian = 8e6;
  const CalibrationOptions o = plain_options(dir, 4);
  const CalibrationResult res = calibrate(m, o);
  ASSERT_EQ(res.steps.size(), 2u);  // 2 tests a seed, so the budget of 4 holds two iterations
  EXPECT_EQ(res.virtual_tests, 4);
  EXPECT_EQ(res.tensile_primary, "sigma_t_brazilian");
  std::vector<std::string> keys;
  for (const TargetResult& r : res.targets) keys.push_back(r.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"E", "nu", "sigma_c", "sigma_t_brazilian"}));

  // The runs: a compression and a Brazilian test per iteration, no tension.
  int brazilian = 0;
  for (const auto& e : fs::directory_iterator(dir / "runs")) {
    const std::string f = e.path().filename().string();
    EXPECT_EQ(f.find("tension"), std::string::npos) << f;
    if (e.path().extension() == ".h5" && f.find("_brazilian") != std::string::npos) ++brazilian;
  }
  EXPECT_EQ(brazilian, 2);

  for (const CalibrationStep& step : res.steps) {
    ASSERT_TRUE(step.measured.ok) << step.measured.error;
    const Macro& seed = step.seeds.at(0);
    EXPECT_TRUE(seed.tension_run.empty());
    const RunRecord rec = read_run_file(seed.brazilian_run);
    ASSERT_TRUE(rec.complete());
    EXPECT_EQ(rec.text_attr("test"), "brazilian");
    // The run records the file's targets as given: the Brazilian one, no direct sigma_t.
    EXPECT_EQ(rec.number_attr("meta.target_sigma_t_brazilian"), 8e6);
    EXPECT_TRUE(std::isnan(rec.meta_or_nan("target_sigma_t")));
    const auto& F = rec.column("force");
    const double D = rec.number_attr("meta.diameter"), t = rec.number_attr("meta.thickness");
    const double sigma_bts = 2 * *std::max_element(F.begin(), F.end()) / (M_PI * D * t);
    EXPECT_NEAR(seed.sigma_t_brazilian / sigma_bts, 1.0, 1e-9) << "iteration " << step.iteration;
    EXPECT_NEAR(step.measured.sigma_t_brazilian / sigma_bts, 1.0, 1e-9);  // one seed: the mean is that seed
  }
  // The reported tensile measure is the chosen iteration's σt,BTS.
  const CalibrationStep& chosen = res.steps.at(res.chosen_iteration);
  EXPECT_NEAR(res.targets.back().mean / chosen.seeds.at(0).sigma_t_brazilian, 1.0, 1e-12);
  // The R_n step between the iterations followed σt,BTS: R_n × target / measured.
  const double rn0 = res.steps[0].params.at("rn"), rn1 = res.steps[1].params.at("rn");
  const double expected = rn0 * 8e6 / res.steps[0].measured.sigma_t_brazilian;
  EXPECT_NEAR(rn1 / expected, 1.0, 1e-9);
  for (const std::string& w : res.warnings) EXPECT_EQ(w.find("particle diameters across"), std::string::npos) << w;
}

// With moment-carrying bonds the Brazilian strength depends on the disc's size
// in particle diameters (bench/RESULTS.md), so a disc under 50 across is
// named, with its D/d worked out here from the run file's geometry; the plain
// law's is not. Bounded: one iteration, one seed, 200 particles.
TEST(Calibrate, ASmallBrazilianDiscWithMomentBondsIsNamed) {
  const fs::path dir = scratch("brazilian_small_disc");
  MaterialFile m = synthetic_truth();
  m.params["kr"] = 1.0;
  m.params["mr"] = 10.0;
  m.macro = {4e10, 0.2, 3e7, NAN, NAN};
  m.macro.sigma_t_brazilian = 8e6;
  CalibrationOptions o = small_options(dir);
  o.max_tests = 2;
  const CalibrationResult res = calibrate(m, o);
  ASSERT_EQ(res.steps.size(), 1u);
  const RunRecord rec = read_run_file(res.steps[0].seeds.at(0).brazilian_run);
  const double dd = rec.number_attr("meta.diameter") / (2 * rec.number_attr("meta.mean_radius"));
  ASSERT_LT(dd, 50);
  std::string warned;
  for (const std::string& w : res.warnings)
    if (w.find("particle diameters across") != std::string::npos) warned = w;
  char expected[64];
  std::snprintf(expected, sizeof expected, "on a disc %.3g particle diameters across", dd);
  EXPECT_THAT(warned, HasSubstr(expected));
  EXPECT_THAT(warned, HasSubstr("--set brazilian:n=4500"));
}

// Both tensile targets: R_n follows the direct σt, so the Brazilian test,
// which steps nothing, runs once, on the chosen iteration's packing, after
// the search; the budget of 5 holds two iterations of compression and
// tension and that one Brazilian test. Its σt,BTS is worked out here from
// its run file alone.
TEST(Calibrate, BesideADirectTargetTheBrazilianTestRunsOnceOnTheChosenIteration) {
  const fs::path dir = scratch("brazilian_reported");
  MaterialFile m = synthetic_truth();
  m.macro = {4e10, 0.2, 3e7, 8e6, NAN};
  m.macro.sigma_t_brazilian = 1.2e7;
  CalibrationOptions o = plain_options(dir, 5);
  o.set["brazilian:n"] = "300";  // the Brazilian specimen alone is larger
  const CalibrationResult res = calibrate(m, o);
  ASSERT_EQ(res.steps.size(), 2u);
  EXPECT_EQ(res.virtual_tests, 5);
  EXPECT_EQ(res.tensile_primary, "sigma_t");
  std::vector<std::string> brazilian;
  for (const auto& e : fs::directory_iterator(dir / "runs"))
    if (e.path().extension() == ".h5" && e.path().filename().string().find("_brazilian") != std::string::npos)
      brazilian.push_back(e.path().filename().string());
  const std::string chosen_tag = "it" + std::to_string(res.chosen_iteration);
  EXPECT_EQ(brazilian, (std::vector<std::string>{chosen_tag + "_seed1_brazilian.h5"}));
  for (const CalibrationStep& step : res.steps) {
    ASSERT_TRUE(step.measured.ok) << step.measured.error;
    EXPECT_EQ(std::isfinite(step.measured.sigma_t_brazilian), step.iteration == res.chosen_iteration)
        << "iteration " << step.iteration;
  }
  const Macro& seed = res.steps.at(res.chosen_iteration).seeds.at(0);
  const RunRecord rec = read_run_file(seed.brazilian_run);
  ASSERT_TRUE(rec.complete());
  EXPECT_EQ(rec.number_attr("meta.n"), 300);
  EXPECT_EQ(read_run_file(seed.compression_run).number_attr("meta.n"), std::stod(kSmall.at("n")));
  const auto& F = rec.column("force");
  const double D = rec.number_attr("meta.diameter"), t = rec.number_attr("meta.thickness");
  const double sigma_bts = 2 * *std::max_element(F.begin(), F.end()) / (M_PI * D * t);
  const TargetResult& reported = res.targets.back();
  EXPECT_EQ(reported.key, "sigma_t_brazilian");
  EXPECT_NEAR(reported.mean / sigma_bts, 1.0, 1e-9);
  // The chosen iteration's other targets are the ones its compression and tension runs measured.
  EXPECT_NEAR(res.targets[0].mean / extract(read_run_file(seed.compression_run)).E, 1.0, 1e-12);
}

// A material that gives a friction angle: each iteration adds the confined
// compression test (tests_lab/triaxial_2d.lua) at sigma_3 = 0.1 x the target
// sigma_c. The friction angle reported per iteration is worked out here from
// the two run files alone: the peaks of stress_axial, the confinement the
// run recorded, sin phi = (q - 1)/(q + 1) with q = (sigma_1 - sigma_c)/sigma_3.
// Bounded: one seed, 200 particles, two iterations.
TEST(Calibrate, AFrictionAngleTargetAddsTheConfinedTest) {
  const fs::path dir = scratch("friction");
  MaterialFile m = synthetic_truth();
  m.macro = {4e10, 0.2, 3e7, 7e6, NAN};
  m.macro.friction_angle = 45.0;
  const CalibrationOptions o = plain_options(dir, 6);
  const CalibrationResult res = calibrate(m, o);
  ASSERT_EQ(res.steps.size(), 2u);  // 3 tests a seed, so the budget of 6 holds two iterations
  EXPECT_EQ(res.friction_primary, "friction_angle");
  const auto peak = [](const RunRecord& r) {
    const auto& s = r.column("stress_axial");
    return -*std::min_element(s.begin(), s.end());  // compression negative in the run file
  };
  for (const CalibrationStep& step : res.steps) {
    ASSERT_TRUE(step.measured.ok) << step.measured.error;
    const Macro& seed = step.seeds.at(0);
    const RunRecord conf = read_run_file(seed.confined_run);
    ASSERT_TRUE(conf.complete());
    const double s3 = conf.number_attr("meta.confinement");
    EXPECT_NEAR(s3, 0.1 * 3e7, 1e-6);
    const double sc = peak(read_run_file(seed.compression_run)), s1 = peak(conf);
    EXPECT_GT(s1, sc) << "iteration " << step.iteration << ": the confined peak above the uniaxial one";
    const double q = (s1 - sc) / s3;
    EXPECT_NEAR(seed.friction_angle, std::asin((q - 1) / (q + 1)) * 180.0 / M_PI, 1e-9) << "iteration " << step.iteration;
  }
  // The friction step between the iterations: more friction when phi was short of 45 degrees, less when beyond.
  const double phi0 = res.steps[0].measured.friction_angle;
  const double mu0 = res.steps[0].params.at("mu"), mu1 = res.steps[1].params.at("mu");
  if (std::abs(phi0 - 45.0) > o.tol_phi) {
    EXPECT_EQ(mu1 > mu0, phi0 < 45.0) << "phi " << phi0 << ", mu " << mu0 << " -> " << mu1;
  }
  std::vector<std::string> keys;
  for (const TargetResult& r : res.targets) keys.push_back(r.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"E", "nu", "sigma_c", "sigma_t", "friction_angle"}));
}

}  // namespace
}  // namespace demlab
