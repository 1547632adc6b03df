// The calibrator's search logic against a model of the material instead of
// virtual tests (calibrate() with a VirtualTests function): closed forms
// for E, ν, σc and σt in the micro parameters, with a known scatter over
// the packing seeds. Each test states the rule it checks and works its
// expectation out from the model, not from the calibrator:
//   - the search stops at the first iteration that meets every target, and
//     that iteration is the one chosen and written;
//   - a target found out of reach does not cost one more iteration when
//     the rest is already met;
//   - misses inside the seeds' noise stop the search;
//   - a budget that allows no iteration warns and says the file is a first guess;
//   - the calibrated file leaves out (2D) or marks (3D) the other dimension.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "engine/core/data_dir.hpp"
#include "engine/core/error.hpp"
#include "materials/material_file.hpp"
#include "study/calibrate.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The model: E ∝ K_nc at a fixed K_T/K_nc (the stiffness similarity),
// ν = 1/(a1 + a2 K_T/K_nc) (the hyperbola of eq. 107), σt ∝ R_n (the
// strength similarity), σc/σt rising with R_T/R_n. nu_offset shifts ν
// (a model whose ν the parameters cannot reach); seed_scatter[k] is added
// to seed k's ν and multiplies its E (1 + scatter), so their mean over the
// seeds is the model's own value.
// The model's Brazilian strength over its direct one.
constexpr double kBtsOverDirect = 1.2;
// The model's envelope: tan φ = 0.55 + 0.45 μ (φ = 45° at μ = 1, 70.3° at
// calibrate's bound μ = 5) and m_i = 12 μ^0.6, both rising with the contact
// friction as the measured granite's do.
double model_phi_deg(double mu) { return std::atan(0.55 + 0.45 * mu) * 180.0 / M_PI; }
double model_mi(double mu) { return 12.0 * std::pow(mu, 0.6); }

struct Model {
  double nu_offset = 0.0;
  std::vector<double> seed_scatter = {0.0};
  int calls = 0;
  std::vector<LawParams> brazilian_params;  // the parameters of each call that ran the Brazilian test
  // Above this R_T/R_n the bonds break inside the modulus window: ν reads inelastic_nu and E 40 % low.
  double inelastic_above_rt_rn = INFINITY;
  double inelastic_nu = 0.9;
  bool confined_fails = false;  // the confined test fails (a specimen too weak for sigma_3)
  int confined_calls = 0;

  static double E(const LawParams& p) { return 0.5 * p.at("knc") * (1 + p.at("kt") / p.at("knc")); }
  static double nu(const LawParams& p) { return 1.0 / (2.5 + 6.0 * p.at("kt") / p.at("knc")); }
  static double sigma_t(const LawParams& p) { return 300.0 * p.at("rn"); }
  static double sigma_c(const LawParams& p) { return sigma_t(p) * (1.5 + 2.0 * std::sqrt(p.at("rt") / p.at("rn"))); }

  // Each test sets what it measures: σt,BTS only when the Brazilian test is among `tests`.
  std::vector<Macro> operator()(const LawParams& p, const std::string&,
                                const std::vector<VirtualTest>& tests = {VirtualTest::compression, VirtualTest::tension}) {
    ++calls;
    const bool brazilian = std::find(tests.begin(), tests.end(), VirtualTest::brazilian) != tests.end();
    if (brazilian) brazilian_params.push_back(p);
    const bool confined = std::find(tests.begin(), tests.end(), VirtualTest::confined) != tests.end();
    if (confined) ++confined_calls;
    std::vector<Macro> out;
    for (double s : seed_scatter) {
      Macro m;
      const bool inelastic = p.at("rt") / p.at("rn") > inelastic_above_rt_rn;
      m.E = E(p) * (1 + s) * (inelastic ? 0.6 : 1.0);
      m.nu = inelastic ? inelastic_nu : nu(p) + nu_offset + s;
      m.sigma_c = sigma_c(p);
      m.sigma_t = sigma_t(p);
      m.E_tension = m.E;
      m.sigma_t_brazilian = brazilian ? kBtsOverDirect * m.sigma_t : NAN;
      const bool envelope = confined && !confined_fails;
      m.friction_angle = envelope ? model_phi_deg(p.at("mu")) : NAN;
      m.hoek_brown_mi = envelope ? model_mi(p.at("mu")) : NAN;
      if (confined && confined_fails) m.confined_error = "the confined test failed (the model's)";
      m.ok = true;
      out.push_back(m);
    }
    return out;
  }
};

// The truth: K_T/K_nc = 0.25, R_T/R_n = 1, hence E = 3.75e10, ν = 0.25,
// σt = 9e6, σc = 9e6 × 3.5 = 3.15e7.
const LawParams kTruth = {{"knc", 6e10}, {"knt", 6e10}, {"kt", 1.5e10}, {"rn", 3e4}, {"rt", 3e4}, {"mu", 0.5}, {"xi", 0.1}};

MaterialFile material_with_targets(const LawParams& start) {
  MaterialFile m = default_material();
  m.name = "model";
  m.file = "model.json";
  m.params = start;
  m.params_3d = start;
  m.macro = {3.75e10, 0.25, 3.15e7, 9e6, NAN};
  return m;
}

CalibrationOptions options(const std::string& name, int seeds) {
  CalibrationOptions o;
  o.out_dir = (fs::temp_directory_path() / ("demlab_search_" + std::to_string(::getpid())) / name).string();
  o.seeds = seeds;
  o.quiet = true;
  o.relation_table = "";
  o.extension = ExtensionMode::off;
  return o;
}

// A result's messages, one a line, to search.
std::string lines_of(const std::vector<std::string>& messages) {
  std::string all;
  for (const std::string& m : messages) all += m + "\n";
  return all;
}

// Every target within its tolerance, worked out here from the options.
bool meets(const Macro& m, const MacroTargets& t, const CalibrationOptions& o) {
  return std::abs(m.E / t.E - 1) <= o.tol_E && std::abs(m.nu - t.nu) <= o.tol_nu &&
         std::abs(m.sigma_c / t.sigma_c - 1) <= o.tol_sigma && std::abs(m.sigma_t / t.sigma_t - 1) <= o.tol_sigma;
}

TEST(CalibrateSearch, StopsAtTheFirstIterationThatMeetsEveryTargetAndChoosesIt) {
  LawParams start = kTruth;  // off by a factor of 2 in every group
  start["knc"] = start["knt"] = 1.2e11;
  start["kt"] = 0.5 * 1.2e11;
  start["rn"] = 1.5e4;
  start["rt"] = 3e4;
  const MaterialFile m = material_with_targets(start);
  const CalibrationOptions o = options("converge", 1);
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  ASSERT_GE(res.steps.size(), 2u);
  for (size_t k = 0; k + 1 < res.steps.size(); ++k)
    EXPECT_FALSE(meets(res.steps[k].measured, m.macro, o)) << "iteration " << k << " met every target, yet the search went on";
  EXPECT_TRUE(meets(res.steps.back().measured, m.macro, o));
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(model.calls, static_cast<int>(res.steps.size()));
  EXPECT_EQ(res.chosen_iteration, res.steps.back().iteration);
  EXPECT_TRUE(res.warnings.empty());
  // The file written reproduces the targets by the model itself.
  const MaterialFile back = read_material_file(res.material_path);
  Macro again = Model{}(back.params, "check").front();
  EXPECT_TRUE(meets(again, m.macro, o));
}

// ν = −0.1 is beyond the model's reach (ν > 1/(2.5 + 6 × 10) = 0.016 at
// the bound K_T/K_nc = 10), and K_T/K_nc starts at that bound, so the first
// step finds ν out of reach; E (2 % off, inside its 3 %), σc and σt are
// met at the start. Nothing is left to improve after iteration 0: one
// iteration, not a second one to measure the rest again.
TEST(CalibrateSearch, ATargetFoundOutOfReachCostsNoExtraIterationWhenTheRestIsMet) {
  LawParams start = kTruth;
  start["kt"] = 10 * start["knc"];
  MaterialFile m = material_with_targets(start);
  m.macro.E = 1.02 * Model::E(start);
  m.macro.nu = -0.1;
  const CalibrationOptions o = options("unreachable", 1);
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_EQ(res.steps.size(), 1u);
  EXPECT_EQ(model.calls, 1);
  EXPECT_FALSE(res.converged);
  const std::string all = lines_of(res.messages);
  EXPECT_THAT(all, HasSubstr("target nu = -0.1 is outside what the model reaches"));
  EXPECT_THAT(all, ::testing::Not(HasSubstr("budget")));
}

// Three seeds whose ν scatter by ±0.06 (sd 0.06, standard error of the
// mean 0.06/√3 = 0.035): with the model's ν 0.03 above the target the miss
// exceeds the tolerance 0.02 but not the noise, E, σc and σt are met: the
// search stops after iteration 0 instead of chasing the scatter.
TEST(CalibrateSearch, MissesInsideTheSeedsNoiseStopTheSearch) {
  MaterialFile m = material_with_targets(kTruth);
  CalibrationOptions o = options("noise", 3);
  Model model;
  model.nu_offset = 0.03;
  model.seed_scatter = {0.06, 0.0, -0.06};
  // E's scatter is ±6 % too (sd 6 %, standard error 3.5 %), its mean exact.
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_EQ(res.steps.size(), 1u);
  const std::string all = lines_of(res.messages);
  EXPECT_THAT(all, HasSubstr("inside the seeds' noise"));
  EXPECT_THAT(all, HasSubstr("nu misses by 0.03"));
  EXPECT_TRUE(res.iterated);
  EXPECT_TRUE(res.warnings.empty());

  // The same miss with 0.01 of scatter (standard error 0.006) is signal: the search steps on.
  Model quiet_model = model;
  quiet_model.seed_scatter = {0.01, 0.0, -0.01};
  o.out_dir += "_quiet";
  o.max_tests = 12;
  const CalibrationResult stepped = calibrate(m, o, std::ref(quiet_model));
  EXPECT_EQ(stepped.steps.size(), 2u);
}

// A budget of 2 × seeds measures the first guess and allows no step.
TEST(CalibrateSearch, ABudgetThatAllowsNoIterationWarnsAndSaysTheFileIsAFirstGuess) {
  LawParams start = kTruth;
  start["knc"] = start["knt"] = 1.2e11;
  start["kt"] = 0.5 * 1.2e11;
  const MaterialFile m = material_with_targets(start);
  CalibrationOptions o = options("budget", 1);
  o.max_tests = 2;
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_EQ(res.steps.size(), 1u);
  EXPECT_FALSE(res.iterated);
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_THAT(res.warnings[0], HasSubstr("allowed no iteration"));
  EXPECT_THAT(res.warnings[0], HasSubstr("--max-tests 4"));
  const MaterialFile back = read_material_file(res.material_path);
  EXPECT_THAT(back.notes, ::testing::StartsWith("NOT CALIBRATED"));
  for (const char* k : {"knc", "knt", "kt", "rn", "rt"}) EXPECT_EQ(back.params.at(k), start.at(k)) << k;

  // The same budget on a first guess that meets the targets: nothing to warn about.
  const MaterialFile right = material_with_targets(kTruth);
  o.out_dir += "_met";
  const CalibrationResult met = calibrate(right, o, std::ref(model));
  EXPECT_TRUE(met.converged);
  EXPECT_TRUE(met.iterated);
  EXPECT_TRUE(met.warnings.empty());
  EXPECT_THAT(read_material_file(met.material_path).notes, ::testing::StartsWith("calibrated by demlab"));
}

TEST(CalibrateSearch, TheCalibratedFileLeavesOutOrMarksTheDimensionNotCalibrated) {
  MaterialFile m = material_with_targets(kTruth);
  m.params_3d["knc"] = 4.2e8;  // a distinct 3D first guess
  Model model;
  const CalibrationResult two = calibrate(m, options("dim2", 1), std::ref(model));
  const MaterialFile back2 = read_material_file(two.material_path);
  EXPECT_TRUE(back2.params_3d.empty());
  EXPECT_THAT(back2.notes, HasSubstr("params_3d left out: not calibrated"));

  CalibrationOptions o3 = options("dim3", 1);
  o3.dim = 3;
  m.params_3d = kTruth;
  const CalibrationResult three = calibrate(m, o3, std::ref(model));
  const MaterialFile back3 = read_material_file(three.material_path);
  EXPECT_EQ(back3.params, m.params);
  EXPECT_THAT(back3.notes, HasSubstr("params (2D) copied from model.json, not calibrated"));
}

// Only the Brazilian strength given (σt,BTS = 1.2 × 300 R_n = 360 R_n in the
// model, target 9e6 × 1.2 = 1.08e7): R_n is stepped by it, the reported
// tensile target is it, and the file written reproduces it; each iteration
// costs 2 tests a seed (compression and Brazilian).
TEST(CalibrateSearch, TheBrazilianStrengthAloneStepsRn) {
  LawParams start = kTruth;
  start["rn"] = 1.5e4;  // half the truth's: σt,BTS starts at half its target
  start["rt"] = 3e4;    // R_T/R_n 2 against the truth's 1
  MaterialFile m = material_with_targets(start);
  m.macro.sigma_t = NAN;
  m.macro.sigma_t_brazilian = kBtsOverDirect * 9e6;
  const CalibrationOptions o = options("bts_only", 1);
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.tensile_primary, "sigma_t_brazilian");
  EXPECT_EQ(res.virtual_tests, 2 * static_cast<int>(res.steps.size()));
  ASSERT_GE(res.steps.size(), 2u);
  // the first step doubles R_n: 1.5e4 × 1.08e7 / (360 × 1.5e4)
  EXPECT_NEAR(res.steps[1].params.at("rn") / 3e4, 1.0, 1e-9);
  const TargetResult* bts = nullptr;
  for (const TargetResult& r : res.targets) {
    EXPECT_NE(r.key, "sigma_t");
    if (r.key == "sigma_t_brazilian") bts = &r;
  }
  ASSERT_NE(bts, nullptr);
  EXPECT_TRUE(bts->within);
  const MaterialFile back = read_material_file(res.material_path);
  EXPECT_NEAR(kBtsOverDirect * Model::sigma_t(back.params) / (kBtsOverDirect * 9e6), 1.0, o.tol_sigma);
}

// σc/σt,BTS = 20 with the Brazilian strength alone: beyond the model's
// (1.5 + 2 √50)/1.2 = 13.0 at the bound R_T/R_n = 50. The note names the
// ratio it chased, σc over the Brazilian strength, not over a direct σt
// nobody gave; the other targets are met all the same.
TEST(CalibrateSearch, AnUnreachableRatioOverTheBrazilianStrengthIsNamedSo) {
  MaterialFile m = material_with_targets(kTruth);
  m.macro.sigma_t = NAN;
  m.macro.sigma_t_brazilian = kBtsOverDirect * 9e6;
  m.macro.sigma_c = 20 * m.macro.sigma_t_brazilian;
  Model model;
  const CalibrationResult res = calibrate(m, options("bts_ratio", 1), std::ref(model));
  const std::string all = lines_of(res.messages);
  EXPECT_THAT(all, HasSubstr("target sigma_c/sigma_t_brazilian = 20 is outside what the model reaches"));
  for (const TargetResult& r : res.targets) EXPECT_EQ(r.within, r.key == "sigma_c" ? false : true) << r.key;
}

// A friction angle steps μ by the confined test: 3 tests a seed
// (compression, tension, confined). From μ = 0.5 (φ = 37.8° in the model)
// to the target 45°, whose μ is 1 in closed form; the file written holds a
// μ whose model φ is within the tolerance, and the other targets still met.
TEST(CalibrateSearch, AFrictionAngleStepsTheContactFriction) {
  MaterialFile m = material_with_targets(kTruth);  // μ = 0.5
  m.macro.friction_angle = 45.0;
  const CalibrationOptions o = options("phi", 1);
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.friction_primary, "friction_angle");
  EXPECT_EQ(res.virtual_tests, 3 * static_cast<int>(res.steps.size()));
  ASSERT_GE(res.steps.size(), 2u);
  EXPECT_NEAR(res.steps[0].measured.friction_angle, model_phi_deg(0.5), 1e-12);
  const MaterialFile back = read_material_file(res.material_path);
  EXPECT_NEAR(model_phi_deg(back.params.at("mu")), 45.0, o.tol_phi);
  EXPECT_NEAR(back.params.at("mu"), 1.0, 0.2);  // dφ/dμ = 12.9°/unit at μ = 1: 2° is about ±0.16 in μ
  std::vector<std::string> keys;
  for (const TargetResult& r : res.targets) {
    keys.push_back(r.key);
    EXPECT_TRUE(r.within) << r.key;
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"E", "nu", "sigma_c", "sigma_t", "friction_angle"}));
}

// m_i alone is matched the same way (relative tolerance); with both given μ
// follows φ and m_i is reported: φ 45° needs μ = 1, where the model's m_i
// is 12, so a target m_i = 18 is missed by 12/18 − 1 = −33 %, named, and the
// calibration not converged.
TEST(CalibrateSearch, HoekBrownMiAloneStepsMuAndBesideAFrictionAngleIsReported) {
  MaterialFile m = material_with_targets(kTruth);
  m.macro.hoek_brown_mi = model_mi(2.0);  // 18.2 at μ = 2
  CalibrationOptions o = options("mi", 1);
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.friction_primary, "hoek_brown_mi");
  const MaterialFile back = read_material_file(res.material_path);
  EXPECT_NEAR(model_mi(back.params.at("mu")) / model_mi(2.0), 1.0, o.tol_mi);

  m.macro.friction_angle = 45.0;
  m.macro.hoek_brown_mi = 18.0;
  o.out_dir += "_both";
  const CalibrationResult both = calibrate(m, o, std::ref(model));
  EXPECT_EQ(both.friction_primary, "friction_angle");
  EXPECT_FALSE(both.converged);
  for (const TargetResult& r : both.targets) {
    if (r.key == "friction_angle") {
      EXPECT_TRUE(r.within);
    }
    if (r.key == "hoek_brown_mi") {
      EXPECT_FALSE(r.within);
      // φ within 2° of 45° puts μ within about ±0.16 of 1, m_i = 12 μ^0.6 within ±10 % of 12
      EXPECT_NEAR(r.error, 12.0 / 18.0 - 1, 0.1 * 12.0 / 18.0);
    }
  }
  const std::string all = lines_of(both.messages);
  EXPECT_THAT(all, HasSubstr("target hoek_brown_mi = 18 missed"));
}

// φ = 80° is beyond the model's reach (70.3° at the bound μ = 5): μ stops
// at its bound, named with the closest φ, and the other targets are met.
TEST(CalibrateSearch, AFrictionAngleOutOfReachFreezesMuAtItsBound) {
  MaterialFile m = material_with_targets(kTruth);
  m.macro.friction_angle = 80.0;
  CalibrationOptions o = options("phi_far", 1);
  o.max_tests = 60;
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_FALSE(res.converged);
  const std::string all = lines_of(res.messages);
  EXPECT_THAT(all, HasSubstr("target friction_angle = 80 is outside what the model reaches"));
  EXPECT_THAT(all, HasSubstr("mu at its bound 5"));
  for (const TargetResult& r : res.targets) EXPECT_EQ(r.within, r.key != "friction_angle") << r.key;
}

// A friction target needs a confinement calibrate sets itself and a μ to step.
TEST(CalibrateSearch, FrictionTargetOptionsAreCheckedBeforeAnyWork) {
  MaterialFile m = material_with_targets(kTruth);
  m.macro.friction_angle = 40.0;
  CalibrationOptions o = options("phi_bad", 1);
  o.set = {{"confinement_ratio", "0.2"}};
  EXPECT_THROW(
      {
        try {
          check_calibration(m, o);
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("--set confinement_ratio: calibrate sets the confined test's sigma_3 itself"));
          throw;
        }
      },
      InputError);
  o.set.clear();
  o.confinement_ratio = 0;
  EXPECT_THROW(check_calibration(m, o), InputError);
  o.confinement_ratio = 0.1;
  m.params.erase("mu");
  EXPECT_THROW(check_calibration(m, o), InputError);
  // the protocols it runs: the confined one last
  m.params = kTruth;
  const std::vector<std::string> protocols = calibration_protocols(check_calibration(m, o), m.macro);
  ASSERT_EQ(protocols.size(), 3u);
  EXPECT_THAT(protocols[2], HasSubstr("tests_lab/triaxial_2d.lua"));
}

// In 3D the virtual tests are on cylinders unless --set shape says otherwise; 2D sets no shape.
TEST(CalibrateSearch, ThreeDimensionalTestsAreOnCylindersByDefault) {
  MaterialFile m = material_with_targets(kTruth);
  m.params_3d = kTruth;
  CalibrationOptions o = options("shape", 1);
  EXPECT_FALSE(check_calibration(m, o).set.count("shape"));
  o.dim = 3;
  EXPECT_EQ(check_calibration(m, o).set.at("shape"), "cylinder");
  o.set["shape"] = "prism";
  EXPECT_EQ(check_calibration(m, o).set.at("shape"), "prism");
}

// A --set scoped "<test>:name" reaches that test alone and wins over the
// plain name there; a scope that names no test, or a test the targets do not
// run, is refused before any work.
TEST(CalibrateSearch, ScopedSetsReachTheirTestAlone) {
  const std::map<std::string, std::string> set = {{"n", "400"}, {"brazilian:n", "4500"}, {"compression:kappa", "0.02"}};
  using M = std::map<std::string, std::string>;
  EXPECT_EQ(test_sets(set, VirtualTest::brazilian), (M{{"n", "4500"}}));
  EXPECT_EQ(test_sets(set, VirtualTest::compression), (M{{"kappa", "0.02"}, {"n", "400"}}));
  EXPECT_EQ(test_sets(set, VirtualTest::tension), (M{{"n", "400"}}));
  MaterialFile m = material_with_targets(kTruth);  // sigma_t: compression and tension, no Brazilian test
  CalibrationOptions o = options("scoped", 1);
  o.set = {{"tension:n", "300"}};
  EXPECT_NO_THROW(check_calibration(m, o));
  const auto refused = [&](const std::map<std::string, std::string>& s, const std::string& why) {
    o.set = s;
    try {
      check_calibration(m, o);
      ADD_FAILURE() << "accepted --set " << s.begin()->first;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(why));
    }
  };
  refused({{"brazillian:n", "4500"}}, "'brazillian' is not a virtual test (compression, tension, brazilian, confined)");
  refused({{"brazilian:n", "4500"}}, "runs no brazilian test");
  refused({{"tension:", "1"}}, "expected <test>:name=value");
}

// In 2D a Brazilian test of moment-carrying bonds is on a lab-sized disc,
// 4,500 discs (D/d ≈ 66), unless a --set gives n; the plain law's, the other
// tests' and 3D's keep the protocol's.
TEST(CalibrateSearch, AnExtendedLawsBrazilianDiscIsLabSizedIn2D) {
  CalibrationOptions o;
  o.brazilian_protocol = data_dir() + "/tests_lab/brazilian_2d.lua";  // the shipped one, as check_calibration resolves it
  LawParams moments = kTruth;
  moments["kr"] = 1.0;
  moments["mr"] = 10.0;
  using M = std::map<std::string, std::string>;
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", moments, VirtualTest::brazilian), (M{{"n", "4500"}}));
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", kTruth, VirtualTest::brazilian), M{});
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", moments, VirtualTest::compression), M{});
  o.set = {{"brazilian:n", "2000"}};
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", moments, VirtualTest::brazilian), (M{{"n", "2000"}}));
  o.set = {{"n", "200"}};
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", moments, VirtualTest::brazilian), (M{{"n", "200"}}));
  o.set.clear();
  o.dim = 3;
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", moments, VirtualTest::brazilian), M{});
  o.dim = 2;
  o.brazilian_protocol = "my_brazilian.lua";  // a protocol of one's own keeps its own size
  EXPECT_EQ(virtual_test_sets(o, "cimne_bonded", moments, VirtualTest::brazilian), M{});
}

// Both tensile strengths given: R_n follows the direct one (the primary),
// the Brazilian one is reported beside it. Targets in the model's own ratio
// (1.2) are both met; a Brazilian target 1.5 × the direct one cannot be met
// with it (the model's ratio is 1.2): σt met, σt,BTS missed by 1.2/1.5 − 1 =
// −20 %, named, and the calibration is not converged. 3 tests a seed.
TEST(CalibrateSearch, BothTensileStrengthsTheDirectOneStepsRnTheOtherIsReported) {
  LawParams start = kTruth;
  start["rn"] = 1.5e4;
  start["rt"] = 3e4;
  MaterialFile m = material_with_targets(start);
  m.macro.sigma_t_brazilian = kBtsOverDirect * 9e6;
  CalibrationOptions o = options("both", 1);
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_EQ(res.tensile_primary, "sigma_t");
  EXPECT_TRUE(res.converged);
  // Every iteration runs compression and tension; the Brazilian test runs once, on the chosen parameters.
  EXPECT_EQ(res.virtual_tests, 2 * static_cast<int>(res.steps.size()) + 1);
  ASSERT_EQ(model.brazilian_params.size(), 1u);
  EXPECT_EQ(model.brazilian_params[0], res.steps.at(res.chosen_iteration).params);
  for (const CalibrationStep& s : res.steps)
    EXPECT_EQ(std::isfinite(s.measured.sigma_t_brazilian), s.iteration == res.chosen_iteration) << "iteration " << s.iteration;
  EXPECT_NEAR(res.targets.back().mean / (kBtsOverDirect * Model::sigma_t(res.steps.at(res.chosen_iteration).params)), 1.0,
              1e-12);
  EXPECT_NEAR(res.steps[1].params.at("rn") / 3e4, 1.0, 1e-9);  // 1.5e4 × 9e6 / (300 × 1.5e4)
  std::vector<std::string> keys;
  for (const TargetResult& r : res.targets) keys.push_back(r.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"E", "nu", "sigma_c", "sigma_t", "sigma_t_brazilian"}));

  m.macro.sigma_t_brazilian = 1.5 * 9e6;
  o.out_dir += "_off";
  const CalibrationResult off = calibrate(m, o, std::ref(model));
  EXPECT_FALSE(off.converged);
  EXPECT_NEAR(off.steps[1].params.at("rn") / 3e4, 1.0, 1e-9);  // still the direct one's step
  for (const TargetResult& r : off.targets) {
    if (r.key == "sigma_t") {
      EXPECT_TRUE(r.within);
    }
    if (r.key == "sigma_t_brazilian") {
      EXPECT_FALSE(r.within);
      EXPECT_NEAR(r.error, 1.2 / 1.5 - 1, 0.05 * 0.2);  // σt within 5 %: the ratio's error within 5 % of itself
    }
  }
  const std::string all = lines_of(off.messages);
  EXPECT_THAT(all, HasSubstr("target sigma_t_brazilian = 1.35e+07 missed"));
  EXPECT_THAT(all, HasSubstr("sigma_t_brazilian/sigma_t = 1.2 against the targets' 1.5"));
}

// The Brazilian test beside a direct σt runs once, after the iterations, and
// the budget keeps room for it: with 5 tests for 1 seed, two iterations of
// compression and tension (4 tests) leave one for it; a third iteration would not.
TEST(CalibrateSearch, TheTestRunOnceOnTheChosenIterationIsKeptInTheBudget) {
  LawParams start = kTruth;  // off by a factor of 2 in every group: iteration 0 meets nothing
  start["knc"] = start["knt"] = 1.2e11;
  start["kt"] = 0.5 * 1.2e11;
  start["rn"] = 1.5e4;
  MaterialFile m = material_with_targets(start);
  m.macro.sigma_t_brazilian = kBtsOverDirect * 9e6;
  CalibrationOptions o = options("budget_reported", 1);
  o.max_tests = 5;
  Model model;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  EXPECT_EQ(res.steps.size(), 2u);
  EXPECT_EQ(res.virtual_tests, 5);
  EXPECT_EQ(model.brazilian_params.size(), 1u);
}

// ν = 0.9 is no elastic ν: in the model it comes from R_T/R_n above 7.5, as
// sandstone's bonds break inside the modulus window. Each such iteration
// holds K_nc and K_T/K_nc and halves R_T/R_n; the σc/σt of 20 (beyond the
// model's 15.6 at R_T/R_n = 50) is then sought below the lowest R_T/R_n that
// read so, so E, ν and σt are met on an elastic iteration and σc is named out of reach.
TEST(CalibrateSearch, ANonElasticPoissonRatioLowersTheStrengthRatioAndHoldsTheStiffnesses) {
  LawParams start = kTruth;
  start["rt"] = 20 * start["rn"];
  MaterialFile m = material_with_targets(start);
  m.macro.sigma_c = 20 * m.macro.sigma_t;
  const CalibrationOptions o = options("inelastic", 1);
  Model model;
  model.inelastic_above_rt_rn = 7.5;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  const auto rt_rn = [](const LawParams& p) { return p.at("rt") / p.at("rn"); };
  double lowest_inelastic = INFINITY;
  for (size_t k = 0; k < res.steps.size(); ++k) {
    const LawParams& p = res.steps[k].params;
    if (rt_rn(p) > lowest_inelastic / 1.25 * (1 + 1e-12)) ADD_FAILURE() << "iteration " << k << " went back up to R_T/R_n " << rt_rn(p);
    if (rt_rn(p) <= 7.5 || k + 1 == res.steps.size()) continue;
    lowest_inelastic = std::min(lowest_inelastic, rt_rn(p));
    const LawParams& next = res.steps[k + 1].params;
    EXPECT_DOUBLE_EQ(next.at("knc"), p.at("knc")) << "iteration " << k;
    EXPECT_NEAR(next.at("kt") / next.at("knc"), p.at("kt") / p.at("knc"), 1e-12) << "iteration " << k;
    EXPECT_NEAR(rt_rn(next), 0.5 * rt_rn(p), 1e-9 * rt_rn(p)) << "iteration " << k;
  }
  EXPECT_LE(rt_rn(res.steps.at(res.chosen_iteration).params), 7.5);
  EXPECT_LT(res.steps.at(res.chosen_iteration).measured.nu, 0.5);
  for (const TargetResult& r : res.targets) EXPECT_EQ(r.within, r.key != "sigma_c") << r.key << " " << r.mean;
  const std::string all = lines_of(res.messages);
  EXPECT_THAT(all, HasSubstr("iteration 0: nu = 0.9 is no elastic Poisson's ratio"));
  EXPECT_THAT(all, HasSubstr("target sigma_c/sigma_t = 20 is outside what the model reaches"));
}

// The choice passes over an iterate whose ν reads no elastic ν even when its
// worst error is the smaller. R_T/R_n 9 reads ν 0.52 (0.27 off: 13.5 × the
// tolerance; E 40 % low: 8×; σc/σt 7.5 against the target's 20: σc 62.5 %
// low, 12.5×), then 4.5 (elastic, E and ν exact, σc/σt 5.74: σc 71 % low,
// 14.3×), and a budget of 4 tests ends it there.
TEST(CalibrateSearch, AnIterateWithNoElasticPoissonRatioIsNotChosen) {
  LawParams start = kTruth;
  start["rt"] = 9 * start["rn"];
  MaterialFile m = material_with_targets(start);
  m.macro.sigma_c = 20 * m.macro.sigma_t;
  CalibrationOptions o = options("inelastic_choice", 1);
  o.max_tests = 4;
  Model model;
  model.inelastic_above_rt_rn = 7.5;
  model.inelastic_nu = 0.52;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  ASSERT_EQ(res.steps.size(), 2u);
  const auto worst = [&](const Macro& x) {
    return std::max({std::abs(x.E / m.macro.E - 1) / o.tol_E, std::abs(x.nu - m.macro.nu) / o.tol_nu,
                     std::abs(x.sigma_c / m.macro.sigma_c - 1) / o.tol_sigma,
                     std::abs(x.sigma_t / m.macro.sigma_t - 1) / o.tol_sigma});
  };
  EXPECT_GE(res.steps[0].measured.nu, 0.5);
  EXPECT_LT(res.steps[1].measured.nu, 0.5);
  EXPECT_LT(worst(res.steps[0].measured), worst(res.steps[1].measured));  // the premise: by errors alone, 0 wins
  EXPECT_EQ(res.chosen_iteration, 1);
}

// A confined test that fails measures no friction: the friction target is
// left out (not measured, missed), no later iteration runs that test, and
// E, ν, σc and σt are met all the same. From the first guess off by 2 in R_n,
// so that a second iteration is needed.
TEST(CalibrateSearch, AFailedConfinedTestLeavesTheFrictionTargetOutAndTheRestGoesOn) {
  LawParams start = kTruth;
  start["rn"] = 1.5e4;
  start["rt"] = 1.5e4;
  MaterialFile m = material_with_targets(start);
  m.macro.friction_angle = 45.0;
  const CalibrationOptions o = options("confined_fails", 1);
  Model model;
  model.confined_fails = true;
  const CalibrationResult res = calibrate(m, o, std::ref(model));
  ASSERT_GE(res.steps.size(), 2u);
  EXPECT_EQ(model.confined_calls, 1);
  EXPECT_EQ(res.virtual_tests, 3 + 2 * (static_cast<int>(res.steps.size()) - 1));
  for (const TargetResult& r : res.targets) {
    EXPECT_EQ(r.within, r.key != "friction_angle") << r.key;
    if (r.key == "friction_angle") {
      EXPECT_TRUE(std::isnan(r.mean));
    }
  }
  EXPECT_FALSE(res.converged);
  const std::string all = lines_of(res.messages);
  EXPECT_THAT(all, HasSubstr("iteration 0: the confined test failed (the model's); friction_angle left out (not measured)"));
}

// The budget check counts the Brazilian test: 3 tests a seed with both tensile targets.
TEST(CalibrateSearch, TheBudgetCheckCountsEveryTestASeedRuns) {
  MaterialFile m = material_with_targets(kTruth);
  m.macro.sigma_t_brazilian = 1e7;
  CalibrationOptions o = options("budget3", 2);
  o.max_tests = 5;
  try {
    check_calibration(m, o);
    FAIL() << "a budget of 5 for 2 seeds of 3 tests was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--max-tests = 5, expected >= 6 (one compression, one tension and one brazilian per seed)"));
  }
}

TEST(CalibrateSearch, ProgressInsideAnIterationCountsRunsAndEstimatesTheRest) {
  // 3 of 6 runs done in 30 s: 10 s a run, 3 to go, ETA 30 s.
  EXPECT_EQ(iteration_progress(3, 6, "seed 2 compression", 11.2, 30.0),
            "     [3/6] seed 2 compression done in 11.2 s, ETA 30 s");
  // 1 of 6 in 40 s: 5 to go, 200 s = 3 min.
  EXPECT_THAT(iteration_progress(1, 6, "seed 1 tension", 40.0, 40.0), HasSubstr("[1/6] seed 1 tension done in 40 s, ETA 3 min"));
  EXPECT_THAT(iteration_progress(6, 6, "seed 3 tension", 9.0, 60.0), ::testing::Not(HasSubstr("ETA")));
}

}  // namespace
}  // namespace demlab
