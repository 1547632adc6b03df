// Extraction on synthetic curves with known E', ν' and peaks returns them to
// round-off; the plane-strain conversion matches hand-computed values; bad
// runs give InputError naming the run and what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/core/error.hpp"
#include "reports/extract.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab {
namespace {

using testing::make_synthetic_run;
using testing::SyntheticCurve;

void expect_message(const RunRecord& run, const std::string& part, const ExtractOptions& opt = {}) {
  try {
    extract(run, opt);
    FAIL() << "expected InputError containing '" << part << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(run.source), std::string::npos) << e.what();
  }
}

// The threshold: 1 % of the initial bonds, but at least one bond; rows
// marked NaN are not used.
TEST(Extract, FirstSignificantFailureIsOnePercentOfTheBondsAndAtLeastOne) {
  const ExtractOptions opt;
  EXPECT_EQ(significant_failure_threshold(50, opt), 1.0);    // 0.5 bonds: one
  EXPECT_EQ(significant_failure_threshold(1200, opt), 12.0);
  const std::vector<double> broken = {0, 3, NAN, 12, 20};
  EXPECT_EQ(first_significant_failure(broken, 1200, opt), std::optional<std::size_t>(3));
  EXPECT_EQ(first_significant_failure(broken, 300, opt), std::optional<std::size_t>(1));
  EXPECT_EQ(first_significant_failure({0, NAN, 20}, 1200, opt), std::optional<std::size_t>(2));
  EXPECT_FALSE(first_significant_failure(broken, 5000, opt).has_value());
}

TEST(PlaneStrain, HandComputedValues) {
  // ν' = 0.25: ν = 0.25/1.25 = 0.2, E = E'(1 − 0.04) = 0.96 E'.
  ElasticConstants c = plane_strain_to_true(10e9, 0.25);
  EXPECT_NEAR(c.nu, 0.2, 1e-15);
  EXPECT_NEAR(c.E, 9.6e9, 1e-5);
  // ν' = 1/3: ν = 0.25, E = E'(1 + 2ν')/(1 + ν')² = E' (5/3)/(16/9) = 0.9375 E'.
  c = plane_strain_to_true(8e9, 1.0 / 3.0);
  EXPECT_NEAR(c.nu, 0.25, 1e-15);
  EXPECT_NEAR(c.E, 7.5e9, 1e-5);
  // And back: E' = E/(1 − ν²), ν' = ν/(1 − ν).
  EXPECT_NEAR(7.5e9 / (1 - 0.25 * 0.25), 8e9, 1e-5);
  EXPECT_NEAR(0.25 / (1 - 0.25), 1.0 / 3.0, 1e-15);
}

TEST(Extract, CompressionCurve2D) {
  SyntheticCurve c;
  const RunRecord run = make_synthetic_run(c);
  const RunProperties p = extract(run);
  EXPECT_EQ(p.test, TestKind::compression);
  EXPECT_FALSE(p.test_inferred);
  EXPECT_NEAR(p.E_prime, c.E_prime, 1e-9 * c.E_prime);
  EXPECT_NEAR(p.nu_prime, c.nu_prime, 1e-10);
  EXPECT_NEAR(p.stress_fit.r2, 1.0, 1e-12);
  EXPECT_NEAR(p.nu, 0.2, 1e-10);
  EXPECT_NEAR(p.E, 0.96 * c.E_prime, 1e-9 * c.E_prime);
  EXPECT_NE(p.conversion.find("plane strain"), std::string::npos);
  EXPECT_NEAR(p.peak_stress, testing::synthetic_peak(c), 1e-9 * c.peak);
  EXPECT_NEAR(p.sigma_c(), p.peak_stress, 0.0);
  EXPECT_TRUE(std::isnan(p.sigma_t()));
  const auto& eps = run.series.at("strain_axial");
  EXPECT_LT(p.strain_at_peak, 0.0);  // compression negative
  EXPECT_DOUBLE_EQ(p.strain_at_peak, eps[p.peak_index]);
  // The first significant failure: the first record past the elastic limit.
  ASSERT_TRUE(p.has_elastic_limit);
  EXPECT_EQ(p.elastic_limit_index, static_cast<std::size_t>(c.records_to_limit + 1));
  EXPECT_DOUBLE_EQ(p.elastic_limit_strain, eps[p.elastic_limit_index]);
  EXPECT_DOUBLE_EQ(p.elastic_limit_stress, -run.series.at("stress_axial")[p.elastic_limit_index]);
  EXPECT_NE(p.window_method.find("bond failure"), std::string::npos);
  EXPECT_DOUBLE_EQ(p.params.at("knc"), 1e10);
  EXPECT_DOUBLE_EQ(p.mean_radius, 1e-3);
}

TEST(Extract, TensionCurve3DIsDirect) {
  SyntheticCurve c;
  c.dim = 3;
  c.test = "tension";
  c.E_prime = 35e9;
  c.nu_prime = 0.21;
  c.peak = 4e6;
  const RunProperties p = extract(make_synthetic_run(c));
  EXPECT_EQ(p.test, TestKind::tension);
  EXPECT_NEAR(p.E, 35e9, 1e-9 * 35e9);
  EXPECT_NEAR(p.nu, 0.21, 1e-10);
  EXPECT_EQ(p.E, p.E_prime);
  EXPECT_NE(p.conversion.find("3D"), std::string::npos);
  EXPECT_NEAR(p.sigma_t(), testing::synthetic_peak(c), 1e-9 * c.peak);
  EXPECT_GT(p.strain_at_peak, 0.0);
}

TEST(Extract, ToeIsTrimmedAndStressWindowIsExactToo) {
  SyntheticCurve c;
  c.toe = true;
  const RunRecord run = make_synthetic_run(c);
  const RunProperties a = extract(run);
  EXPECT_NEAR(a.E_prime, c.E_prime, 1e-9 * c.E_prime);
  ExtractOptions stress;
  stress.window = ExtractOptions::Window::stress;
  const RunProperties b = extract(run, stress);
  EXPECT_NE(b.window_method.find("stress window"), std::string::npos);
  EXPECT_NEAR(b.E_prime, c.E_prime, 1e-9 * c.E_prime);
  EXPECT_NEAR(b.nu_prime, c.nu_prime, 1e-10);
  // Without bond series the automatic choice falls back to the stress window, and says so.
  RunRecord nobonds = run;
  for (const char* s : {"bonds_intact", "broken_tension", "broken_shear"}) nobonds.series.erase(s);
  const RunProperties d = extract(nobonds);
  EXPECT_NEAR(d.E_prime, c.E_prime, 1e-9 * c.E_prime);
  EXPECT_FALSE(d.has_elastic_limit);
  ASSERT_FALSE(d.notes.empty());
  EXPECT_NE(d.notes.back().find("stress window"), std::string::npos);
}

TEST(Extract, InfersTheTestFromTheStrainSign) {
  SyntheticCurve c;
  c.test = "";
  const RunProperties p = extract(make_synthetic_run(c));
  EXPECT_EQ(p.test, TestKind::compression);
  EXPECT_TRUE(p.test_inferred);
}

TEST(Extract, BadRunsAreClearInputErrors) {
  const RunRecord good = make_synthetic_run(SyntheticCurve{});
  RunRecord r = good;
  r.text["status"] = "incomplete";
  r.text["error"] = "protocol.lua:12: boom";
  expect_message(r, "status is 'incomplete' (protocol.lua:12: boom)");

  r = good;
  r.series.erase("strain_lateral");
  expect_message(r, "series 'strain_lateral' is missing");

  r = good;
  r.series["stress_axial"].pop_back();
  expect_message(r, "series 'stress_axial' has");

  r = good;
  r.number.erase("dim");
  expect_message(r, "attribute 'dim' is missing");

  r = good;
  r.text["test"] = "shear";
  expect_message(r, "attribute 'test' is 'shear'");

  // No linear part: a curve that is all noise.
  r = good;
  auto& sig = r.series["stress_axial"];
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(1e6, 2e6);
  for (double& v : sig) v = -noise(rng);
  expect_message(r, "no linear part");

  // Stress of the wrong sign for the test.
  r = good;
  for (double& v : r.series["stress_axial"]) v = std::abs(v);
  expect_message(r, "never becomes negative");

  // Too few records before failure when the window must be the bond one.
  SyntheticCurve early;
  early.records_to_limit = 3;
  ExtractOptions opt;
  opt.window = ExtractOptions::Window::before_failure;
  expect_message(make_synthetic_run(early), "no linear part before the first significant bond failure", opt);
}

// A curve with no linear part (noise below the peak) still has its peak: the
// strength alone is extracted on request, the largest |σ| of the records.
TEST(Extract, StrengthOnlyKeepsThePeakOfACurveWithNoLinearPart) {
  SyntheticCurve c;
  c.test = "tension";
  RunRecord r = make_synthetic_run(c);
  auto& sig = r.series["stress_axial"];
  const std::size_t peak_at = sig.size() / 2;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(1e6, 2e6);
  for (double& v : sig) v = noise(rng);
  sig[peak_at] = 7.5e6;
  EXPECT_THROW(extract(r), InputError);
  ExtractOptions opt;
  opt.strength_only = true;
  const RunProperties p = extract(r, opt);
  EXPECT_EQ(p.peak_stress, 7.5e6);
  EXPECT_EQ(p.peak_index, peak_at);
  EXPECT_EQ(p.strain_at_peak, r.series["strain_axial"][peak_at]);
  EXPECT_EQ(p.E_prime, 0.0);  // not looked for
}

}  // namespace
}  // namespace demlab
