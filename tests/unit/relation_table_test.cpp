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

TEST(RelationTable, TheShippedTableLoads) {
  const std::string p = shipped_relation_table(2);
  ASSERT_FALSE(p.empty());
  const RelationTable t = load_relation_table(p, R, "cimne_bonded");
  EXPECT_GE(t.rows, 12);
  EXPECT_LT(t.a[1], 0.0);  // ν falls as K_T/K_nc rises (eq. 107)
  EXPECT_TRUE(t.extension.empty());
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
  EXPECT_TRUE(shipped_relation_table(3).empty());  // no plain 3D table ships yet
}

}  // namespace
}  // namespace demlab
