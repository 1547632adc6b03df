// The protocol option strength_scale (lua/demlab/lab.lua) on the 2D
// compression protocol, 200 discs, one seed: granite, then a material with
// R_n and R_T ten times smaller loaded with strength_scale = 0.1 and
// without it.
//   - V = κσ/√(ρK) (eq. 67) follows the scaled strength exactly, the same K:
//     one tenth of granite's; unscaled, granite's;
//   - scaled, everything the loading sizes by σ/E is a tenth (the strain at
//     the peak and the record interval), so the peak comes at about the same
//     record as granite's; unscaled, at a third of it, while the platens
//     are still accelerating (lua/demlab/uniaxial.lua: the ramp);
//   - the elastic response does not depend on the bond strengths (same
//     packing, same bonded pairs, same stiffnesses): E' and ν' of the scaled
//     run are granite's, where the unscaled run, loaded ten times faster than
//     quasi-static for its strength, misses them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/io/run_file.hpp"
#include "reports/extract.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

class StrengthScale : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("demlab_strength_scale_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const std::string granite = std::string(DEMLAB_SOURCE_DIR) + "/materials/granite_ldb.json";
    std::ifstream in(granite);
    std::stringstream text;
    text << in.rdbuf();
    std::string weak = text.str();
    // the same file with R_n, R_T a tenth (granite_ldb.json: rn 5.75e4, rt 2.3e5)
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"\"rn\": 5.75e4", "\"rn\": 5.75e3"},
                                   {"\"rt\": 2.3e5", "\"rt\": 2.3e4"}}) {
      const size_t at = weak.find(from);
      ASSERT_NE(at, std::string::npos) << from << " not in " << granite;
      weak.replace(at, from.size(), to);
    }
    std::ofstream(dir_ / "weak.json") << weak;
    const std::string protocol = std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_2d.lua --set n=200";
    const std::pair<const char*, std::string> runs[] = {
        {"granite", " --material " + granite},
        {"scaled", " --material " + (dir_ / "weak.json").string() + " --set strength_scale=0.1"},
        {"unscaled", " --material " + (dir_ / "weak.json").string()}};
    for (const auto& [name, args] : runs) {
      const fs::path log = dir_ / (std::string(name) + ".log");
      ASSERT_EQ(test::exit_status(std::string(DEMLAB_BINARY) + " run " + protocol + args + " --threads 1 --out " +
                                  (dir_ / (std::string(name) + ".h5")).string() + " > " + log.string() + " 2>&1"),
                0)
          << "see " << log;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static RunRecord record(const std::string& name) { return read_run_file((dir_ / (name + ".h5")).string()); }
  // The record row of the largest axial stress.
  static size_t peak_row(const RunRecord& r) {
    const auto& s = r.series.at("stress_axial");
    size_t at = 0;
    for (size_t i = 0; i < s.size(); ++i)
      if (std::abs(s[i]) > std::abs(s[at])) at = i;
    return at;
  }
  static fs::path dir_;
};
fs::path StrengthScale::dir_;

// One test, not three: each would prepare and run the three specimens again.
TEST_F(StrengthScale, ScalesTheLoadingAndLeavesTheElasticResponse) {
  // the velocity
  const double v = record("granite").number_attr("meta.velocity");
  EXPECT_NEAR(record("scaled").number_attr("meta.velocity") / v, 0.1, 1e-12);
  EXPECT_NEAR(record("unscaled").number_attr("meta.velocity") / v, 1.0, 1e-12);
  EXPECT_EQ(record("scaled").number_attr("meta.strength_scale"), 0.1);

  // the record of the peak
  const size_t granite = peak_row(record("granite")), scaled = peak_row(record("scaled")),
               unscaled = peak_row(record("unscaled"));
  ASSERT_GE(granite, 40u);
  EXPECT_NEAR(static_cast<double>(scaled) / granite, 1.0, 0.2) << scaled << " against " << granite;
  EXPECT_LT(static_cast<double>(unscaled), 0.5 * granite) << unscaled << " against " << granite;

  // the elastic response
  const RunProperties g = extract(record("granite")), s = extract(record("scaled")), u = extract(record("unscaled"));
  EXPECT_NEAR(record("scaled").number_attr("meta.porosity"), record("granite").number_attr("meta.porosity"), 1e-3);
  EXPECT_NEAR(s.E_prime / g.E_prime, 1.0, 0.03);
  EXPECT_NEAR(s.nu_prime, g.nu_prime, 0.03);
  EXPECT_GT(std::abs(u.E_prime / g.E_prime - 1) + std::abs(u.nu_prime - g.nu_prime), 0.1);
}

}  // namespace
}  // namespace demlab
