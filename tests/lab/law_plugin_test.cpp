// A contact law that only exists in a shared library (tests/laws/plugin/
// central_bond.cpp), given to the demlab command by DEMLAB_LAW_PLUGINS and
// used through the whole pipeline without any other file knowing it:
//   - `demlab laws` lists its schema;
//   - a shipped protocol (2D uniaxial compression) runs a material of that
//     law: the protocol library scales its parameters by the law's radius
//     exponents (kn ∝ R⁰, rn ∝ R¹ in 2D: checked against the run file's mean
//     radius), bonds and loads it;
//   - a sweep varies the law's own group kn_r_rn and its raw kn, and the
//     results table holds the law's parameters with rn = kn R / kn_r_rn;
//   - without the plugin the same material is refused, naming the known laws.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::shell;

constexpr double kKn = 3e10, kRn = 2e4, kR0 = 1e-3;  // the material file's values at R0
// A central-force network is rigid only above the isostatic bond
// coordination (4 in 2D): bond pairs up to 0.3 diameters apart, which gives
// about 4.7 on this packing (2.9 with the protocol's own gap).
constexpr const char* kWideBonds = " --set gap_t=6e-4 --set gap_strict=false";

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("demlab_plugin_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

fs::path write_material(const fs::path& dir) {
  const fs::path f = dir / "net.json";
  std::ofstream(f) << R"({"name": "net", "density": 2650, "law": "central_bond", "reference_radius": 1e-3,
    "params": {"kn": 3e10, "rn": 2e4},
    "macro": {"E": 30e9, "nu": 0.25, "sigma_c": 60e6, "sigma_t": 10e6},
    "source": "test material for the example law plugin"})";
  return f;
}

std::string with_plugin(const std::string& cmd) {
  return std::string("DEMLAB_LAW_PLUGINS=") + DEMLAB_EXAMPLE_LAW + " " + cmd;
}

TEST(LawPlugin, ListedByDemlabLaws) {
  const auto [rc, out] = shell(with_plugin(std::string(DEMLAB_BINARY) + " laws central_bond"));
  ASSERT_EQ(rc, 0) << out;
  EXPECT_THAT(out, HasSubstr("kn [N/m^2 per unit thickness (2D), N/m (3D)] > 0, required"));
  EXPECT_THAT(out, HasSubstr("group kn_r_rn = kn R^1 / rn (sets rn)"));
}

TEST(LawPlugin, RefusedWithoutThePlugin) {
  const fs::path dir = scratch();
  const auto [rc, out] = shell(std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR +
                               "/tests_lab/uniaxial_compression_2d.lua --set n=120 --material " +
                               write_material(dir).string() + " --out " + (dir / "no.h5").string());
  EXPECT_EQ(rc, 2) << out;  // bad input, found before any work (docs/exit-codes.md)
  EXPECT_THAT(out, HasSubstr("unknown contact law 'central_bond' (known: cimne_bonded, hertz_mindlin)"));
}

TEST(LawPlugin, RunsAShippedProtocol) {
  const fs::path dir = scratch();
  const fs::path h5 = dir / "net.h5";
  const auto [rc, out] = shell(with_plugin(std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR +
                                           "/tests_lab/uniaxial_compression_2d.lua --set n=150" + kWideBonds + " --material " +
                                           write_material(dir).string() + " --out " + h5.string()));
  ASSERT_EQ(rc, 0) << out;
  const RunRecord rec = read_run_file(h5.string());
  ASSERT_TRUE(rec.complete());
  EXPECT_EQ(rec.text_attr("law"), "central_bond");
  const double R = rec.number_attr("meta.mean_radius");
  EXPECT_DOUBLE_EQ(rec.number_attr("param.kn"), kKn);           // R⁰ in 2D
  EXPECT_NEAR(rec.number_attr("param.rn"), kRn * R / kR0, 1e-12 * kRn * R / kR0);  // R¹ in 2D
  EXPECT_GT(rec.number_attr("meta.bonds_created"), 2.0 * 150);  // bond coordination above 4
  // Loaded quasi-statically to a compressive peak: a rigid network.
  double peak = 0;
  for (double s : rec.series.at("stress_axial")) peak = std::min(peak, s);
  EXPECT_LT(peak, 0.0);
  EXPECT_LT(rec.number_attr("meta.qs_unbalanced_mean"), 0.05);
}

TEST(LawPlugin, SweepsItsOwnGroup) {
  const fs::path dir = scratch() / "sweep";
  fs::create_directories(dir);
  const fs::path study = dir / "study.lua";
  std::ofstream(study) << "return {\n  name = 'net',\n  material = '" << write_material(dir).string() << "',\n"
                       << "  protocols = { compression = '" << DEMLAB_SOURCE_DIR
                       << "/tests_lab/uniaxial_compression_2d.lua' },\n"
                       << "  set = { n = 120, gap_t = 6e-4, gap_strict = false },\n"
                       << "  vary = { kn_r_rn = {1500, 3000, log = true}, kn = {2e10, 4e10} },\n"
                       << "  method = 'lhs', samples = 2, seed = 5,\n}\n";
  const auto [rc, out] = shell(with_plugin(std::string(DEMLAB_BINARY) + " sweep " + study.string() + " --out " +
                                           (dir / "out").string() + " --jobs 2"));
  ASSERT_EQ(rc, 0) << out;
  std::ifstream csv(dir / "out" / "results.csv");
  const auto rows = test::csv_rows(std::string(std::istreambuf_iterator<char>(csv), {}));
  ASSERT_EQ(rows.size(), 3u) << "a header and two samples";
  const auto col = [&](const std::string& name) {
    for (size_t k = 0; k < rows[0].size(); ++k)
      if (rows[0][k] == name) return k;
    ADD_FAILURE() << "no column " << name;
    return size_t{0};
  };
  // kn is varied raw: one column, the factor's (a parameter column beside it would repeat the name)
  for (const std::string& name : rows[0]) EXPECT_EQ(std::count(rows[0].begin(), rows[0].end(), name), 1) << name;
  for (size_t r = 1; r < rows.size(); ++r) {
    const double g = std::stod(rows[r][col("kn_r_rn")]), kn = std::stod(rows[r][col("kn")]);
    EXPECT_TRUE(kn >= 2e10 && kn <= 4e10) << kn;
    // the groups refer to the material's reference radius
    EXPECT_NEAR(std::stod(rows[r][col("rn")]), kn * kR0 / g, 1e-9 * kn * kR0 / g);
    EXPECT_EQ(rows[r][col("compression.ok")], "1") << "sample " << r;
  }
}

}  // namespace
}  // namespace demlab
