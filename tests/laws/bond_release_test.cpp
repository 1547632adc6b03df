// What a pair bonded while overlapping does when its bond breaks (cimne_bonded
// `release`), against hand calculations. Two clamped particles overlap by
// δ0 at bonding (stress-free then), are pulled apart by s = n Δt v and the
// bond breaks in tension at s* = R_n/K_nt < δ0, the pair still overlapping
// by δ0 − s*:
//   release = 0 (the monograph's law, the default): the unbonded contact
//     takes the whole remaining overlap at once, F = K_nc (δ0 − s) pushing
//     the pair apart, and that much elastic energy appears from nowhere;
//   release = 1: the contact keeps the bonding reference and follows the
//     pair apart, so it carries nothing while pulled, and pushed back by Δ
//     from the farthest point it carries K_nc Δ.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

struct Pull {
  double r = 0.01, delta0 = 1e-4, knc = 4e7, v = 0.02, dt = 1e-6;
  int n_star = 1000;  // the bond breaks at this configuration (s* = 2e-5 m < δ0)
};

template <int D>
void overlapping_break(bool release) {
  using Vec = typename Dim<D>::Vec;
  const Pull c;
  const double rn = c.knc * (c.n_star - 0.5) * c.dt * c.v;
  Simulation<D> sim;
  Material mat = test::cimne("rock", 2600, c.knc, c.knc, 2e7, rn, 1e9, 0.5);
  mat.params["release"] = release ? 1.0 : 0.0;
  const int id = sim.add_material(mat);
  const Vec n0 = test::unit<D>(Vec::Ones());
  const int a = sim.add_particle(Vec::Zero(), c.r, id);
  const int b = sim.add_particle((2 * c.r - c.delta0) * n0, c.r, id);
  sim.add_group("fixed", {a});
  const int moving = sim.add_group("moving", {b});
  sim.set_time_step(c.dt);
  ASSERT_EQ(sim.create_bonds(0.0), 1);
  sim.step(5);
  EXPECT_NEAR(sim.groups()[moving].force.norm(), 0.0, 1e-9 * rn) << "stress-free at bonding, overlap and all";
  sim.set_group_velocity(moving, c.v * n0);
  const auto push = [&] { return sim.groups()[moving].force.dot(n0); };  // > 0: the pair pushed apart
  const int n_far = c.n_star + 200;
  for (int n = 0; n < n_far; ++n) {
    sim.step();  // configuration n: s = n dt v
    const double s = n * c.dt * c.v;
    if (n < c.n_star) {
      ASSERT_EQ(sim.stats().bonds_intact, 1) << "broke early, at " << n;
      continue;
    }
    ASSERT_EQ(sim.stats().bonds_intact, 0) << "still intact at " << n;
    if (release) {
      EXPECT_NEAR(push(), 0.0, 1e-9 * rn) << "configuration " << n;
    } else {
      EXPECT_NEAR(push(), c.knc * (c.delta0 - s), 1e-6 * c.knc * c.delta0) << "configuration " << n;
    }
  }
  EXPECT_EQ(sim.stats().broken_tension, 1);
  if (!release) return;
  // Back from the farthest configuration, s_far = n_far dt v (evaluated by
  // the first step below): at s = s_far − m dt v the contact carries K_nc m dt v.
  sim.set_group_velocity(moving, -c.v * n0);
  for (int m = 0; m < 100; ++m) {
    sim.step();
    EXPECT_NEAR(push(), c.knc * m * c.dt * c.v, 1e-6 * c.knc * c.delta0) << "back step " << m;
  }
}

TEST(BondRelease, OverlapPushesApartByDefault2D) { overlapping_break<2>(false); }
TEST(BondRelease, OverlapPushesApartByDefault3D) { overlapping_break<3>(false); }
TEST(BondRelease, ReferenceKept2D) { overlapping_break<2>(true); }
TEST(BondRelease, ReferenceKept3D) { overlapping_break<3>(true); }

TEST(BondRelease, OnlyZeroOrOne) {
  Simulation<2> sim;
  Material mat = test::cimne("rock", 2600, 4e7, 4e7, 2e7, 1, 1, 0.5);
  mat.params["release"] = 0.5;
  EXPECT_THROW(sim.add_material(mat), InputError);
}

}  // namespace
}  // namespace demlab
