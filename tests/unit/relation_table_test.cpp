// The relation-table first guess: a results.csv written here from exact
// linear laws in x = ln(K_T/K_nc), y = ln(R_T/R_n) (the model the table
// fits) must be fitted back to those coefficients and inverted to the
// parameters that produce a chosen target, worked out by hand below.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "study/relation_table.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

constexpr double R = 1e-3;
// ν = 0.3 − 0.1 x, E/K_nc = 0.5 + 0.1 x, ln(σc/σt) = 1 + 0.2 y − 0.05 x, σt R/R_n = 0.4 + 0.03 y + 0.01 x.
double nu_of(double x) { return 0.3 - 0.1 * x; }
double ek_of(double x) { return 0.5 + 0.1 * x; }
double lr_of(double x, double y) { return 1.0 + 0.2 * y - 0.05 * x; }
double s_of(double x, double y) { return 0.4 + 0.03 * y + 0.01 * x; }

fs::path write_table(const std::string& name, int rows, bool one_failed = false) {
  const fs::path p = fs::temp_directory_path() / ("demlab_reltab_" + std::to_string(::getpid()) + "_" + name + ".csv");
  std::ofstream f(p);
  f.precision(17);
  f << "sample,kt_knc,rt_rn,knc,knt,kt,rn,rt,mu,compression.ok,compression.E,compression.nu,compression.peak,"
       "tension.ok,tension.peak\n";
  for (int k = 0; k < rows; ++k) {
    const double x = -2.5 + 2.5 * ((k * 7) % rows) / (rows - 1.0), y = -0.7 + 3.0 * k / (rows - 1.0);
    const double knc = 1e10 * (1 + 0.1 * k), rn = 2e4 * (1 + 0.05 * k);
    const double st = s_of(x, y) * rn / R, sc = st * std::exp(lr_of(x, y));
    const bool ok = !(one_failed && k == 3);
    f << k << "," << std::exp(x) << "," << std::exp(y) << "," << knc << "," << knc << "," << std::exp(x) * knc << ","
      << rn << "," << std::exp(y) * rn << ",0.5," << ok << "," << (ok ? ek_of(x) * knc : NAN) << "," << nu_of(x)
      << "," << -sc << "," << ok << "," << st << "\n";
  }
  return p;
}

TEST(RelationTable, FitsTheLawsItWasWrittenFrom) {
  const RelationTable t = load_relation_table(write_table("exact", 12, true).string(), R, "cimne_bonded");
  EXPECT_EQ(t.rows, 11);  // the failed row is left out
  EXPECT_NEAR(t.a[0], 0.3, 1e-9);
  EXPECT_NEAR(t.a[1], -0.1, 1e-9);
  EXPECT_NEAR(t.b[1], 0.1, 1e-9);
  EXPECT_NEAR(t.c[1], 0.2, 1e-9);
  EXPECT_NEAR(t.c[2], -0.05, 1e-9);
  EXPECT_NEAR(t.d[0], 0.4, 1e-9);
  // mu is held at 0.5 over the rows, and K_nc = K_nt: the values the relations were measured at.
  EXPECT_EQ(t.fixed, (LawParams{{"mu", 0.5}}));
  EXPECT_EQ(t.knc_knt, 1.0);
}

TEST(RelationTable, FirstGuessInvertsToTheTarget) {
  const RelationTable t = load_relation_table(write_table("invert", 12).string(), R, "cimne_bonded");
  // Target made by hand at x = −1, y = 1: ν = 0.4, E = 0.4 · 3e10, σt = 0.42 · 5e4 / R, σc/σt = e^1.25.
  MaterialFile m;
  m.law = "cimne_bonded";
  m.reference_radius = R;
  m.macro.nu = 0.4;
  m.macro.E = 0.4 * 3e10;
  m.macro.sigma_t = 0.42 * 5e4 / R;
  m.macro.sigma_c = m.macro.sigma_t * std::exp(1.25);
  const FirstGuess g = first_guess(t, m, {{"knc", 2.0}, {"knt", 1.0}, {"mu", 0.6}});
  EXPECT_NEAR(g.kt_knc, std::exp(-1.0), 1e-9);
  EXPECT_NEAR(g.rt_rn, std::exp(1.0), 1e-9);
  EXPECT_NEAR(g.params.at("knc"), 3e10, 1e-3 * 3e10 * 1e-6);
  EXPECT_NEAR(g.params.at("knt"), 1.5e10, 1e-6 * 1.5e10);  // K_nc/K_nt = 2 kept from the start
  EXPECT_NEAR(g.params.at("rn"), 5e4, 1e-6 * 5e4);
  EXPECT_NEAR(g.params.at("rt"), std::exp(1.0) * 5e4, 1e-6 * 5e4);
  EXPECT_EQ(g.params.at("mu"), 0.6);
  EXPECT_FALSE(g.clamped_kt);
  // ν = 0.6 would need x = −3, outside the table's [−2.5, 0]: clamped at the edge, and said so.
  m.macro.nu = 0.6;
  const FirstGuess edge = first_guess(t, m, {{"knc", 1.0}, {"knt", 1.0}});
  EXPECT_TRUE(edge.clamped_kt);
  EXPECT_NEAR(edge.kt_knc, std::exp(-2.5), 1e-9);
}

// A sweep that also varied the strength extension: each relation gains a term in ln kr and ln mr.
// ν −0.02 ln kr, E/K_nc +0.03 ln kr, ln(σc/σt) +0.3 ln kr +0.1 ln mr, σt R/R_n −0.01 ln mr.
fs::path write_extended_table(const std::string& name, int rows) {
  const fs::path p = fs::temp_directory_path() / ("demlab_reltab_" + std::to_string(::getpid()) + "_" + name + ".csv");
  std::ofstream f(p);
  f.precision(17);
  f << "sample,knc,knt,kt,rn,rt,kr,mr,compression.ok,compression.E,compression.nu,compression.peak,tension.ok,"
       "tension.peak\n";
  for (int k = 0; k < rows; ++k) {
    const double x = -2.5 + 2.5 * ((k * 7) % rows) / (rows - 1.0), y = -0.7 + 3.0 * k / (rows - 1.0);
    const double a = -1.0 + 2.0 * ((k * 5) % rows) / (rows - 1.0), b = 3.0 * ((k * 3) % rows) / (rows - 1.0);
    const double knc = 1e10, rn = 2e4;
    const double st = (s_of(x, y) - 0.01 * b) * rn / R, sc = st * std::exp(lr_of(x, y) + 0.3 * a + 0.1 * b);
    f << k << "," << knc << "," << knc << "," << std::exp(x) * knc << "," << rn << "," << std::exp(y) * rn << ","
      << std::exp(a) << "," << std::exp(b) << ",1," << (ek_of(x) + 0.03 * a) * knc << "," << nu_of(x) - 0.02 * a
      << "," << -sc << ",1," << st << "\n";
  }
  return p;
}

TEST(RelationTable, ASweepOverTheExtensionFitsItsTerms) {
  const RelationTable t = load_relation_table(write_extended_table("ext", 16).string(), R, "cimne_bonded");
  ASSERT_EQ(t.extension, (std::vector<std::string>{"kr", "mr"}));  // cimne_bonded's schema order
  EXPECT_NEAR(t.a[2], -0.02, 1e-9);
  EXPECT_NEAR(t.a[3], 0.0, 1e-9);
  EXPECT_NEAR(t.b[2], 0.03, 1e-9);
  EXPECT_NEAR(t.c[3], 0.3, 1e-9);
  EXPECT_NEAR(t.c[4], 0.1, 1e-9);
  EXPECT_NEAR(t.d[4], -0.01, 1e-9);
  // The guess at kr = e^0.5, mr = e^1 for targets made by hand at x = −1, y = 1:
  // ν = 0.4 − 0.01, E/K_nc = 0.4 + 0.015, ln(σc/σt) = 1.25 + 0.15 + 0.1, σt R/R_n = 0.42 − 0.01.
  MaterialFile m;
  m.law = "cimne_bonded";
  m.reference_radius = R;
  m.macro.nu = 0.39;
  m.macro.E = 0.415 * 3e10;
  m.macro.sigma_t = 0.41 * 5e4 / R;
  m.macro.sigma_c = m.macro.sigma_t * std::exp(1.5);
  const FirstGuess g = first_guess(t, m, {{"knc", 1.0}, {"knt", 1.0}, {"kr", std::exp(0.5)}, {"mr", std::exp(1.0)}});
  EXPECT_NEAR(g.kt_knc, std::exp(-1.0), 1e-9);
  EXPECT_NEAR(g.rt_rn, std::exp(1.0), 1e-9);
  EXPECT_NEAR(g.params.at("knc"), 3e10, 1e-6 * 3e10);
  EXPECT_NEAR(g.params.at("rn"), 5e4, 1e-6 * 5e4);
  EXPECT_EQ(g.params.at("kr"), std::exp(0.5));  // the extension's values are the start's
  // Without the extension's values the guess cannot be made, and says which.
  EXPECT_THAT([&] { first_guess(t, m, {{"knc", 1.0}, {"knt", 1.0}}); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("swept over 'kr'")));
  double ratio_max = 0;  // by hand over the rows written above
  for (int k = 0; k < 16; ++k) {
    const double x = -2.5 + 2.5 * ((k * 7) % 16) / 15.0, y = -0.7 + 3.0 * k / 15.0;
    const double a = -1.0 + 2.0 * ((k * 5) % 16) / 15.0, b = 3.0 * ((k * 3) % 16) / 15.0;
    ratio_max = std::max(ratio_max, std::exp(lr_of(x, y) + 0.3 * a + 0.1 * b));
  }
  EXPECT_NEAR(t.ratio_max, ratio_max, 1e-9 * ratio_max);
}

// An atlas-sized table (50 samples × 3 packings) over x, y, z = ln(K_nc R/R_n)
// and μ, written from exact polynomials of known degree: from 100 rows each
// relation takes the lowest degree that fits (cross-validated), the groups z
// and μ enter because the rows vary them, and the first guess inverts all of
// them together to the parameters that made a target by hand.
//   ν        = 0.2 − 0.06 x − 0.005 x² − 0.001 x³ + 0.004 (z − 7) − 0.03 μ   (falls over the whole x range)
//   E/K_nc   = 0.6 + 0.12 x + 0.01 x² − 0.01 (z − 7) + 0.05 μ
// (the elastic relations depend on z, and z on the K_nc they give: the guess solves them together)
//   ln(σc/σt) = 1 + 0.3 y − 0.04 y² − 0.05 x + 0.02 z + 0.1 μ
//   σt R/R_n = 0.3 + 0.02 y + 0.01 x − 0.015 z + 0.001 z²
double nu3(double x, double z, double mu) {
  return 0.2 - 0.06 * x - 0.005 * x * x - 0.001 * x * x * x + 0.004 * (z - 7) - 0.03 * mu;
}
double ek3(double x, double z, double mu) { return 0.6 + 0.12 * x + 0.01 * x * x - 0.01 * (z - 7) + 0.05 * mu; }
double lr3(double x, double y, double z, double mu) { return 1.0 + 0.3 * y - 0.04 * y * y - 0.05 * x + 0.02 * z + 0.1 * mu; }
double s3(double x, double y, double z) { return 0.3 + 0.02 * y + 0.01 * x - 0.015 * z + 0.001 * z * z; }

// The k-th point of a low-discrepancy sequence in base b, in [0, 1).
double radical_inverse(int k, int b) {
  double f = 1.0, v = 0.0;
  for (; k > 0; k /= b) f /= b, v += f * (k % b);
  return v;
}

fs::path write_atlas(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("demlab_reltab_" + std::to_string(::getpid()) + "_" + name + ".csv");
  std::ofstream f(p);
  f.precision(17);
  f << "sample,packing,knc,knt,kt,rn,rt,mu,compression.ok,compression.E,compression.nu,compression.peak,tension.ok,"
       "tension.peak\n";
  for (int k = 0; k < 50; ++k) {
    const double x = std::log(0.01) + std::log(400.0) * radical_inverse(k + 1, 2);
    const double y = std::log(0.5) + std::log(40.0) * radical_inverse(k + 1, 3);
    const double z = std::log(1e2) + std::log(1e3) * radical_inverse(k + 1, 5);
    const double mu = 0.2 + 0.8 * radical_inverse(k + 1, 7);
    for (int j = 0; j < 3; ++j) {
      const double knc = 1e10 * (1 + j), rn = knc * R * std::exp(-z);
      const double st = s3(x, y, z) * rn / R, sc = st * std::exp(lr3(x, y, z, mu));
      // tension.ok = 0 on one packing: a tension curve without a linear part still has its peak
      f << k << "," << j << "," << knc << "," << knc << "," << std::exp(x) * knc << "," << rn << "," << std::exp(y) * rn
        << "," << mu << ",1," << ek3(x, z, mu) * knc << "," << nu3(x, z, mu) << "," << -sc << "," << (j != 1) << "," << st << "\n";
    }
  }
  return p;
}

TEST(RelationTable, AnAtlasFitsItsCurvatureAndEveryGroup) {
  const RelationTable t = load_relation_table(write_atlas("atlas").string(), R, "cimne_bonded");
  EXPECT_EQ(t.rows, 150);
  EXPECT_EQ(t.samples, 50);
  EXPECT_EQ(t.size(), "50 samples × packings, 150 rows");
  EXPECT_TRUE(t.varies_z);
  EXPECT_TRUE(t.varies_mu);
  EXPECT_FALSE(t.fixed.count("mu"));
  EXPECT_EQ(t.a.degree, 3);
  EXPECT_EQ(t.b.degree, 2);
  EXPECT_EQ(t.c.degree, 2);
  EXPECT_EQ(t.d.degree, 2);
  const std::vector<double> g{-1.3, 0.7, 6.1, 0.45};
  EXPECT_NEAR(t.a.at(g), nu3(-1.3, 6.1, 0.45), 1e-9);
  EXPECT_NEAR(t.b.at(g), ek3(-1.3, 6.1, 0.45), 1e-9);
  EXPECT_NEAR(t.c.at(g), lr3(-1.3, 0.7, 6.1, 0.45), 1e-9);
  EXPECT_NEAR(t.d.at(g), s3(-1.3, 0.7, 6.1), 1e-9);
  // dν/dx = −0.06 − 0.01 x − 0.003 x², by hand.
  EXPECT_NEAR(t.a.slope(g, kGroupX), -0.06 + 0.013 - 0.003 * 1.69, 1e-8);

  // Targets made by hand at x = −2, y = 1.2, z = 8, μ = 0.6 with K_nc = 2e10.
  const double x = -2.0, y = 1.2, z = 8.0, mu = 0.6, knc = 2e10, rn = knc * R * std::exp(-z);
  MaterialFile m;
  m.law = "cimne_bonded";
  m.reference_radius = R;
  m.macro.nu = nu3(x, z, mu);
  m.macro.E = ek3(x, z, mu) * knc;
  m.macro.sigma_t = s3(x, y, z) * rn / R;
  m.macro.sigma_c = m.macro.sigma_t * std::exp(lr3(x, y, z, mu));
  const FirstGuess gs = first_guess(t, m, {{"knc", 1.0}, {"knt", 1.0}, {"mu", mu}});
  EXPECT_NEAR(gs.kt_knc, std::exp(x), 1e-9);
  EXPECT_NEAR(gs.rt_rn, std::exp(y), 1e-8);
  EXPECT_NEAR(gs.params.at("knc"), knc, 1e-8 * knc);
  EXPECT_NEAR(gs.params.at("rn"), rn, 1e-7 * rn);
  EXPECT_NEAR(gs.params.at("rt"), std::exp(y) * rn, 1e-7 * rn * std::exp(y));
  EXPECT_EQ(gs.params.at("mu"), mu);
  EXPECT_FALSE(gs.clamped_kt || gs.clamped_rt || gs.clamped_mu || gs.clamped_rn);
  EXPECT_NEAR(gs.ratio_slope, 0.3 - 0.08 * y, 1e-8);
  // ν over the table's x range, at μ = 0.6: the cubic falls throughout, so its ends.
  EXPECT_NEAR(gs.nu_hi, nu3(t.x_lo, z, mu), 1e-9);
  EXPECT_NEAR(gs.nu_lo, nu3(t.x_hi, z, mu), 1e-9);

  // μ beyond the table's: the relations are taken at its edge, and said so.
  const FirstGuess high = first_guess(t, m, {{"knc", 1.0}, {"knt", 1.0}, {"mu", 1.5}});
  EXPECT_TRUE(high.clamped_mu);
  EXPECT_EQ(high.params.at("mu"), 1.5);  // the material's own μ is kept
  // σt a hundred times lower at the same E needs K_nc R/R_n beyond the table's largest (e^z_hi, about 8e4):
  // R_n at that edge.
  m.macro.sigma_t /= 100, m.macro.sigma_c /= 100;
  const FirstGuess weak = first_guess(t, m, {{"knc", 1.0}, {"knt", 1.0}, {"mu", mu}});
  EXPECT_TRUE(weak.clamped_rn);
  // There the elastic relations are taken at z_hi too: ν and E come back from the hand polynomials at it.
  const double knc_weak = weak.params.at("knc"), x_weak = std::log(weak.params.at("kt") / knc_weak);
  EXPECT_NEAR(nu3(x_weak, t.z_hi, mu), m.macro.nu, 1e-9);
  EXPECT_NEAR(ek3(x_weak, t.z_hi, mu) * knc_weak, m.macro.E, 1e-8 * m.macro.E);
  EXPECT_NEAR(weak.params.at("rn"), knc_weak * R * std::exp(-t.z_hi), 1e-9 * rn);
}

TEST(RelationTable, BadTablesAreNamed) {
  EXPECT_THAT([] { load_relation_table("/nonexistent/rel.csv", R, "cimne_bonded"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("/nonexistent/rel.csv")));
  const fs::path few = write_table("few", 5);
  EXPECT_THAT([&] { load_relation_table(few.string(), R, "cimne_bonded"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("expected >= 6")));
  const fs::path bad = fs::temp_directory_path() / ("demlab_reltab_" + std::to_string(::getpid()) + "_bad.csv");
  std::ofstream(bad) << "knc,kt,rn,rt,compression.ok,compression.E,compression.nu,compression.peak,tension.ok,tension.peak\n"
                     << "1,0.5,abc,1,1,1,0.3,1,1,1\n";
  EXPECT_THAT([&] { load_relation_table(bad.string(), R, "cimne_bonded"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("line 2 column 'rn': 'abc' is not a number")));
  const fs::path nocol = fs::temp_directory_path() / ("demlab_reltab_" + std::to_string(::getpid()) + "_nocol.csv");
  std::ofstream(nocol) << "knc,kt\n1,2\n";
  EXPECT_THAT([&] { load_relation_table(nocol.string(), R, "cimne_bonded"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("no column 'rn'")));
}

// A shipped atlas (tests_lab/studies/atlas_<dim>d.lua): `samples` Latin-hypercube samples on 3 packings,
// every row with both tests, over the seed's decades of K_T/K_nc (0.01-4) with z and μ varied; the Latin
// hypercube puts one sample in each end stratum, e^±(ln 400/samples) wide.
void expect_atlas(const RelationTable& t, int samples) {
  EXPECT_EQ(t.rows, 3 * samples);
  EXPECT_EQ(t.samples, samples);
  EXPECT_TRUE(t.varies_z);
  EXPECT_TRUE(t.varies_mu);
  EXPECT_TRUE(t.extension.empty());
  const double stratum = std::log(400.0) / samples;
  EXPECT_LT(t.x_lo, std::log(0.01) + stratum);
  EXPECT_GT(t.x_hi, std::log(4.0) - stratum);
  // ν falls as K_T/K_nc rises (eq. 107); below K_T/K_nc ≈ 0.03 it levels off near 0.49, where the cubic's
  // slope at the edge may take either sign.
  const double span = t.x_hi - t.x_lo;
  for (double z : {t.z_lo, 0.5 * (t.z_lo + t.z_hi), t.z_hi})
    for (double mu : {t.mu_lo, t.mu_hi}) {
      for (double x = t.x_lo + 0.25 * span; x <= t.x_hi + 1e-9; x += 0.25 * span)
        EXPECT_LT(t.a.slope({x, 0.0, z, mu}, kGroupX), 0.0) << "x = " << x << ", z = " << z << ", mu = " << mu;
      EXPECT_GT(t.a.at({t.x_lo, 0.0, z, mu}) - t.a.at({t.x_hi, 0.0, z, mu}), 0.3) << "z = " << z << ", mu = " << mu;
    }
}

TEST(RelationTable, TheShippedTableLoads) {
  const std::string p = shipped_relation_table(2);
  ASSERT_FALSE(p.empty());
  const RelationTable t = load_relation_table(p, R, "cimne_bonded");
  expect_atlas(t, 200);
  // The moment-bond sweep: kr and mr varied, and σc/σt well beyond the plain table's.
  const std::string pm = shipped_relation_table(2, true);
  ASSERT_FALSE(pm.empty());
  const RelationTable tm = load_relation_table(pm, R, "cimne_bonded");
  EXPECT_EQ(tm.extension, (std::vector<std::string>{"kr", "mr"}));
  EXPECT_GT(tm.ratio_max, 2 * t.ratio_max);
  // And in 3D (cylinders, tests_lab/studies/moment_bonds_3d.lua): every sample gave both tests.
  const std::string p3 = shipped_relation_table(3, true);
  ASSERT_FALSE(p3.empty());
  const RelationTable t3 = load_relation_table(p3, R, "cimne_bonded");
  EXPECT_EQ(t3.rows, 24);
  EXPECT_EQ(t3.extension, (std::vector<std::string>{"kr", "mr"}));
  EXPECT_LT(t3.a[1], 0.0);
  // The 3D atlas (cylinders cored from the default prism).
  const std::string pa3 = shipped_relation_table(3);
  ASSERT_FALSE(pa3.empty());
  expect_atlas(load_relation_table(pa3, R, "cimne_bonded"), 100);
}

// What calibrate's --extension auto weighs: the plain and the moment table's largest σc/σt, of the dimension.
TEST(RelationTable, TheStrengthReachIsTheShippedTablesLargestRatios) {
  for (int dim : {2, 3}) {
    const StrengthReach reach = strength_reach(dim, R, "cimne_bonded");
    EXPECT_EQ(reach.source, shipped_relation_table(dim));
    EXPECT_EQ(reach.extended_source, shipped_relation_table(dim, true));
    EXPECT_EQ(reach.ratio_max, load_relation_table(reach.source, R, "cimne_bonded").ratio_max);
    EXPECT_EQ(reach.extended_ratio_max, load_relation_table(reach.extended_source, R, "cimne_bonded").ratio_max);
    EXPECT_GT(reach.extended_ratio_max, 4 * reach.ratio_max) << dim << "D";
  }
}

}  // namespace
}  // namespace demlab
