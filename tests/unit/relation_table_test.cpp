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
}

}  // namespace
}  // namespace demlab
