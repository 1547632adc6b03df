// Relations over a set of runs: synthetic run properties built to obey known
// relations are fitted back to their coefficients, and the analytic
// relations of the monograph come out exact on data that satisfies them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/core/error.hpp"
#include "reports/relations.hpp"

namespace demlab {
namespace {

RunProperties run(TestKind test, double kt, double nu, double E, double peak, double rt = 1e5, int dim = 2) {
  RunProperties r;
  r.source = cat(test_name(test), "_kt", kt, "_rt", rt, ".h5");
  r.dim = dim;
  r.test = test;
  r.law = "cimne_bonded";  // the groups read the parameters by their role in the law
  r.params = {{"knc", 1e10}, {"knt", 0.8e10}, {"kt", kt}, {"rn", 1e4}, {"rt", rt}, {"mu", 0.5}};
  r.mean_radius = 1e-3;
  r.E = E;
  r.nu = nu;
  r.peak_stress = peak;
  return r;
}

const Relation& find(const RelationStudy& s, const std::string& id) {
  for (const Relation& r : s.relations)
    if (r.id == id) return r;
  throw std::runtime_error("no relation " + id);
}

const AnalyticCheck& check(const RelationStudy& s, const std::string& eq) {
  for (const AnalyticCheck& a : s.analytic)
    if (a.eq == eq) return a;
  throw std::runtime_error("no eq " + eq);
}

TEST(Relations, FitsRecoverKnownCoefficientsWithNoise) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<RunProperties> runs;
  for (int i = 0; i < 20; ++i) {
    const double x = 0.1 + 0.15 * i;                                 // K_T/K_nc
    const double nu = 1.0 / (2.0 + 3.0 * x) + 0.002 * noise(rng);    // eq. 107 with a1 = 2, a2 = 3
    const double e_kn = 0.95 - 1.7 * nu + 0.003 * noise(rng);        // eq. 95: E/K_nc = −a_c ν + b_c
    runs.push_back(run(TestKind::compression, x * 1e10, nu, e_kn * 1e10, 5e6));
  }
  const RelationStudy s = study_relations(runs);
  EXPECT_EQ(s.compression_runs, 20u);
  const Relation& hyp = find(s, "nu_vs_KT_Kn.compression");
  ASSERT_TRUE(hyp.fitted) << hyp.skipped;
  EXPECT_EQ(hyp.fit.model, FitModel::hyperbola);
  EXPECT_NEAR(hyp.fit.coefficient("a1"), 2.0, 0.1);
  EXPECT_NEAR(hyp.fit.coefficient("a2"), 3.0, 0.2);
  const Relation& lin = find(s, "E_Kn_vs_nu.compression");
  ASSERT_TRUE(lin.fitted);
  EXPECT_NEAR(lin.fit.coefficient("c1"), -1.7, 0.05);
  EXPECT_NEAR(lin.fit.coefficient("c0"), 0.95, 0.02);
  EXPECT_EQ(lin.fit.residuals.size(), 20u);
  // K_n R/R_n is the same in every run: that relation cannot be fitted, and says why.
  const Relation& flat = find(s, "strength_vs_KnR_Rn.compression");
  EXPECT_FALSE(flat.fitted);
  EXPECT_NE(flat.skipped.find("does not vary"), std::string::npos) << flat.skipped;
}

TEST(Relations, StrengthPlateauAndAnalyticRelationsOnPairs) {
  // Pairs obeying eq. 91 and 92 exactly: σc R/R_n = E_c/K_nc, σt R/R_n = E_c/K_nc − E_t/K_nt,
  // with strength rising with R_T/R_n up to a plateau.
  std::vector<RunProperties> runs;
  const double R = 1e-3, rn = 1e4;
  for (int i = 0; i < 12; ++i) {
    const double rt_rn = 0.5 + 0.5 * i;
    const double sc_n = 0.2 + 0.3 * std::min(rt_rn, 3.0);  // σc R/R_n, plateau at 1.1
    const double Ec = sc_n * 1e10;                         // eq. 91
    const double st_n = 0.25 * sc_n;
    const double Et = (sc_n - st_n) * 0.8e10;              // eq. 92 with K_nt = 0.8e10
    runs.push_back(run(TestKind::compression, 5e9, 0.2, Ec, sc_n * rn / R, rt_rn * rn));
    runs.push_back(run(TestKind::tension, 5e9, 0.2, Et, st_n * rn / R, rt_rn * rn));
  }
  runs.push_back(run(TestKind::compression, 5e9, 0.2, 1e9, 1e6, 1e5, 3));  // another dimension: left out
  const RelationStudy s = study_relations(runs);
  EXPECT_EQ(s.pairs, 12u);
  ASSERT_FALSE(s.notes.empty());
  EXPECT_NE(s.notes[0].find("dim 3"), std::string::npos);

  const Relation& sc = find(s, "strength_vs_RT_Rn.compression");
  ASSERT_TRUE(sc.fitted);
  ASSERT_EQ(sc.fit.model, FitModel::two_regime) << sc.fit.selection;
  EXPECT_NEAR(sc.fit.coefficient("x_b"), 3.0, 1e-6);
  EXPECT_NEAR(sc.fit.derived[0].second, 1.1, 1e-9);

  EXPECT_NEAR(check(s, "91").max_abs_rel_error, 0.0, 1e-12);
  EXPECT_NEAR(check(s, "92").max_abs_rel_error, 0.0, 1e-12);
  EXPECT_NEAR(check(s, "93").max_abs_rel_error, 0.0, 1e-12);
  EXPECT_EQ(check(s, "92").simulated.size(), 12u);
  // σc/σt = 4 everywhere: the pair relation is flat.
  const Relation& ratio = find(s, "sc_st_vs_RT_Rn.pair");
  for (double y : ratio.y) EXPECT_NEAR(y, 4.0, 1e-12);
  // eq. 91's values are drawn on the strength figure.
  const Relation& skn = find(s, "strength_vs_KnR_Rn.compression");
  ASSERT_EQ(skn.overlays.size(), 1u);
  EXPECT_EQ(skn.overlays[0].label, "eq. 91");
  EXPECT_EQ(skn.overlays[0].x.size(), skn.overlays[0].y.size());
}

TEST(Relations, GroupsAreDimensionAware) {
  RunProperties r2 = run(TestKind::compression, 5e9, 0.2, 8e9, 2e7);
  const RunGroups g2 = groups_of(r2);
  EXPECT_DOUBLE_EQ(g2.stiffness, 0.8);                 // E/K_nc
  EXPECT_DOUBLE_EQ(g2.strength, 2e7 * 1e-3 / 1e4);     // σ R/R_n
  EXPECT_DOUBLE_EQ(g2.kn_r_rn, 1e10 * 1e-3 / 1e4);
  RunProperties r3 = r2;
  r3.dim = 3;
  const RunGroups g3 = groups_of(r3);
  EXPECT_DOUBLE_EQ(g3.stiffness, 0.8 * 1e-3);          // E R/K_nc
  EXPECT_DOUBLE_EQ(g3.strength, 2e7 * 1e-6 / 1e4);     // σ R²/R_n
  RunProperties t = r2;
  t.test = TestKind::tension;
  EXPECT_DOUBLE_EQ(groups_of(t).stiffness, 1.0);       // E/K_nt with K_nt = 0.8e10
}

// A sweep over kr and R_T/R_n at once, built so that σc/σt rises with kr
// exactly and does not follow R_T/R_n at all, and ν falls with kr: the
// influence table must say so with Spearman ρ of +1, −1 and 0 (worked out
// by hand for the R_T/R_n ranks below), and each output gets a log-scale
// scatter against kr.
TEST(Relations, InfluenceNamesTheGroupThatDrivesEachOutput) {
  const double kr[] = {0.1, 0.3, 1.0, 3.0, 10.0};
  const double rt[] = {3e4, 1e5, 5e4, 2e4, 4e4};  // ranks 1 4 3 0 2 against kr's 0 1 2 3 4
  std::vector<RunProperties> runs;
  for (int i = 0; i < 5; ++i) {
    RunProperties c = run(TestKind::compression, 3e9, 0.3 - 0.02 * i, 5e9, 1e7 * (2 + i), rt[i]);
    RunProperties t = run(TestKind::tension, 3e9, 0.2, 5e9, 1e6, rt[i]);
    for (RunProperties* r : {&c, &t}) r->params["kr"] = kr[i], r->params["mr"] = 10.0, r->source += cat("_kr", kr[i]);
    runs.push_back(c);
    runs.push_back(t);
  }
  const RelationStudy s = study_relations(runs);
  ASSERT_EQ(s.pairs, 5u);
  auto rho = [&](const std::string& g, const std::string& o) {
    for (const GroupInfluence& e : s.influence)
      if (e.group == g && e.output == o) return e.rho;
    throw std::runtime_error("no influence " + g + " on " + o);
  };
  EXPECT_NEAR(rho("kr", "σc/σt"), 1.0, 1e-12);
  EXPECT_NEAR(rho("kr", "ν"), -1.0, 1e-12);
  // Σd² over the rank differences (1,3,1,−3,−2) = 24: ρ = 1 − 6·24/(5·24) = −0.2.
  EXPECT_NEAR(rho("R_T/R_n", "σc/σt"), -0.2, 1e-12);
  EXPECT_THROW(rho("mr", "σc/σt"), std::runtime_error);  // mr does not vary: not a group of this set
  EXPECT_THROW(rho("K_T/K_nc", "σc/σt"), std::runtime_error);
  const Relation& r = find(s, "sc_st_vs_kr.pair");
  EXPECT_TRUE(r.logx);
  EXPECT_FALSE(r.fitted);
  EXPECT_EQ(r.x.size(), 5u);
  EXPECT_NEAR(r.y.back(), 6e7 / 1e6, 1e-9);
}

// The interaction range is no strength extension the calibrator switches
// on, but an optional law parameter a sweep varies like one: σc/σt rising
// with it gets ρ = +1 and its own scatter; the unvaried kr is no row.
TEST(Relations, InfluenceCoversEveryVariedOptionalParameter) {
  const double range[] = {1.0, 1.1, 1.2, 1.3, 1.4};
  std::vector<RunProperties> runs;
  for (int i = 0; i < 5; ++i) {
    RunProperties c = run(TestKind::compression, 3e9, 0.3, 5e9, 1e7 * (2 + i), 4e4);
    RunProperties t = run(TestKind::tension, 3e9, 0.2, 5e9, 1e6, 4e4);
    for (RunProperties* r : {&c, &t}) r->params["range"] = range[i], r->params["kr"] = 0.0, r->source += cat("_g", i);
    runs.push_back(c);
    runs.push_back(t);
  }
  const RelationStudy s = study_relations(runs);
  bool found = false;
  for (const GroupInfluence& e : s.influence) {
    EXPECT_NE(e.group, "kr");
    if (e.group != "range" || e.output != "σc/σt") continue;
    found = true;
    EXPECT_NEAR(e.rho, 1.0, 1e-12);
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(find(s, "sc_st_vs_range.pair").x.size(), 5u);
  EXPECT_FALSE(find(s, "sc_st_vs_range.pair").logx);  // 1-1.4: no decades to spread
}

TEST(Relations, SpearmanByHand) {
  EXPECT_NEAR(spearman_rho({1, 2, 3, 4, 5}, {1, 4, 9, 16, 25}), 1.0, 1e-15);
  EXPECT_NEAR(spearman_rho({1, 2, 3, 4, 5}, {2, 1, 4, 3, 5}), 0.8, 1e-12);  // 1 − 6·4/(5·24)
  // Ties take the mean rank: y ranks (0.5, 0.5, 2), x ranks (0, 1, 2): Pearson of those = √3/2.
  EXPECT_NEAR(spearman_rho({1, 2, 3}, {7, 7, 9}), std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(spearman_rho({1, 2}, {1, 2})));
  EXPECT_TRUE(std::isnan(spearman_rho({1, 1, 1}, {1, 2, 3})));
}

}  // namespace
}  // namespace demlab

namespace demlab {
namespace {

// Flags by hand: eq. 97, E_c/K_nc = (1 − 2ν_c) σc R/R_n, holds within 25 % or
// not, on compression runs with ν_c = 0.2 (inside its validity 0 ≤ ν < 1/2);
// eq. 91 (ν → 0) on the same runs lies outside its validity ν ≤ 0.05.
TEST(Relations, AnalyticErrorsBeyondToleranceAreFlagged) {
  const double R = 1e-3, rn = 1e4, knc = 1e10;
  auto runs_with = [&](double strength_group) {  // σc R/R_n; E_c/K_nc = 1
    std::vector<RunProperties> runs;
    for (int i = 0; i < 3; ++i) runs.push_back(run(TestKind::compression, (2 + i) * 1e9, 0.2, knc, strength_group * rn / R));
    return runs;
  };
  // σc R/R_n = 1: analytic 0.6 against 1, error 40 %: inside its validity, so it does not hold.
  const RelationStudy bad = study_relations(runs_with(1.0));
  EXPECT_NEAR(check(bad, "97").mean_abs_rel_error, 0.4, 1e-12);
  EXPECT_EQ(check(bad, "97").outside_validity, 0u);
  EXPECT_EQ(check(bad, "97").flag, AnalyticFlag::does_not_hold);
  // eq. 91: σc R/R_n = 1 against E_c/K_nc = 1: exact, so not flagged though ν = 0.2 > 0.05.
  EXPECT_NEAR(check(bad, "91").mean_abs_rel_error, 0.0, 1e-12);
  EXPECT_EQ(check(bad, "91").outside_validity, 3u);
  EXPECT_EQ(check(bad, "91").flag, AnalyticFlag::ok);
  // σc R/R_n = 1.5: eq. 97 gives 0.9 against 1 (10 %): holds; eq. 91 gives 1.5 (50 %), beyond its validity.
  const RelationStudy good = study_relations(runs_with(1.5));
  EXPECT_NEAR(check(good, "97").mean_abs_rel_error, 0.1, 1e-12);
  EXPECT_EQ(check(good, "97").flag, AnalyticFlag::ok);
  EXPECT_NEAR(check(good, "91").mean_abs_rel_error, 0.5, 1e-12);
  EXPECT_EQ(check(good, "91").flag, AnalyticFlag::outside_validity);
  EXPECT_EQ(check(good, "91").validity, "ν → 0: ν_c ≤ 0.05");
}

// Two points fix any line (R² = 1): a relation of 2 runs is not fitted.
TEST(Relations, FewerThanThreePointsAreNotFitted) {
  const RelationStudy s = study_relations({run(TestKind::compression, 2e9, 0.3, 5e9, 2e7), run(TestKind::compression, 4e9, 0.2, 6e9, 2e7)});
  const Relation& lin = find(s, "E_Kn_vs_nu.compression");
  EXPECT_EQ(lin.x.size(), 2u);
  EXPECT_FALSE(lin.fitted);
  EXPECT_FALSE(lin.drawn());
  EXPECT_EQ(lin.skipped, "2 point(s): a fit needs at least 3");
}

}  // namespace
}  // namespace demlab
