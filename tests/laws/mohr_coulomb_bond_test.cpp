// The Mohr-Coulomb bond (cimne_bonded mub > 0, materials/laws/cimne_bonded.hpp)
// against its closed form. Two bonded particles, both clamped: the second is
// first pushed (or pulled) along the bond by δ_n, so the bond carries
// F_n = K_nc δ_n in compression (K_nt δ_n in tension), then moved across it.
// The tangential force grows as K_T δ_t and the bond breaks in shear when it
// passes R_T + mub F_c, with F_c the compressive normal force (0 in tension):
// compression strengthens the bond in shear, tension does not weaken it, and
// mub = 0 is the plain law's R_T.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

struct Pair {
  double r = 1e-3, knc = 2e9, knt = 1e9, kt = 5e8, rn = 600.0, rt = 100.0;
};

struct ShearBreak {
  double last_shear;   // the tangential force the bond carried on its last intact step [N]
  double last_normal;  // the normal force then, tension positive [N]
  int broke_tension, broke_shear;
  double drift;  // |balance − balance₀| after the break, over the peak elastic energy
};

// delta_n > 0 pulls the pair apart, < 0 pushes it together; then the second
// particle moves across the bond by `step` per time step until the bond breaks.
template <int D>
ShearBreak shear_until_break(const Pair& c, double mub, double delta_n) {
  using Vec = typename Dim<D>::Vec;
  Simulation<D> sim;
  Material mat = test::cimne("rock", 2600, c.knc, c.knt, c.kt, c.rn, c.rt, 0.5);
  mat.params["mub"] = mub;
  const int id = sim.add_material(mat);
  const int a = sim.add_particle(Vec::Zero(), c.r, id);
  const int b = sim.add_particle(2 * c.r * Vec::UnitX(), c.r, id);
  EXPECT_EQ(sim.create_bonds(1e-9), 1);
  const double dt = 1e-6;  // both clamped: no critical time step to follow
  sim.set_time_step(dt, true);
  const int ga = sim.add_group("a", {a});
  const int n_normal = 100;
  const int gb = sim.add_group("b", {b}, Vec::UnitX() * (delta_n / n_normal / dt));
  sim.step(n_normal);
  // Shear in steps of a thousandth of the plain strength's displacement: the
  // force at the break is then resolved to 1e-3 R_T.
  const double step = 1e-3 * c.rt / c.kt;
  sim.set_group_velocity(gb, Vec::UnitY() * (step / dt));
  ShearBreak out{0.0, 0.0, 0, 0, 0.0};
  // The clamp's work runs a step ahead of the elastic energy (it includes the move to the next positions), so
  // the reference is taken one step into the new motion.
  sim.step();
  const double balance0 = sim.energy().balance();
  double e_max = 0.0;
  for (int s = 0; s < 1000000 && sim.stats().bonds_intact > 0; ++s) {
    sim.step();
    e_max = std::max(e_max, sim.energy().elastic);
    if (sim.stats().bonds_intact == 0) break;
    // the force on the resting particle from the moving one, split along the pair's current normal
    const Vec f = sim.groups()[ga].force;
    const Vec n = (sim.particles().x[b] - sim.particles().x[a]).normalized();
    out.last_normal = f.dot(n);
    out.last_shear = (f - out.last_normal * n).norm();
  }
  for (int s = 0; s < 10; ++s) sim.step();  // the broken pair slides on under friction (or stays apart)
  out.drift = std::abs(sim.energy().balance() - balance0) / e_max;
  out.broke_tension = static_cast<int>(sim.stats().broken_tension);
  out.broke_shear = static_cast<int>(sim.stats().broken_shear);
  return out;
}

// The last intact step carried at most the strength and less than one step's
// force increment (1e-3 R_T) below it.
void broke_at(const ShearBreak& s, double strength, double rt) {
  EXPECT_LE(s.last_shear, strength * (1 + 1e-12));
  EXPECT_GT(s.last_shear, strength - 1.001e-3 * rt);
  EXPECT_EQ(s.broke_shear, 1);
  EXPECT_EQ(s.broke_tension, 0);
  // the clamp's work = the energy stored, released by the break, kept by the contact, dissipated by slip
  EXPECT_LT(s.drift, 1e-3) << "energy balance through the break";
}

template <int D>
void compression_adds_mub_times_the_normal_force() {
  const Pair c;
  const double mub = 0.7, delta = -1.5 * c.rt / c.knc;  // compression 1.5 R_T: strength 2.05 R_T
  const ShearBreak s = shear_until_break<D>(c, mub, delta);
  // Shearing by δ_t turns the bond by δ_t/2r and lengthens it by δ_t²/4r: 0.1 % of its compression here.
  EXPECT_NEAR(s.last_normal, c.knc * delta, 2e-3 * c.knc * -delta) << "compressed by K_nc delta_n while sheared";
  broke_at(s, c.rt + mub * -s.last_normal, c.rt);
}

template <int D>
void tension_leaves_r_t() {
  const Pair c;
  const double delta = 0.5 * c.rn / c.knt;  // half the tensile strength
  const ShearBreak s = shear_until_break<D>(c, 0.7, delta);
  EXPECT_NEAR(s.last_normal, c.knt * delta, 2e-3 * c.knt * delta);
  broke_at(s, c.rt, c.rt);  // tension does not weaken the bond in shear
}

template <int D>
void without_mub_compression_changes_nothing() {
  const Pair c;
  const ShearBreak s = shear_until_break<D>(c, 0.0, -1.5 * c.rt / c.knc);
  EXPECT_LT(s.last_normal, 0.0);
  broke_at(s, c.rt, c.rt);  // the plain law's R_T
}

TEST(MohrCoulombBond, CompressionAddsMubTimesTheNormalForce2D) { compression_adds_mub_times_the_normal_force<2>(); }
TEST(MohrCoulombBond, CompressionAddsMubTimesTheNormalForce3D) { compression_adds_mub_times_the_normal_force<3>(); }
TEST(MohrCoulombBond, TensionLeavesRT2D) { tension_leaves_r_t<2>(); }
TEST(MohrCoulombBond, TensionLeavesRT3D) { tension_leaves_r_t<3>(); }
TEST(MohrCoulombBond, WithoutMubCompressionChangesNothing2D) { without_mub_compression_changes_nothing<2>(); }
TEST(MohrCoulombBond, WithoutMubCompressionChangesNothing3D) { without_mub_compression_changes_nothing<3>(); }

}  // namespace
}  // namespace demlab
