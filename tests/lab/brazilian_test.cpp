// The Brazilian test (lua/demlab/brazilian.lua, tests_lab/brazilian_*d.lua).
//
// Closed form: a disc of an isotropic elastic medium (plane stress E, ν,
// thickness t) loaded by two opposite point forces F widens across the
// loading line by ΔD = F (4 − π + π ν) / (π E t): the integral of
// (σ_xx − ν σ_yy)/E along the horizontal diameter of Hertz's stress field,
// with ∫σ_xx dx = (4 − π) F/(π t) and ∫σ_yy dx = −F/t. The medium here is a
// bonded hexagonal lattice of equal discs with normal and tangential springs
// K_n, K_T per bond (and no bond failure), whose 2D moduli follow from the
// bond stiffnesses summed over the three bond directions of the lattice,
// worked out here: λ = (√3/4)(K_n − K_T), μ = (√3/4)(K_n + K_T), so
//   E' = 2√3 K_n (K_n + K_T) / (3 K_n + K_T),  ν' = (K_n − K_T) / (3 K_n + K_T)
// (ν' = 1/3 for K_T = 0, 0 for K_T = K_n). Two values of K_T/K_n test the
// ν term apart from the E term.
//
// The shipped protocols: σt,BTS = 2 F_max/(π D t) recomputed from the
// series, D the particles' extent along the loading line at the start of
// loading, the disc (2D) or short cylinder (3D) geometry from the snapshot,
// a peak passed and the splitting done by tension. The report (`demlab
// report RUN.h5` picks the brazilian kind from the run's test) states the
// same σt,BTS and the elastic disc's expansion of the material's targets,
// worked out here from E and ν (2D: plane-strain E, ν → E' = E/(1 − ν²),
// ν' = ν/(1 − ν)).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/io/run_file.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_brazilian_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

RunRecord run(const std::string& protocol, const std::string& args, const std::string& name) {
  const fs::path h5 = scratch(name + ".h5"), log = scratch(name + ".log");
  const std::string cmd = std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR + "/" + protocol + " " + args +
                          " --out " + h5.string() + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "; see " << log;
  return read_run_file(h5.string());
}

double lattice_compliance(double kt_kn) {
  const double K = 1e9, t = 1.0;  // tests/lab/brazilian_lattice.lua's K_n and thickness
  const double kn = K, kt = kt_kn * K;
  const double E = 2 * std::sqrt(3.0) * kn * (kn + kt) / (3 * kn + kt);
  const double nu = (kn - kt) / (3 * kn + kt);
  return (4 - M_PI + M_PI * nu) / (M_PI * E * t);
}

// Measured on 40-diameter discs: 0.96-0.98 of the closed form (the disc's
// unbonded rim and the single-particle contact at each platen); 80
// diameters do not get closer, so the tolerance is that of the lattice.
TEST(BrazilianLattice, ExpansionAcrossTheLoadingLineIsHertzsDisc) {
  for (const double kt_kn : {0.0, 1.0}) {
    const RunRecord rec = run("tests/lab/brazilian_lattice.lua", "--set kt_kn=" + std::to_string(kt_kn),
                              "lattice_" + std::to_string(static_cast<int>(kt_kn)));
    ASSERT_TRUE(rec.complete());
    EXPECT_EQ(rec.number_attr("meta.broken_tension") + rec.number_attr("meta.broken_shear"), 0);
    const double measured = rec.number_attr("meta.expansion_compliance");
    EXPECT_NEAR(measured / lattice_compliance(kt_kn), 1.0, 0.05) << "K_T/K_n = " << kt_kn;
  }
}

struct Extent {
  double lo[3], hi[3];
};

Extent extent(const Snapshot& s) {
  Extent e;
  for (int a = 0; a < s.dim; ++a) e.lo[a] = HUGE_VAL, e.hi[a] = -HUGE_VAL;
  for (size_t i = 0; i < s.r.size(); ++i)
    for (int a = 0; a < s.dim; ++a) {
      e.lo[a] = std::min(e.lo[a], s.x[s.dim * i + a] - s.r[i]);
      e.hi[a] = std::max(e.hi[a], s.x[s.dim * i + a] + s.r[i]);
    }
  return e;
}

void check_splitting(const RunRecord& rec, double thickness) {
  ASSERT_TRUE(rec.complete());
  EXPECT_EQ(rec.text_attr("test"), "brazilian");
  ASSERT_GE(rec.snapshots.size(), 1u);
  const Extent e = extent(rec.snapshots.front());  // at the start of loading
  const double D = e.hi[1] - e.lo[1];
  EXPECT_NEAR(rec.number_attr("meta.diameter") / D, 1.0, 1e-9);
  // a round section: as wide across the loading line as along it
  EXPECT_NEAR((e.hi[0] - e.lo[0]) / D, 1.0, 0.05);

  const auto& F = rec.column("force");
  const auto& sigma = rec.column("stress_bts");
  ASSERT_GT(F.size(), 20u);
  const auto peak = std::max_element(F.begin(), F.end());
  const double sigma_t = 2 * *peak / (M_PI * D * thickness);
  EXPECT_NEAR(rec.number_attr("meta.sigma_t_bts") / sigma_t, 1.0, 1e-9);
  EXPECT_NEAR(sigma[peak - F.begin()] / sigma_t, 1.0, 1e-9);
  // the peak is passed and the force falls: the disc split
  EXPECT_EQ(rec.text_attr("text.stop"), "softened");
  EXPECT_LT(F.back(), 0.6 * *peak);
  // the split is a tensile failure
  const double tension = rec.number_attr("meta.broken_tension"), shear = rec.number_attr("meta.broken_shear");
  EXPECT_GT(tension, 0);
  EXPECT_GT(tension, shear);
  // the disc widens across the loading line under the load
  EXPECT_GT(rec.column("expansion")[peak - F.begin()], 0.0);
  EXPECT_EQ(rec.number_attr("meta.qs_unbalanced_ok"), 1);
}

TEST(Brazilian2D, DiscSplitsAtTwoFOverPiDt) {
  const RunRecord rec = run("tests_lab/brazilian_2d.lua", "--set n=300", "disc_2d");
  check_splitting(rec, 1.0);  // the 2D disc thickness
  EXPECT_EQ(rec.text_attr("text.shape"), "disc");

  const fs::path out = scratch("disc_2d_report");
  const std::string cmd = std::string(DEMLAB_BINARY) + " report " + scratch("disc_2d.h5").string() + " --out " +
                          out.string() + " > " + scratch("report.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["kind"], "brazilian");
  const auto& F = rec.column("force");
  const double D = rec.number_attr("meta.diameter");
  EXPECT_NEAR(j["sigma_t_bts"].get<double>() / (2 * *std::max_element(F.begin(), F.end()) / (M_PI * D)), 1.0, 1e-9);
  // the elastic limit: 2F/(πDt) at the first row where the broken bonds reach 1 % of those at the start
  const auto& intact = rec.column("bonds_intact");
  const auto& bt = rec.column("broken_tension");
  const auto& bs = rec.column("broken_shear");
  std::size_t k = 0;
  while (k < bt.size() && bt[k] + bs[k] < std::max(1.0, 0.01 * intact.front())) ++k;
  ASSERT_LT(k, bt.size());
  EXPECT_EQ(j["elastic_limit_bts"].get<double>(), rec.column("stress_bts")[k]);
  EXPECT_LE(j["elastic_limit_bts"].get<double>(), j["sigma_t_bts"].get<double>());
  // the disc's size in particle diameters, against the snapshot's extent and mean radius
  const Snapshot& s0 = rec.snapshots.front();
  const Extent e = extent(s0);
  double r_sum = 0;
  for (double r : s0.r) r_sum += r;
  const double d_mean = 2 * r_sum / static_cast<double>(s0.r.size());
  EXPECT_NEAR(j["diameter_over_particle_diameter"].get<double>() / ((e.hi[1] - e.lo[1]) / d_mean), 1.0, 0.03);
  const double E = rec.number_attr("meta.target_E"), nu = rec.number_attr("meta.target_nu");
  const double Ep = E / (1 - nu * nu), nup = nu / (1 - nu);
  EXPECT_NEAR(j["elastic_disc_compliance"].get<double>() * (M_PI * Ep) / (4 - M_PI + M_PI * nup), 1.0, 1e-9);
  for (const char* png : {"force_displacement.png", "expansion.png", "bonds_broken.png", "specimen.png"})
    EXPECT_TRUE(fs::exists(out / png)) << png;
}

TEST(Brazilian3D, ShortCylinderSplitsAtTwoFOverPiDt) {
  const RunRecord rec = run("tests_lab/brazilian_3d.lua", "--set n=700", "cylinder_3d");
  const Extent e = extent(rec.snapshots.at(0));
  const double t = e.hi[2] - e.lo[2];
  EXPECT_NEAR(rec.number_attr("meta.disc_thickness") / t, 1.0, 1e-9);
  EXPECT_NEAR(t / (e.hi[1] - e.lo[1]), 0.5, 0.1);  // thickness / diameter ≈ 0.5
  check_splitting(rec, t);
}

}  // namespace
}  // namespace demlab
