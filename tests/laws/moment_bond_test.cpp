// Moment-carrying bonds (cimne_bonded kr > 0, materials/laws/cimne_bonded.hpp)
// against closed forms. Two equal free particles bonded at touching, spun in
// opposite senses ±ω0 about an axis a: their contact points move together
// (ω × r_c is the same for both), so no force arises, and the relative
// rotation θ = θ_j − θ_i obeys I θ'' = −2 k θ with k the bond's spring about
// a — bending k_b = kr K_nt I_s/A (I_s/A = r²/3 in 2D, r²/4 in 3D) for a
// perpendicular to the bond, twisting k_t = kr K_T J/A (J/A = r²/2) for a
// along it. So each spin is ω0 cos Ωt with Ω = √(2k/I), the moment peaks at
// M_max = k · 2ω0/Ω, and with a strength below that the bond breaks at
// sin Ωt = M_c/M_max: in tension for bending (M_c = mr R_n I_s/(A r)) and in
// shear for twisting (M_c = mr R_T J/(A r)). Energy stays balanced with the
// moment spring's energy stored and, at the break, released.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

enum class Axis { bending, twisting };

struct Oscillator {
  double r = 0.01, density = 2600, knt = 4e7, kt = 2e7, kr = 0.8, mr = 1.0;
  double omega0 = 0.5;  // [rad/s]
};

struct Outcome {
  double quarter_period;  // time of the first sign change of ω_j [s]
  double break_time;      // NaN if intact
  int broke_tension, broke_shear;
  double drift;           // max |balance − balance₀| / max elastic energy
};

template <int D>
Outcome spin(const Oscillator& o, Axis axis, double strength_fraction, double steps_per_period = 4000) {
  using Vec = typename Dim<D>::Vec;
  const double m = test::mass<D>(o.density, o.r), I = test::inertia<D>(m, o.r);
  const double r2 = o.r * o.r;
  const double k = axis == Axis::bending ? o.kr * o.knt * r2 / (D == 2 ? 3.0 : 4.0) : o.kr * o.kt * r2 / 2.0;
  const double Omega = std::sqrt(2.0 * k / I);
  const double m_max = k * 2.0 * o.omega0 / Omega;
  // strengths: the critical one at strength_fraction × M_max, the other out of reach
  const double to_force = axis == Axis::bending ? (D == 2 ? 3.0 : 4.0) / o.r : 2.0 / o.r;
  double rn = 1e9, rt = 1e9;
  (axis == Axis::bending ? rn : rt) = strength_fraction * m_max * to_force / o.mr;

  Simulation<D> sim;
  Material mat = test::cimne("rock", o.density, 6e7, o.knt, o.kt, rn, rt, 0.5);
  mat.params["kr"] = o.kr;
  mat.params["mr"] = o.mr;
  const int id = sim.add_material(mat);
  const Vec n = Vec::UnitX();
  sim.add_particle(Vec::Zero(), o.r, id);
  sim.add_particle(2 * o.r * n, o.r, id);
  const double dt = 2 * M_PI / Omega / steps_per_period;
  sim.set_time_step(dt);
  EXPECT_EQ(sim.create_bonds(1e-9), 1);
  auto& w = sim.particles().w;
  if constexpr (D == 2) {
    w[0] = -o.omega0;
    w[1] = o.omega0;
  } else {
    const Vec a = axis == Axis::bending ? Vec::UnitZ() : n;
    w[0] = -o.omega0 * a;
    w[1] = o.omega0 * a;
  }
  auto spin_j = [&] {
    if constexpr (D == 2) return sim.particles().w[1];
    else return sim.particles().w[1].dot(axis == Axis::bending ? Vec::UnitZ() : n);
  };
  Outcome out{NAN, NAN, 0, 0, 0.0};
  sim.step();
  const double balance0 = sim.energy().balance();
  double e_max = 0.0;
  for (int s = 1; s < 0.5 * steps_per_period; ++s) {
    const double before = spin_j();
    sim.step();
    const double after = spin_j();
    if (std::isnan(out.quarter_period) && before > 0 && after <= 0)
      out.quarter_period = sim.time() - dt * after / (after - before);  // linear interpolation
    if (std::isnan(out.break_time) && sim.stats().bonds_intact == 0) out.break_time = sim.time();
    e_max = std::max(e_max, sim.energy().elastic);
    out.drift = std::max(out.drift, std::abs(sim.energy().balance() - balance0));
  }
  out.drift /= e_max > 0 ? e_max : 1.0;
  out.broke_tension = static_cast<int>(sim.stats().broken_tension);
  out.broke_shear = static_cast<int>(sim.stats().broken_shear);
  return out;
}

template <int D>
void oscillates(Axis axis) {
  const Oscillator o;
  const double m = test::mass<D>(o.density, o.r), I = test::inertia<D>(m, o.r);
  const double k = axis == Axis::bending ? o.kr * o.knt * o.r * o.r / (D == 2 ? 3.0 : 4.0) : o.kr * o.kt * o.r * o.r / 2.0;
  const double quarter = M_PI / 2 / std::sqrt(2.0 * k / I);
  const Outcome out = spin<D>(o, axis, 10.0);  // strength out of reach
  EXPECT_NEAR(out.quarter_period / quarter, 1.0, 2e-3);
  EXPECT_TRUE(std::isnan(out.break_time));
  EXPECT_LT(out.drift, 1e-3) << "energy balance";
}

template <int D>
void breaks_at_strength(Axis axis) {
  const Oscillator o;
  const double m = test::mass<D>(o.density, o.r), I = test::inertia<D>(m, o.r);
  const double k = axis == Axis::bending ? o.kr * o.knt * o.r * o.r / (D == 2 ? 3.0 : 4.0) : o.kr * o.kt * o.r * o.r / 2.0;
  const double Omega = std::sqrt(2.0 * k / I);
  const Outcome weak = spin<D>(o, axis, 0.9);
  ASSERT_FALSE(std::isnan(weak.break_time)) << "the bond should break at 0.9 M_max";
  EXPECT_NEAR(weak.break_time * Omega, std::asin(0.9), 0.01);
  EXPECT_EQ(weak.broke_tension, axis == Axis::bending ? 1 : 0);
  EXPECT_EQ(weak.broke_shear, axis == Axis::twisting ? 1 : 0);
  EXPECT_LT(weak.drift, 1e-3) << "energy balance through the break";
  const Outcome strong = spin<D>(o, axis, 1.1);
  EXPECT_TRUE(std::isnan(strong.break_time)) << "the bond should hold at 1.1 M_max";
}

TEST(MomentBond, Bending2D) { oscillates<2>(Axis::bending); }
TEST(MomentBond, Bending3D) { oscillates<3>(Axis::bending); }
TEST(MomentBond, Twisting3D) { oscillates<3>(Axis::twisting); }
TEST(MomentBond, BreaksInBending2D) { breaks_at_strength<2>(Axis::bending); }
TEST(MomentBond, BreaksInBending3D) { breaks_at_strength<3>(Axis::bending); }
TEST(MomentBond, BreaksInTwist3D) { breaks_at_strength<3>(Axis::twisting); }

// Without kr the law is the plain one: the same spin carries no moment at
// all (the pair just spins on), and the history has no moment slots.
TEST(MomentBond, OffByDefault) {
  Simulation<2> sim;
  const int id = sim.add_material(test::cimne("rock", 2600, 6e7, 4e7, 2e7, 1e9, 1e9, 0.5));
  sim.add_particle(Eigen::Vector2d::Zero(), 0.01, id);
  sim.add_particle(Eigen::Vector2d(0.02, 0), 0.01, id);
  sim.set_time_step(1e-5);
  ASSERT_EQ(sim.create_bonds(1e-9), 1);
  sim.particles().w[0] = -0.5;
  sim.particles().w[1] = 0.5;
  sim.step(100);
  EXPECT_NEAR(sim.particles().w[1], 0.5, 1e-6);  // second-order normal effects only
}

}  // namespace
}  // namespace demlab
