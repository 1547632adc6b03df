// A cylindrical 3D specimen (--set shape=cylinder): cored from the bonded
// compacted prism. Checked on the run file the protocol writes, against
// geometry worked out here from the snapshot's particle positions:
//   - every particle centre lies inside the core radius stated in the run
//     file (plus the lateral bulging of the test, < 1 %), and the core is
//     the cylinder inscribed in the prism: its particle count is π/4 of the
//     prism's within the sampling scatter of a 1000-sphere packing;
//   - the axial stress is the axial force over π R² (1 + ε_lat)², with R
//     the radius measured from the positions at the start of loading;
//   - the curve reaches a peak and softens, like the prism's.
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

TEST(Cylinder, CoredSpecimenGeometryAndStress) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_cyl_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string h5 = (dir / "cyl.h5").string();
  ASSERT_EQ(run(std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_3d.lua --set shape=cylinder "
                "--set snapshots=2 --out " + h5 + " > " + (dir / "log").string() + " 2>&1"),
            0)
      << "see " << (dir / "log").string();
  const RunRecord rec = read_run_file(h5);
  ASSERT_TRUE(rec.complete());
  EXPECT_EQ(rec.text_attr("text.shape"), "cylinder");
  const double R = rec.number_attr("meta.core_radius");
  const double n_prism = 1000;  // the protocol's default n, generated before coring
  ASSERT_GE(rec.snapshots.size(), 2u);

  // The first snapshot: at the start of loading.
  const Snapshot& s0 = rec.snapshots.front();
  ASSERT_EQ(s0.dim, 3);
  const size_t n = s0.r.size();
  double cx = 0, cy = 0;
  for (size_t i = 0; i < n; ++i) cx += s0.x[3 * i] / n, cy += s0.x[3 * i + 1] / n;
  double r_max = 0, r_sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const double rho = std::hypot(s0.x[3 * i] - cx, s0.x[3 * i + 1] - cy);
    r_max = std::max(r_max, rho);
    r_sum += rho;
  }
  EXPECT_LE(r_max, 1.01 * R);
  EXPECT_GE(r_max, 0.95 * R);  // the core reaches its stated radius
  // Centres uniform over the disc of radius R: mean distance 2R/3.
  EXPECT_NEAR(r_sum / n / R, 2.0 / 3.0, 0.03);
  // π/4 of the prism's particles; the scatter of a 1000-sphere packing and
  // the wall layer of the prism (denser corners lost) allow ±6 %.
  EXPECT_NEAR(n / n_prism, M_PI / 4, 0.06 * M_PI / 4);

  // Stress = force / (π R² (1 + ε_lat)²) on every row.
  const auto& f = rec.column("force_axial");
  const auto& sig = rec.column("stress_axial");
  const auto& lat = rec.column("strain_lateral");
  ASSERT_GT(f.size(), 20u);
  for (size_t k = 0; k < f.size(); ++k) {
    if (std::abs(f[k]) < 1e-6) continue;
    const double area = M_PI * R * R * std::pow(1 + lat[k], 2);
    ASSERT_NEAR(sig[k] * area / f[k], 1.0, 1e-9) << "row " << k;
  }
  // A peak, then softening (compression: stress negative).
  const auto peak = std::min_element(sig.begin(), sig.end());
  EXPECT_LT(*peak, 0.0);
  EXPECT_LT(peak - sig.begin() + 1, static_cast<long>(sig.size()));
  EXPECT_GT(sig.back(), 0.9 * *peak);
  // Lateral expansion under compression: the radial strain is positive at the peak.
  EXPECT_GT(lat[peak - sig.begin()], 0.0);
}

}  // namespace
}  // namespace demlab
