// `demlab estimate` end to end: for six rows of the monograph's Table 1
// inside the shipped 2D atlas's ν range (and two in 3D, at the end), the estimate (no iteration) is
// written as a material file and measured by the virtual compression test
// on four packing seeds the atlas never saw (4-7; its rows are on 1-3); how
// far E and ν land from the row's targets is printed per row. Also: the
// estimate takes well under a second, and bad input exits 2 before any work,
// with the option named.
//
// What the landing can be held to. Between 400-disc packings of the same
// micro parameters E scatters by sd ≈ 6 % and ν by sd ≈ 0.043 (pooled over
// this test's rows and seeds). The shipped atlas (materials/relations_2d.csv)
// fits its relations over three packings, so they carry the mean deviation
// of those three, sd/√3, which no fit over its 200 samples averages out; the
// mean over this test's four other seeds adds sd/2. The expected error of one
// row is then sqrt(1/3 + 1/4) sd = 0.76 sd: 4.6 % on E, 0.033 on ν. Each row is
// held to about twice that (10 %, 0.07): the aim (5 %, 0.03) is one
// standard deviation of what a three-packing table allows, and is reported,
// not asserted. What the packing offset does not blur is asserted tightly:
// across the rows (5.4 to 106 GPa, ν 0.11 to 0.38) the measured E follows
// the target E with log-log slope 1 (the similarity K ∝ E is exact), and
// the measured ν follows the target ν with slope near 1.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using test::csv_rows;
using test::shell;

std::string estimate_cmd(const std::string& args) { return std::string(DEMLAB_BINARY) + " estimate " + args; }

struct Table1Row {
  double E, nu;  // Table 1 (§4.6.3), as printed
};

// Rows whose ν lies inside materials/relations_2d.csv's range (0.10-0.49 by
// the fitted relation over K_T/K_nc 0.01-4), from 5.4 to 106 GPa.
const Table1Row kRows[] = {{24e9, 0.11}, {20e9, 0.20}, {5.4e9, 0.22}, {89e9, 0.26}, {106e9, 0.324}, {61e9, 0.38}};
constexpr int kSeeds = 4;
constexpr int kFirstSeed = 4;  // the atlas's packings are seeds 1-3

struct Measured {
  std::vector<double> E, nu;
  double mean(const std::vector<double>& v) const {
    double s = 0;
    for (double x : v) s += x / v.size();
    return s;
  }
  double sd(const std::vector<double>& v) const {
    const double m = mean(v);
    double s = 0;
    for (double x : v) s += (x - m) * (x - m) / (v.size() - 1);
    return std::sqrt(s);
  }
};

// The compression test of `material` on `seeds` packing seeds from kFirstSeed, through a sweep of the
// material itself; in 3D on the cylinders of the 3D atlas (and of calibrate --dim 3).
Measured compression_on_seeds(const fs::path& dir, const fs::path& material, int dim = 2, int seeds = kSeeds) {
  const std::string lab = std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/";
  std::ofstream(dir / "study.lua") << "return {\n"
                                   << "  protocols = { compression = '" << lab << "uniaxial_compression_" << dim
                                   << "d.lua' },\n"
                                   << (dim == 3 ? "  set = { dim = 3, shape = 'cylinder' },\n" : "")
                                   << "  material = '" << material.string() << "',\n"
                                   << "  samples = " << seeds << ", seed = " << kFirstSeed << ",\n"
                                   << "}\n";
  const auto [code, log] = shell(std::string(DEMLAB_BINARY) + " sweep " + (dir / "study.lua").string() + " --out " +
                                 (dir / "sweep").string() + " --jobs 2 --no-report --quiet");
  EXPECT_EQ(code, 0) << log;
  std::ifstream in(dir / "sweep" / "results.csv");
  const auto rows = csv_rows(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
  Measured m;
  if (rows.empty()) return m;
  std::map<std::string, size_t> col;
  for (size_t k = 0; k < rows[0].size(); ++k) col[rows[0][k]] = k;
  for (size_t r = 1; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r][col.at("compression.ok")], "1") << log;
    m.E.push_back(std::stod(rows[r][col.at("compression.E")]));
    m.nu.push_back(std::stod(rows[r][col.at("compression.nu")]));
  }
  return m;
}

// Least-squares slope of y on x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0, sxy = 0, sxx = 0;
  for (size_t k = 0; k < x.size(); ++k) mx += x[k] / x.size(), my += y[k] / y.size();
  for (size_t k = 0; k < x.size(); ++k) sxy += (x[k] - mx) * (y[k] - my), sxx += (x[k] - mx) * (x[k] - mx);
  return sxy / sxx;
}

TEST(EstimateLab, Table1RowsMeasuredByTheCompressionTest) {
  const fs::path root = fs::temp_directory_path() / ("demlab_estimate_lab_" + std::to_string(::getpid()));
  fs::remove_all(root);
  std::printf("  Table 1 row          estimate  measured over %d seeds (mean ± sd)        error of the mean\n", kSeeds);
  double worst_E = 0, worst_nu = 0;
  std::vector<double> lnE_target, lnE_measured, nu_target, nu_measured;
  for (const Table1Row& row : kRows) {
    const fs::path dir = root / ("nu" + std::to_string(static_cast<int>(std::round(row.nu * 1000))));
    fs::create_directories(dir);
    // σt/E as the shipped table's sweep material (granite: 9.3 MPa / 69 GPa), so the automatic
    // bonding gap is the table's; σc/σt = 2.5, inside the plain law's reach.
    const double st = row.E * 9.3e6 / 69e9, sc = 2.5 * st;
    char args[256];
    std::snprintf(args, sizeof args, "--E %.6g --nu %.6g --sigma-c %.6g --sigma-t %.6g -o %s", row.E, row.nu, sc, st,
                  (dir / "estimate.json").c_str());
    const auto t0 = std::chrono::steady_clock::now();
    const auto [code, out] = shell(estimate_cmd(args));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(code, 0) << out;
    EXPECT_THAT(out, ::testing::Not(::testing::HasSubstr("warning"))) << "inside the table's range: no clamp\n" << out;
    const Measured m = compression_on_seeds(dir, dir / "estimate.json");
    ASSERT_EQ(m.E.size(), static_cast<size_t>(kSeeds));
    const double dE = m.mean(m.E) / row.E - 1, dnu = m.mean(m.nu) - row.nu;
    std::printf("  E %6.1f GPa nu %.3f  %.2f s    E %6.1f ± %4.1f GPa, nu %.3f ± %.3f    E %+5.1f %%, nu %+.3f\n",
                row.E / 1e9, row.nu, seconds, m.mean(m.E) / 1e9, m.sd(m.E) / 1e9, m.mean(m.nu), m.sd(m.nu), 100 * dE,
                dnu);
    worst_E = std::max(worst_E, std::abs(dE));
    worst_nu = std::max(worst_nu, std::abs(dnu));
    EXPECT_LT(std::abs(dE), 0.10) << "E = " << row.E << ", nu = " << row.nu;
    EXPECT_LT(std::abs(dnu), 0.07) << "E = " << row.E << ", nu = " << row.nu;
    lnE_target.push_back(std::log(row.E)), lnE_measured.push_back(std::log(m.mean(m.E)));
    nu_target.push_back(row.nu), nu_measured.push_back(m.mean(m.nu));
  }
  const double slope_E = slope(lnE_target, lnE_measured), slope_nu = slope(nu_target, nu_measured);
  std::printf("  worst: E %.1f %%, nu %.3f; slopes measured/target: ln E %.3f, nu %.2f\n", 100 * worst_E, worst_nu,
              slope_E, slope_nu);
  // ln E spans 3.0 over the rows (sd 1.13), each mean's noise is 6 %/2: the slope's standard error is about 0.012.
  EXPECT_NEAR(slope_E, 1.0, 0.05);
  // ν spans 0.27 (sd 0.095), each mean's noise 0.043/2: standard error about 0.10.
  EXPECT_NEAR(slope_nu, 1.0, 0.3);
}

// The same for 3D, on the shipped 3D atlas (cylinders cored from 1,000-sphere prisms; its packings are seeds
// 1-3), two Table 1 rows on seeds 4-6, the test's mean over three. Between these cylinders E scatters by
// sd ≈ 7 % and ν by sd ≈ 0.02 (measured here: 6.5 and 7 %, 0.012 and 0.027); with three packings behind the
// table and three in the mean the expected error is sqrt(1/3 + 1/3) sd ≈ 5.7 % and 0.016, held to about twice.
TEST(EstimateLab, Table1RowsMeasuredOnCylinders) {
  const fs::path root = fs::temp_directory_path() / ("demlab_estimate_lab3_" + std::to_string(::getpid()));
  fs::remove_all(root);
  constexpr int kSeeds3 = 3;
  for (const Table1Row& row : {Table1Row{89e9, 0.26}, Table1Row{24e9, 0.11}}) {
    const fs::path dir = root / ("nu" + std::to_string(static_cast<int>(std::round(row.nu * 1000))));
    fs::create_directories(dir);
    const double st = row.E * 9.3e6 / 69e9, sc = 2.5 * st;
    char args[256];
    std::snprintf(args, sizeof args, "--dim 3 --E %.6g --nu %.6g --sigma-c %.6g --sigma-t %.6g -o %s", row.E, row.nu,
                  sc, st, (dir / "estimate.json").c_str());
    const auto [code, out] = shell(estimate_cmd(args));
    ASSERT_EQ(code, 0) << out;
    EXPECT_THAT(out, ::testing::HasSubstr("relations_3d.csv"));
    EXPECT_THAT(out, ::testing::Not(::testing::HasSubstr("warning"))) << out;
    const Measured m = compression_on_seeds(dir, dir / "estimate.json", 3, kSeeds3);
    ASSERT_EQ(m.E.size(), static_cast<size_t>(kSeeds3));
    const double dE = m.mean(m.E) / row.E - 1, dnu = m.mean(m.nu) - row.nu;
    std::printf("  3D: E %6.1f GPa nu %.3f   E %6.1f ± %4.1f GPa, nu %.3f ± %.3f    E %+5.1f %%, nu %+.3f\n", row.E / 1e9,
                row.nu, m.mean(m.E) / 1e9, m.sd(m.E) / 1e9, m.mean(m.nu), m.sd(m.nu), 100 * dE, dnu);
    EXPECT_LT(std::abs(dE), 0.12) << "E = " << row.E << ", nu = " << row.nu;
    EXPECT_LT(std::abs(dnu), 0.04) << "E = " << row.E << ", nu = " << row.nu;
  }
}

TEST(EstimateLab, BadInputExits2BeforeAnyWork) {
  const fs::path out = fs::temp_directory_path() / ("demlab_estimate_bad_" + std::to_string(::getpid()) + ".json");
  const std::pair<std::string, std::string> cases[] = {
      {"--nu 0.26", "--E is required"},
      {"--E 69e9 --nu 0.5", "--nu = 0.5, expected a Poisson's ratio in (-1, 0.5)"},
      {"--E 0 --nu 0.26", "--E = 0 Pa, expected a finite Young's modulus > 0"},
      {"--E 69e9 --nu 0.26 --sigma-c 1e6 --sigma-t 2e6", "is not above --sigma-t"},
      {"--E 69e9 --nu 0.26 --dim 5", "--dim = 5, expected 2 or 3"},
      {"--E 69e9 --nu 0.26 --relations /nonexistent.csv", "relation table '/nonexistent.csv': cannot be read"},
      {"--E 69e9 --nu 0.26 -o " + out.string(), "a material file needs the strength targets"},
  };
  for (const auto& [args, message] : cases) {
    const auto [code, text] = shell(estimate_cmd(args));
    EXPECT_EQ(code, 2) << args << "\n" << text;
    EXPECT_THAT(text, ::testing::HasSubstr(message)) << args;
  }
  EXPECT_FALSE(fs::exists(out));  // nothing written
  // Outside the table's range: an estimate at its edge, a warning, exit 0.
  const auto [code, text] = shell(estimate_cmd("--E 69e9 --nu 0.05"));
  EXPECT_EQ(code, 0) << text;
  EXPECT_THAT(text, ::testing::HasSubstr("warning: target nu = 0.05 lies outside the relations' range"));
}

}  // namespace
}  // namespace demlab
