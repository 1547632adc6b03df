// The shipped moment-bond granite (materials/granite_ldb_moment.json, calibrated
// with kr = 1, mr = 10) against its data sheet on one packing seed, and the
// plain law's granite on the same seed against the plain law's limit:
//   - granite_ldb_moment: σc within 12.5 % of 200 MPa and σt within 20 % of
//     9.3 MPa (three times the seed-to-seed sd of its calibration, 4.2 % and
//     6.6 %), so σc/σt above 15 (granite: 21.5);
//   - granite_ldb (the plain law, same packing): σc/σt below 5 (the plain
//     law tends to 3.5–3.6, monograph §4.6; measured 3.7 here).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

// The peak axial stress magnitude of a 2D uniaxial run of `material`, seed 1.
double peak(const std::string& test, const std::string& material) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_strength_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path h5 = dir / (material + "_" + test + ".h5");
  const auto [rc, out] = test::shell(std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR + "/tests_lab/uniaxial_" +
                                     test + "_2d.lua --material " + material + " --seed 1 --out " + h5.string());
  EXPECT_EQ(rc, 0) << out;
  const RunRecord rec = read_run_file(h5.string());
  fs::remove_all(dir);  // the folder is this process's (one test per process under ctest)
  const auto& s = rec.series.at("stress_axial");
  return test == "compression" ? -*std::min_element(s.begin(), s.end()) : *std::max_element(s.begin(), s.end());
}

TEST(StrengthModel, MomentBondGraniteMeetsItsDataSheet) {
  const double sc = peak("compression", "granite_ldb_moment"), st = peak("tension", "granite_ldb_moment");
  EXPECT_NEAR(sc / 200e6, 1.0, 0.125) << "sigma_c = " << sc;
  EXPECT_NEAR(st / 9.3e6, 1.0, 0.20) << "sigma_t = " << st;
  EXPECT_GT(sc / st, 15.0);
}

// concrete_c30_moment (σc/σt 13.1): its seed scatter is wide (σc sd 12.6 %),
// so only the reach is checked on one seed: above 8, where the plain law's
// concrete reaches 2.8.
TEST(StrengthModel, MomentBondConcreteReachesItsRatio) {
  const double sc = peak("compression", "concrete_c30_moment"), st = peak("tension", "concrete_c30_moment");
  EXPECT_GT(sc / st, 8.0) << "sigma_c = " << sc << ", sigma_t = " << st;
}

TEST(StrengthModel, PlainLawStaysAtItsLimit) {
  const double sc = peak("compression", "granite_ldb"), st = peak("tension", "granite_ldb");
  EXPECT_LT(sc / st, 5.0) << "sigma_c = " << sc << ", sigma_t = " << st;
  EXPECT_GT(sc / st, 2.0);
}

}  // namespace
}  // namespace demlab
