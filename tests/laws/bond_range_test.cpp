// The interaction range of cimne_bonded (range = λ): a pair whose centres are
// at most λ (r_i + r_j) apart is bonded even beyond the bonding tolerance,
// with its contact points midway across the gap, so that at rest it carries
// no force, and pulled apart along its axis it carries K_nt s (s the
// separation since bonding, not since touching) and breaks in tension at
// the configuration where that first exceeds R_n. λ = 1 (the default) bonds
// by the tolerance alone.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/sim/simulation.hpp"
#include "tests/support/bond_pull.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

template <int D>
void far_bond(double range, bool expect_bond) {
  using Vec = typename Dim<D>::Vec;
  const double r1 = 0.01, r2 = 0.014, knt = 4e7, v = 0.02, dt = 1e-6;
  const double g0 = 0.3 * (r1 + r2);  // the gap at bonding, far beyond touching
  const int n_star = 120;
  const double rn = knt * (n_star - 0.5) * dt * v;
  Simulation<D> sim;
  Material mat = test::cimne("rock", 2600, 6e7, knt, 2e7, rn, 1e9, 0.5);
  mat.params["range"] = range;
  const int id = sim.add_material(mat);
  const Vec n0 = test::unit<D>(Vec::Ones());
  const int a = sim.add_particle(Vec::Zero(), r1, id);
  const int b = sim.add_particle((r1 + r2 + g0) * n0, r2, id);
  sim.add_group("fixed", {a});
  const int moving = sim.add_group("moving", {b});
  sim.set_time_step(dt);
  ASSERT_EQ(sim.create_bonds(1e-6), expect_bond ? 1 : 0) << "range " << range;
  if (!expect_bond) return;
  sim.step(10);
  EXPECT_EQ(sim.groups()[moving].force.norm(), 0.0) << "stress-free at its distance of bonding";
  test::expect_pull_to_break<D>(sim, moving, n0, knt, dt, v, n_star, rn, 3);
}

TEST(BondRange, FarPairBondedWithinTheRange2D) { far_bond<2>(1.35, true); }
TEST(BondRange, FarPairBondedWithinTheRange3D) { far_bond<3>(1.35, true); }
TEST(BondRange, FarPairNotBondedOutsideTheRange) {
  far_bond<2>(1.25, false);
  far_bond<3>(1.0, false);
}

}  // namespace
}  // namespace demlab
