// §3.3 micro density: the control-volume solid fractions
// (engine/sim/control_volume.hpp) against closed-form lens areas and volumes
// of regular lattices and circular segments, worked out here from textbook
// geometry, not from the lattice the code counts on; and the per-particle
// density factor of the engine (mass, inertia, time step, re-ordering,
// removal, checkpoint).
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>

#include "engine/core/error.hpp"
#include "engine/io/archive.hpp"
#include "engine/sim/control_volume.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

using ::testing::HasSubstr;

// Area common to two circles of radii R, r whose centres are d apart (|R − r| < d < R + r).
double lens_area(double R, double r, double d) {
  const double a = R * R * std::acos((d * d + R * R - r * r) / (2 * d * R));
  const double b = r * r * std::acos((d * d + r * r - R * R) / (2 * d * r));
  const double c = 0.5 * std::sqrt((-d + R + r) * (d + R - r) * (d - R + r) * (d + R + r));
  return a + b - c;
}

// Volume common to two spheres of radii R, r whose centres are d apart (|R − r| < d < R + r).
double lens_volume(double R, double r, double d) {
  return M_PI * std::pow(R + r - d, 2) * (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * R * r - 3 * R * R) /
         (12 * d);
}

// The part of a circle of radius R beyond a chord at distance c from its centre.
double segment_area(double R, double c) { return R * R * std::acos(c / R) - c * std::sqrt(R * R - c * c); }

// A square (2D) or simple cubic (3D) lattice of touching unit balls, `side` per axis, spacing 2.
template <int D>
ParticleStore<D> lattice(int side) {
  ParticleStore<D> p;
  const int n = static_cast<int>(std::pow(side, D));
  for (int c = 0; c < n; ++c) {
    typename Dim<D>::Vec x;
    int rest = c;
    for (int a = 0; a < D; ++a) x[a] = 2.0 * (rest % side), rest /= side;
    p.add(x, 1.0, 0);
  }
  return p;
}

template <int D>
SpecimenOutline<D> everywhere() {
  return {Dim<D>::Vec::Constant(-1e9), Dim<D>::Vec::Constant(1e9)};
}

template <int D>
int index_at(const ParticleStore<D>& p, const typename Dim<D>::Vec& x) {
  for (int i = 0; i < p.size(); ++i)
    if ((p.x[i] - x).norm() < 1e-12) return i;
  return -1;
}

// Square lattice, unit discs, control radius 2 (a shell of 1): the disc
// itself, the 4 edge neighbours (d = 2) and the 4 diagonal ones (d = 2√2 <
// 2 + 1) reach in; the next ring (d = 4) does not.
TEST(ControlVolume, SquareLatticeMatchesTheLensAreas) {
  const ParticleStore<2> p = lattice<2>(7);
  const double expected =
      (M_PI + 4 * lens_area(2, 1, 2) + 4 * lens_area(2, 1, 2 * std::sqrt(2.0))) / (M_PI * 4);
  EXPECT_NEAR(expected, 0.7310, 1e-4) << "by hand: (π + 4 × 1.4031 + 4 × 0.1080) / 4π";
  const int centre = index_at(p, Eigen::Vector2d(6, 6));
  ASSERT_GE(centre, 0);
  for (int samples : {32, 128}) {
    const std::vector<double> phi = control_volume_solid_fractions(p, 1.0, everywhere<2>(), samples);
    // exact chords on 2s columns: the sum's error falls about as s^-1.5 (4.5e-4 at 32, 1.4e-4 at 128)
    EXPECT_NEAR(phi[centre], expected, samples == 32 ? 1e-3 : 3e-4) << samples << " columns per radius";
  }
}

// Simple cubic lattice, unit spheres, control radius 2: the sphere, 6 face
// neighbours (d = 2) and 12 edge neighbours (d = 2√2 < 3); the 8 corner ones
// (d = 2√3 > 3) stay outside.
TEST(ControlVolume, CubicLatticeMatchesTheLensVolumes) {
  const ParticleStore<3> p = lattice<3>(5);
  const double ball = 4.0 / 3.0 * M_PI;
  const double expected = (ball + 6 * lens_volume(2, 1, 2) + 12 * lens_volume(2, 1, 2 * std::sqrt(2.0))) / (8 * ball);
  EXPECT_NEAR(expected, 0.4511, 1e-4) << "by hand: (4π/3 + 6 × 13π/24 + 12 × 0.0599) / (8 × 4π/3)";
  const int centre = index_at(p, Eigen::Vector3d(4, 4, 4));
  ASSERT_GE(centre, 0);
  for (int samples : {20, 40}) {
    const std::vector<double> phi = control_volume_solid_fractions(p, 1.0, everywhere<3>(), samples);
    // (2s)² columns; measured 1.3e-3 at 20 (the default), 5e-4 at 40
    EXPECT_NEAR(phi[centre], expected, samples == 20 ? 3e-3 : 1.5e-3) << samples << " columns per radius";
  }
}

// The specimen's outline cuts the control volume: a unit disc at the origin,
// control radius 2, specimen x >= 0.5: solid and control volume are the
// segments beyond the chord x = 0.5 of the unit and the radius-2 circles.
TEST(ControlVolume, TheOutlineCutsTheControlVolume) {
  ParticleStore<2> p;
  p.add(Eigen::Vector2d(0, 0), 1.0, 0);
  SpecimenOutline<2> cut{Eigen::Vector2d(0.5, -10), Eigen::Vector2d(10, 10)};
  const double expected = segment_area(1, 0.5) / segment_area(2, 0.5);
  EXPECT_NEAR(expected, 0.1427, 5e-4);
  EXPECT_NEAR(control_volume_solid_fractions(p, 1.0, cut, 128)[0], expected, 1e-3);
  // uncut, the same disc fills a quarter of its control circle
  EXPECT_NEAR(control_volume_solid_fractions(p, 1.0, everywhere<2>(), 128)[0], 0.25, 1e-3);
  // a round outline (a cored disc of radius 1.5 about the particle) leaves the control circle of radius 1.5
  SpecimenOutline<2> round = everywhere<2>();
  round.round = true, round.radius = 1.5;
  EXPECT_NEAR(control_volume_solid_fractions(p, 1.0, round, 128)[0], 1 / 2.25, 1e-3);
}

TEST(ControlVolume, BadArgumentsAreRefused) {
  const ParticleStore<2> p = lattice<2>(2);
  EXPECT_THAT([&] { control_volume_solid_fractions(p, -1.0, everywhere<2>(), 32); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("shell = -1")));
  EXPECT_THAT([&] { control_volume_solid_fractions(p, 1.0, everywhere<2>(), 2); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("samples = 2")));
}

// --- the per-particle density factor ---

template <int D>
Simulation<D> small_lattice() {
  Simulation<D> s;
  const int mat = s.add_material(test::cimne("rock", 2650, 1e8, 1e8, 3e7, 1e3, 2e3, 0.5, 0.1));
  for (int c = 0; c < 8; ++c) {
    typename Dim<D>::Vec x = Dim<D>::Vec::Zero();
    x[0] = 2e-3 * c;
    s.add_particle(x, 1e-3, mat);
  }
  s.create_bonds(1e-5);
  return s;
}

TEST(DensityFactor, ScalesMassInertiaAndTheTimeStep) {
  Simulation<2> s = small_lattice<2>();
  s.validate();
  const double m0 = s.particles().m[3], i0 = s.particles().inertia[3], dt0 = s.critical_time_step();
  EXPECT_EQ(m0, test::mass<2>(2650, 1e-3)) << "a factor of 1 leaves m = γ V bit for bit";
  for (int i = 0; i < s.particles().size(); ++i) s.set_density_factor(i, 1.44);
  s.validate();
  EXPECT_DOUBLE_EQ(s.particles().m[3], 1.44 * m0);
  EXPECT_DOUBLE_EQ(s.particles().inertia[3], 1.44 * i0);
  // eq. 29: Δt_crit ∝ √m
  EXPECT_NEAR(s.critical_time_step() / dt0, 1.2, 1e-12);
  EXPECT_THAT([&] { s.set_density_factor(2, 0.0); }, ::testing::ThrowsMessage<InputError>(HasSubstr("density factor = 0")));
  EXPECT_THAT([&] { s.set_density_factor(99, 1.0); }, ::testing::ThrowsMessage<InputError>(HasSubstr("index 99")));
}

TEST(DensityFactor, FollowsSortingAndRemoval) {
  Simulation<3> s = small_lattice<3>();
  for (int i = 0; i < s.particles().size(); ++i) s.set_density_factor(i, 1.0 + 0.1 * i);
  s.remove_particles({2});
  s.sort_particles();
  s.validate();
  const auto& p = s.particles();
  for (int i = 0; i < p.size(); ++i)
    EXPECT_DOUBLE_EQ(p.m[i], (1.0 + 0.1 * p.id[i]) * test::mass<3>(2650, 1e-3)) << "particle id " << p.id[i];
}

TEST(DensityFactor, SurvivesACheckpoint) {
  Simulation<2> a = small_lattice<2>();
  for (int i = 0; i < a.particles().size(); ++i) a.set_density_factor(i, 1.0 + 0.05 * i);
  a.step(10);
  ByteWriter w;
  a.save_state(w);
  Simulation<2> b;
  ByteReader r(w.buffer().data(), w.buffer().size(), "test");
  b.load_state(r);
  // masses worked out again from the materials: the factors must have come through
  a.validate(), b.validate();
  EXPECT_TRUE(test::same_bits(a.particles().m, b.particles().m));
  EXPECT_EQ(b.particles().density_factor, a.particles().density_factor);
}

}  // namespace
}  // namespace demlab
