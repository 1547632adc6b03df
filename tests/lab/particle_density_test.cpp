// The protocol option particle_density (§3.3, lua/demlab/density.lua) on
// the 2D compression protocol, one seed, three runs on the same packing:
//   - grain (the default) and bulk prepare the same packing (the choice is
//     made after bonding): the first snapshot's positions agree bit for bit;
//   - bulk: the specimen's mass is the material's density × the specimen's
//     volume, both worked out here from the snapshot's radii and extent;
//     every particle is heavier by 1/(1 − n), so Δt (eq. 19–29, ∝ √m) grows
//     by 1/√(1 − n) and V = κσ/√(ρK) (eq. 67) shrinks by √(1 − n);
//   - micro: the particles carry γ/φ_i, φ_i their control volume's solid
//     fraction: the φ_i spread about the specimen's solid fraction (some
//     below, some above, none near 0 or 1), and the specimen weighs about
//     the bulk mass (each control volume holds the rock's density).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args) { return test::exit_status(std::string(DEMLAB_BINARY) + " run " + args); }

struct Geometry {
  double volume = 0, solid = 0;  // [m³] (× thickness)
};

// The specimen's extent and solid volume from a snapshot's positions and radii.
Geometry geometry(const Snapshot& s, double thickness) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  Geometry g;
  for (size_t i = 0; i < s.r.size(); ++i) {
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], s.x[2 * i + a] - s.r[i]);
      hi[a] = std::max(hi[a], s.x[2 * i + a] + s.r[i]);
    }
    g.solid += M_PI * s.r[i] * s.r[i] * thickness;
  }
  g.volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * thickness;
  return g;
}

class ParticleDensity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("demlab_density_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    for (const char* mode : {"default", "bulk", "micro"}) {
      const std::string h5 = (dir_ / (std::string(mode) + ".h5")).string();
      const std::string set = std::string(mode) == "default" ? "" : std::string(" --set particle_density=") + mode;
      ASSERT_EQ(run(std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_2d.lua --set n=120 --set rows=40" +
                    set + " --out " + h5 + " > " + (dir_ / (std::string(mode) + ".log")).string() + " 2>&1"),
                0)
          << "see " << (dir_ / mode).string() << ".log";
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static RunRecord record(const std::string& mode) { return read_run_file((dir_ / (mode + ".h5")).string()); }
  static fs::path dir_;
};
fs::path ParticleDensity::dir_;

TEST_F(ParticleDensity, BulkWeighsTheMaterialsDensityTimesTheSpecimenVolume) {
  const RunRecord grain = record("default"), bulk = record("bulk");
  EXPECT_EQ(grain.text_attr("text.particle_density"), "grain");
  EXPECT_EQ(bulk.text_attr("text.particle_density"), "bulk");
  ASSERT_FALSE(grain.snapshots.empty());
  ASSERT_FALSE(bulk.snapshots.empty());
  EXPECT_EQ(grain.snapshots.front().x, bulk.snapshots.front().x) << "the same packing, bit for bit";
  const double gamma = bulk.number_attr("meta.density"), t = bulk.number_attr("meta.thickness");
  const Geometry g = geometry(bulk.snapshots.front(), t);
  const double n = 1 - g.solid / g.volume;
  EXPECT_GT(n, 0.08);
  EXPECT_LT(n, 0.3);  // a dense 2D packing
  EXPECT_NEAR(bulk.number_attr("meta.specimen_mass") / (gamma * g.volume), 1.0, 1e-9);
  EXPECT_NEAR(grain.number_attr("meta.specimen_mass") / (gamma * g.solid), 1.0, 1e-9);
  EXPECT_NEAR(bulk.number_attr("meta.particle_density_mean"), gamma / (1 - n), 1e-6 * gamma);
  EXPECT_NEAR(bulk.number_attr("meta.dt") / grain.number_attr("meta.dt"), 1 / std::sqrt(1 - n), 1e-9);
  EXPECT_NEAR(bulk.number_attr("meta.velocity") / grain.number_attr("meta.velocity"), std::sqrt(1 - n), 1e-9);
}

TEST_F(ParticleDensity, MicroWeighsAboutTheBulkMass) {
  const RunRecord micro = record("micro");
  EXPECT_EQ(micro.text_attr("text.particle_density"), "micro");
  const double gamma = micro.number_attr("meta.density"), t = micro.number_attr("meta.thickness");
  const Geometry g = geometry(micro.snapshots.front(), t);
  const double lo = micro.number_attr("meta.micro_solid_fraction_min");
  const double hi = micro.number_attr("meta.micro_solid_fraction_max");
  EXPECT_GT(lo, 0.3);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, g.solid / g.volume);
  EXPECT_GT(hi, g.solid / g.volume);
  // each particle carries its control volume's share of the rock; the sum
  // is the bulk mass up to how the solid fractions spread (Jensen: a little above)
  EXPECT_NEAR(micro.number_attr("meta.specimen_mass") / (gamma * g.volume), 1.0, 0.05);
}

}  // namespace
}  // namespace demlab
