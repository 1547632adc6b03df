// Confined compression (tests_lab/triaxial_2d.lua, triaxial_3d.lua): lateral
// walls that move with the body (lua/demlab/servo.lua, S.axis_body) and hold
// σ3 A within every step (sim:set_wall_load, engine/walls/held_load.hpp),
// axial walls strain-controlled. Checked on the run files:
//   - the hydrostatic stage hands over at σ3: the first rows' lateral and
//     axial stresses are σ3 (the axial walls stay where the stage left them);
//   - the walls hold σ3 within 1 % on every row up to the peak (the largest
//     |σ_lat − σ3|/σ3 over every step since the last row), 2D and 3D, and
//     within 0.5 % on the median. The velocity servos before them (the
//     body-level one alone, then with a per-step servo through the walls'
//     contacts) left 39 % and 7.9 % of the 2D rows over 1 %: a bond breaking
//     next to a wall moved the reading before the wall could answer;
//     and the mean lateral stress up to the peak is σ3 within 1 %; so does
//     a cylinder's membrane (re-placed every servo_every steps, it drifts
//     with its area in between);
//   - confinement strengthens: σ1 at the peak exceeds the unconfined peak of
//     the same material and seed by more than σ3 (any Mohr–Coulomb material
//     with φ ≥ 0 has σ1 ≥ σc + σ3);
//   - a cored cylinder is confined by a membrane of boundary-particle forces
//     (lua/demlab/membrane.lua) whose cells cover its side, 2πRH.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/io/run_file.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

RunRecord run(const std::string& protocol, const std::string& args, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_triaxial_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path h5 = dir / (name + ".h5"), log = dir / (name + ".log");
  const std::string cmd = std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR + "/" + protocol + " " + args +
                          " --out " + h5.string() + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "; see " << log;
  return read_run_file(h5.string());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

void check_confinement(const RunRecord& rec, double sigma3) {
  ASSERT_TRUE(rec.complete());
  EXPECT_EQ(rec.number_attr("meta.confinement"), sigma3);
  const auto& sa = rec.column("stress_axial");
  const auto& sl = rec.column("stress_lateral");
  const auto& err = rec.column("confinement_error");
  ASSERT_GT(sa.size(), 20u);
  EXPECT_NEAR(-sl[0] / sigma3, 1.0, 0.01);
  EXPECT_NEAR(-sa[0] / sigma3, 1.0, 0.05);  // the first row: loading has just begun from σ3
  const std::size_t peak = std::min_element(sa.begin(), sa.end()) - sa.begin();
  const double top = -sa[peak];
  std::vector<double> to_peak(err.begin(), err.begin() + peak + 1);
  double lateral = 0.0;
  for (std::size_t k = 0; k <= peak; ++k) {
    lateral += -sl[k] / (peak + 1);
    const double s = -sa[k];
    if (s >= 0.1 * top && s <= 0.5 * top) {
      EXPECT_LE(err[k], 0.01) << "row " << k << " at " << s / top << " of the peak";
    }
  }
  EXPECT_LE(median(to_peak), 0.005);
  const auto over = std::count_if(to_peak.begin(), to_peak.end(), [](double e) { return e > 0.01; });
  EXPECT_EQ(over, 0) << over << " of " << to_peak.size() << " rows up to the peak over 1 %";
  EXPECT_NEAR(lateral / sigma3, 1.0, 0.01);
}

TEST(Triaxial2D, HeldWallsHoldSigma3AndConfinementStrengthens) {
  const double sigma3 = 5e6;
  const RunRecord confined = run("tests_lab/triaxial_2d.lua", "--set confinement=5e6", "biaxial");
  check_confinement(confined, sigma3);
  const RunRecord free = run("tests_lab/uniaxial_compression_2d.lua", "", "unconfined");
  ASSERT_TRUE(free.complete());
  const auto& sc = confined.column("stress_axial");
  const auto& sf = free.column("stress_axial");
  const double peak_confined = -*std::min_element(sc.begin(), sc.end());
  const double peak_free = -*std::min_element(sf.begin(), sf.end());
  EXPECT_GT(peak_confined, peak_free + sigma3);
}

TEST(Triaxial3D, FourHeldWallsHoldSigma3) {
  check_confinement(run("tests_lab/triaxial_3d.lua", "--set n=500 --set confinement=5e6", "triaxial"), 5e6);
}

TEST(Triaxial3D, AMembraneConfinesACylinderAndConfinementStrengthensIt) {
  const double sigma3 = 5e6;
  const RunRecord confined =
      run("tests_lab/triaxial_3d.lua", "--set shape=cylinder --set n=800 --set confinement=5e6", "cylinder");
  check_confinement(confined, sigma3);
  // The membrane's cells cover the cylinder's side, with no cell left empty: their area Σ (ρ + r) Δθ h lies
  // between 2πRH, R the coring radius of the particles' centres and H the axial walls' gap, and 2π(R + r_max)H,
  // the outer surface of the largest particles (r_max = 4/3 of the mean radius at the default r_ratio 2).
  const double R = confined.number_attr("meta.core_radius");
  const double H = confined.number_attr("meta.L0");
  const double r_max = 4.0 / 3.0 * confined.number_attr("meta.mean_radius");
  const double cover = confined.number_attr("meta.membrane_area") / (2 * M_PI * R * H);
  EXPECT_GT(cover, 1.0);
  EXPECT_LT(cover, 1.0 + r_max / R);
  EXPECT_EQ(confined.number_attr("meta.membrane_cells_empty"), 0.0);
  const RunRecord free = run("tests_lab/uniaxial_compression_3d.lua", "--set shape=cylinder --set n=800", "free_cyl");
  ASSERT_TRUE(free.complete());
  const auto& sc = confined.column("stress_axial");
  const auto& sf = free.column("stress_axial");
  EXPECT_GT(-*std::min_element(sc.begin(), sc.end()), -*std::min_element(sf.begin(), sf.end()) + sigma3);
}

TEST(Triaxial, ConfinementInTensionIsRefusedByName) {
  const fs::path log = fs::temp_directory_path() / ("demlab_triaxial_refused_" + std::to_string(::getpid()));
  const std::string cmd = std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR +
                          "/tests_lab/triaxial_2d.lua --set test=tension --out " + log.string() + ".h5 > " + log.string() +
                          " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("confinement"), std::string::npos) << text;
}

}  // namespace
}  // namespace demlab
