// demlab estimate: the monograph's closed forms against the monograph's own
// Table 1 (the printed numbers are the expectation), the inversion of a
// relation table written here from exact linear laws (the targets and the
// parameters worked out by hand), the similarity to another radius, the
// clamp at the table's edge, and every bad input named before any work.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "materials/material_file.hpp"
#include "materials/material_write.hpp"
#include "study/estimate.hpp"
#include "study/relation_table.hpp"
#include "study/seed_relations.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

struct TableRow {
  double E, nu, knc, kt;  // as printed in Table 1 (E [Pa], K [N/m²])
};

// Five rows of the monograph's Table 1 (§4.6.3), copied as printed.
const TableRow kTable1[] = {
    {124e9, 0.285, 2.6920208718E+11, 3.5842967070E+10},
    {100e9, 0.211, 1.7033909233E+11, 7.4041872017E+10},
    {2.5e9, 0.050, 2.8996769760E+09, 7.4092008200E+09},
    {61e9, 0.380, 2.0449623526E+11, 2.6422991931E+09},
    {89e9, 0.260, 1.7681955267E+11, 3.6555013211E+10},
};

TEST(SeedTable1, ReproducesTheMonographsTableRows) {
  for (const TableRow& row : kTable1) {
    const SeedTable1 s = seed_table1(2, row.E, row.nu, NAN, NAN, 1e-3);
    ASSERT_TRUE(s.applies) << row.nu;
    // The table prints 11 digits; these rows lie on the two lines to 1e-8.
    EXPECT_NEAR(s.knc / row.knc, 1.0, 1e-6) << "E = " << row.E << ", nu = " << row.nu;
    EXPECT_NEAR(s.kt / row.kt, 1.0, 1e-6) << "E = " << row.E << ", nu = " << row.nu;
    EXPECT_EQ(s.knt, s.knc);  // Table 1 is of K_nc = K_nt
    EXPECT_TRUE(std::isnan(s.rn_eq97));
  }
  // The text's own rounding of fig. 34's line: E/K_nc from 0.95 (nu = 0) to 0.093 (nu = 0.5).
  EXPECT_NEAR(SeedTable1::kEknc0, 0.95, 0.005);
  EXPECT_NEAR(SeedTable1::kEknc0 - 0.5 * SeedTable1::kEkncSlope, 0.093, 0.0005);
}

TEST(SeedTable1, Eq97And99ByHand) {
  // Granite-like: E = 89 GPa, nu = 0.26 (a Table 1 row), sigma_c = 200 MPa, sigma_t = 9.3 MPa, R = 1 mm.
  const SeedTable1 s = seed_table1(2, 89e9, 0.26, 200e6, 9.3e6, 1e-3);
  // R_n = (1 - 2 nu) sigma_c R K_nc / E = 0.48 * 2e8 * 1e-3 * 1.7681955267e11 / 8.9e10
  EXPECT_NEAR(s.rn_eq97, 190726.7, 0.1);
  // K_nt = K_nc / (1 - 9.3/200) = 1.7681955267e11 / 0.9535
  EXPECT_NEAR(s.knt_eq99 / 1.854426352e11, 1.0, 1e-8);
}

TEST(SeedTable1, SaysWhereItDoesNotApply) {
  const SeedTable1 three = seed_table1(3, 69e9, 0.26, NAN, NAN, 1e-3);
  EXPECT_FALSE(three.applies);
  EXPECT_THAT(three.why_not, HasSubstr("2D discs"));
  const SeedTable1 auxetic = seed_table1(2, 69e9, -0.1, NAN, NAN, 1e-3);
  EXPECT_FALSE(auxetic.applies);
  EXPECT_THAT(auxetic.why_not, HasSubstr("from 0 to 0.5"));
  EXPECT_TRUE(std::isnan(auxetic.knc));
}

// A results.csv from exact laws in x = ln(K_T/K_nc), y = ln(R_T/R_n), the
// model the table fits, at mu = 0.7 (a column held at one value):
// ν = 0.3 − 0.1 x, E/K_nc = 0.5 + 0.1 x, ln(σc/σt) = 0.6 + 0.2 y − 0.05 x, σt R/R_n = 0.4 + 0.03 y + 0.01 x,
// over x in [−2.5, 0], y in [−0.7, 2.3], R = 1 mm (the default material's reference radius).
constexpr double R0 = 1e-3;

fs::path exact_table() {
  const fs::path p = fs::temp_directory_path() / ("demlab_estimate_" + std::to_string(::getpid()) + ".csv");
  std::ofstream f(p);
  f.precision(17);
  f << "sample,knc,knt,kt,rn,rt,mu,compression.ok,compression.E,compression.nu,compression.peak,tension.ok,"
       "tension.peak\n";
  const int rows = 12;
  for (int k = 0; k < rows; ++k) {
    const double x = -2.5 + 2.5 * ((k * 7) % rows) / (rows - 1.0), y = -0.7 + 3.0 * k / (rows - 1.0);
    const double knc = 1e10 * (1 + 0.1 * k), rn = 2e4 * (1 + 0.05 * k);
    const double st = (0.4 + 0.03 * y + 0.01 * x) * rn / R0, sc = st * std::exp(0.6 + 0.2 * y - 0.05 * x);
    f << k << "," << knc << "," << knc << "," << std::exp(x) * knc << "," << rn << "," << std::exp(y) * rn << ",0.7,1,"
      << (0.5 + 0.1 * x) * knc << "," << 0.3 - 0.1 * x << "," << -sc << ",1," << st << "\n";
  }
  return p;
}

// Targets made by hand at x = −1, y = 1: ν = 0.4, E/K_nc = 0.4, σt R/R_n = 0.42, ln(σc/σt) = 0.85
// (σc/σt = 2.34, in the plain law's reach: no extension);
// so E = 1.2e10 gives K_nc = 3e10, and σt = 0.42 · 5e4 / R0 gives R_n = 5e4.
EstimateRequest by_hand() {
  EstimateRequest r;
  r.relations = exact_table().string();
  r.E = 0.4 * 3e10;
  r.nu = 0.4;
  r.sigma_t = 0.42 * 5e4 / R0;
  r.sigma_c = r.sigma_t * std::exp(0.85);
  return r;
}

TEST(Estimate, InvertsTheFittedRelationsToTheHandValues) {
  const Estimate e = estimate(by_hand());
  EXPECT_NEAR(e.params.at("knc"), 3e10, 1e-6 * 3e10);
  EXPECT_NEAR(e.params.at("knt"), 3e10, 1e-6 * 3e10);  // the table's K_nc/K_nt = 1
  EXPECT_NEAR(e.params.at("kt"), std::exp(-1.0) * 3e10, 1e-6 * 3e10);
  EXPECT_NEAR(e.params.at("rn"), 5e4, 1e-6 * 5e4);
  EXPECT_NEAR(e.params.at("rt"), std::exp(1.0) * 5e4, 1e-6 * 5e4);
  EXPECT_EQ(e.params.at("mu"), 0.7);   // held by the table: the relations were measured there
  EXPECT_EQ(e.params.at("xi"), 0.1);   // not in the table: the default material's
  EXPECT_EQ(e.origin.at("mu"), "the relation table's");
  EXPECT_FALSE(e.guess.clamped_kt);
  EXPECT_FALSE(e.guess.clamped_rt);
  EXPECT_TRUE(e.warnings.empty());
  // The range of validity, from the laws above at the table's edges x = 0 and x = −2.5.
  EXPECT_NEAR(e.guess.nu_lo, 0.3, 1e-9);
  EXPECT_NEAR(e.guess.nu_hi, 0.55, 1e-9);
  // σc/σt at x = −1 over y in [−0.7, 2.3]: e^(0.65 − 0.14) to e^(0.65 + 0.46).
  EXPECT_NEAR(e.guess.ratio_lo, std::exp(0.51), 1e-9);
  EXPECT_NEAR(e.guess.ratio_hi, std::exp(1.11), 1e-9);
  EXPECT_FALSE(e.model.extended);
  // The monograph's column at the same targets (2D, nu in [0, 0.5)): Table 1's lines.
  EXPECT_TRUE(e.seed.applies);
  EXPECT_NEAR(e.seed.knc, 1.2e10 / (0.9476 - 1.7087 * 0.4), 1.0);
}

TEST(Estimate, ScalesToAnotherRadiusByTheLawsSimilarity) {
  EstimateRequest r = by_hand();
  r.radius = 2 * R0;
  const Estimate two = estimate(r);  // 2D: stiffness per thickness ∝ R^0, strength ∝ R^1
  EXPECT_NEAR(two.params.at("knc"), 3e10, 1e-6 * 3e10);
  EXPECT_NEAR(two.params.at("rn"), 1e5, 1e-6 * 1e5);
  r.dim = 3;
  const Estimate three = estimate(r);  // 3D: stiffness ∝ R, strength ∝ R^2
  EXPECT_NEAR(three.params.at("knc"), 6e10, 1e-6 * 6e10);
  EXPECT_NEAR(three.params.at("rn"), 2e5, 1e-6 * 2e5);
  EXPECT_FALSE(three.seed.applies);
}

TEST(Estimate, ClampsAtTheTablesEdgeAndSaysSo) {
  EstimateRequest r = by_hand();
  r.nu = 0.25;  // would need x = 0.5, beyond the table's x = 0
  const Estimate e = estimate(r);
  EXPECT_TRUE(e.guess.clamped_kt);
  EXPECT_NEAR(e.guess.kt_knc, 1.0, 1e-9);
  EXPECT_NEAR(e.guess.nu_fit, 0.3, 1e-9);
  EXPECT_NEAR(e.params.at("knc"), r.E / 0.5, 1e-6 * r.E);  // E is still met: E/K_nc = 0.5 at x = 0
  ASSERT_EQ(e.warnings.size(), 1u);
  EXPECT_THAT(e.warnings[0], HasSubstr("target nu = 0.25 lies outside the relations' range (nu 0.3 to 0.55"));
  EXPECT_THAT(estimate_text(e), HasSubstr("CLAMPED"));
}

TEST(Estimate, ElasticOnlyWithoutStrengths) {
  EstimateRequest r = by_hand();
  r.sigma_c = r.sigma_t = NAN;
  const Estimate e = estimate(r);
  EXPECT_NEAR(e.params.at("knc"), 3e10, 1e-6 * 3e10);
  EXPECT_EQ(e.params.count("rn"), 0u);
  EXPECT_FALSE(e.strengths);
  EXPECT_THAT([&] { estimated_material(e); }, ThrowsMessage<InputError>(HasSubstr("--sigma-c and --sigma-t")));
}

TEST(Estimate, TheMaterialFileReadsBackAndIsWhatCalibrateStartsFrom) {
  const Estimate e = estimate(by_hand());
  const MaterialFile m = estimated_material(e);
  const fs::path p = fs::temp_directory_path() / ("demlab_estimate_" + std::to_string(::getpid()) + ".json");
  write_material_file(p.string(), m);
  const MaterialFile back = read_material_file(p.string());
  EXPECT_EQ(back.params, e.params);
  EXPECT_EQ(back.macro.nu, 0.4);
  EXPECT_THAT(back.notes, HasSubstr("NOT CALIBRATED"));
  // calibrate's first guess from the same table and the same starting parameters is the same estimate.
  const RelationTable t = load_relation_table(by_hand().relations, R0, "cimne_bonded");
  const FirstGuess g = first_guess(t, back, back.params);
  for (const auto& [k, v] : e.params) EXPECT_NEAR(g.params.at(k), v, 1e-9 * std::abs(v)) << k;
}

TEST(Estimate, TheShippedTableGivesWhatItsFitSays) {
  EstimateRequest r;
  r.E = 69e9, r.nu = 0.26, r.sigma_t = 9.3e6, r.sigma_c = 2.5 * 9.3e6;
  const Estimate e = estimate(r);
  // The shipped atlas fits ν and E/K_nc as polynomials in x = ln(K_T/K_nc), z = ln(K_nc R/R_n) and μ:
  // evaluated forward at the estimate's own parameters they must give the targets back.
  const double knc = e.params.at("knc");
  const double x = std::log(e.params.at("kt") / knc), z = std::log(knc * 1e-3 / e.params.at("rn"));
  ASSERT_GT(x, e.table.x_lo);
  ASSERT_LT(x, e.table.x_hi);
  ASSERT_GT(z, e.table.z_lo);
  ASSERT_LT(z, e.table.z_hi);
  const std::vector<double> groups{x, std::log(e.params.at("rt") / e.params.at("rn")), z, e.params.at("mu")};
  EXPECT_NEAR(e.table.a.at(groups), 0.26, 1e-9);
  EXPECT_NEAR(e.table.b.at(groups) * knc, 69e9, 1e-9 * 69e9);
  EXPECT_NEAR(std::exp(e.table.c.at(groups)), 2.5, 1e-8);
  EXPECT_NEAR(e.table.d.at(groups) * e.params.at("rn") / 1e-3, 9.3e6, 1e-8 * 9.3e6);
  EXPECT_NEAR(e.guess.nu_fit, 0.26, 1e-12);
  EXPECT_EQ(e.params.at("mu"), 0.5);  // the default material's μ, inside the atlas's 0.2-1
}

// The same in 3D, from the shipped 3D atlas (cylinders; stiffnesses in N/m, strengths in N).
TEST(Estimate, TheShipped3DAtlasGivesWhatItsFitSays) {
  EstimateRequest r;
  r.E = 69e9, r.nu = 0.26, r.sigma_t = 9.3e6, r.sigma_c = 2.5 * 9.3e6, r.dim = 3;
  const Estimate e = estimate(r);
  EXPECT_NE(e.table.path.find("relations_3d.csv"), std::string::npos) << e.table.path;
  const double knc = e.params.at("knc"), rn = e.params.at("rn");
  const double x = std::log(e.params.at("kt") / knc), z = std::log(knc * 1e-3 / rn);
  ASSERT_GT(x, e.table.x_lo);
  ASSERT_LT(x, e.table.x_hi);
  ASSERT_GT(z, e.table.z_lo);
  ASSERT_LT(z, e.table.z_hi);
  const std::vector<double> groups{x, std::log(e.params.at("rt") / rn), z, e.params.at("mu")};
  EXPECT_NEAR(e.table.a.at(groups), 0.26, 1e-9);
  EXPECT_NEAR(e.table.b.at(groups) * knc, 69e9, 1e-9 * 69e9);
  EXPECT_NEAR(std::exp(e.table.c.at(groups)), 2.5, 1e-8);
  EXPECT_NEAR(e.table.d.at(groups) * rn / 1e-3, 9.3e6, 1e-8 * 9.3e6);
  EXPECT_FALSE(e.model.extended);  // 2.5 is within the 3D atlas's reach
}

TEST(Estimate, BadInputIsNamedBeforeAnyWork) {
  auto fails = [](auto edit, const std::string& message) {
    EstimateRequest r = by_hand();
    edit(r);
    EXPECT_THAT([&] { estimate(r); }, ThrowsMessage<InputError>(HasSubstr(message))) << message;
  };
  fails([](EstimateRequest& r) { r.E = 0; }, "--E = 0 Pa, expected a finite Young's modulus > 0");
  fails([](EstimateRequest& r) { r.E = NAN; }, "--E = nan");
  fails([](EstimateRequest& r) { r.nu = 0.5; }, "--nu = 0.5, expected a Poisson's ratio in (-1, 0.5)");
  fails([](EstimateRequest& r) { r.nu = -1; }, "--nu = -1");
  fails([](EstimateRequest& r) { r.sigma_t = NAN; }, "--sigma-c given without --sigma-t");
  fails([](EstimateRequest& r) { r.sigma_c = r.sigma_t / 2; }, "is not above --sigma-t");
  fails([](EstimateRequest& r) { r.dim = 4; }, "--dim = 4, expected 2 or 3");
  fails([](EstimateRequest& r) { r.radius = -1; }, "--radius = -1 m, expected > 0");
  fails([](EstimateRequest& r) { r.law = "hertz"; }, "unknown contact law 'hertz'");
  fails([](EstimateRequest& r) { r.law = "hertz_mindlin"; }, "contact law 'hertz_mindlin' has no 2D form");
  fails([](EstimateRequest& r) { r.law = "hertz_mindlin", r.dim = 3; }, "--law hertz_mindlin: ");  // no bond roles
  fails([](EstimateRequest& r) { r.relations = "/nonexistent/rel.csv"; }, "'/nonexistent/rel.csv': cannot be read");
  const fs::path garbled = fs::temp_directory_path() / ("demlab_estimate_bad_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(garbled) << "knc,knt,kt,rn,rt,compression.ok,compression.E,compression.nu,compression.peak,tension.ok,"
                            "tension.peak\n1,1,0.5,abc,1,1,1,0.3,1,1,1\n";
  fails([&](EstimateRequest& r) { r.relations = garbled.string(); }, "line 2 column 'rn': 'abc' is not a number");
}

}  // namespace
}  // namespace demlab
