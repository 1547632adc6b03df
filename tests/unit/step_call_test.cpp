// Simulation::step(n) computes the instantaneous values (kinetic and elastic
// energy, mean contact force, unbalanced ratio) on its last step only, the
// only step whose values can be read. The reference: the same run made of n
// calls step(1), each of which computes them. After the same steps both must
// hold the same bits in the whole state, in every energy and every statistic;
// a skipped sum that leaked into the dynamics, or an instantaneous value left
// over from an earlier step, breaks it.
#include <gtest/gtest.h>

#include <random>

#include "engine/io/archive.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

// The CIMNE law: a bonded block crushed against a side wall under gravity
// and local damping (bonds break, contacts slide, the lists are rebuilt).
template <int D>
void crushed_block(Simulation<D>& sim, int threads) {
  using Vec = typename Dim<D>::Vec;
  sim.set_threads(threads);
  test::bonded_crush(sim, D == 2 ? std::array<int, 3>{20, 1, 14} : std::array<int, 3>{7, 6, 6});
  Vec side = Vec::Zero();
  side[0] = -0.98e-3;
  sim.add_wall(side, Vec::UnitX(), Vec::Zero(), "side");
  Vec g = Vec::Zero();
  g[D - 1] = -9.81;
  sim.set_gravity(g);
  sim.set_damping({GlobalDamping::kLocal, 0.3, 0.3});
}

// Hertz–Mindlin: a loose heap of spheres falling onto a floor, viscous damping.
void falling_heap(Simulation<3>& sim, int threads) {
  sim.set_threads(threads);
  const int mat = sim.add_material({"glass", 2650, "hertz_mindlin", {{"E", 5e7}, {"nu", 0.25}, {"mu", 0.4}, {"e", 0.6}}});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double r = 1e-3;
  for (int c = 0; c < 8; ++c)
    for (int b = 0; b < 8; ++b)
      for (int a = 0; a < 8; ++a)
        sim.add_particle(Eigen::Vector3d(2.05 * r * a, 2.05 * r * b, r + 2.05 * r * c) + 0.02 * r * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                         r * (1 + 0.05 * u(rng)), mat);
  sim.add_wall(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), "floor");
  sim.set_gravity(Eigen::Vector3d(0, 0, -9.81));
  sim.set_damping({GlobalDamping::kViscous, 5.0, 5.0});
  // Thrown at the floor: within a few hundred steps it bounces, collides and rests in part.
  for (Eigen::Vector3d& v : sim.particles().v) v = Eigen::Vector3d(0, 0, -0.5);
}

template <int D, class Build>
void one_call_equals_single_steps(Build build, int threads, int64_t steps) {
  Simulation<D> one_call, single;
  build(one_call, threads);
  build(single, threads);
  one_call.step(steps);
  for (int64_t s = 0; s < steps; ++s) single.step(1);
  // Something to compare: contacts carry force and the values are not zero.
  ASSERT_GT(single.stats().contacts, 5);
  ASSERT_GT(single.stats().wall_contacts, 0);
  ASSERT_GT(single.energy().elastic, 0.0);
  ASSERT_GT(single.energy().kinetic_translation, 0.0);
  ASSERT_GT(single.energy().kinetic_rotation, 0.0);
  ASSERT_GT(single.stats().mean_contact_force, 0.0);
  ASSERT_GT(single.stats().unbalanced_ratio, 0.0);
  // The whole state, as a checkpoint holds it (particles, contact histories,
  // walls, groups, energies, statistics), member by member.
  EXPECT_EQ(first_difference(one_call.digest(), single.digest()), "");
}

TEST(StepCall, OneCallEqualsSingleStepsCimne2D) {
  one_call_equals_single_steps<2>(crushed_block<2>, 1, 400);
}
TEST(StepCall, OneCallEqualsSingleStepsCimne3D) {
  one_call_equals_single_steps<3>(crushed_block<3>, 1, 300);
}
TEST(StepCall, OneCallEqualsSingleStepsCimne3DTwoThreads) {
  one_call_equals_single_steps<3>(crushed_block<3>, 2, 300);
}
TEST(StepCall, OneCallEqualsSingleStepsHertzMindlin) {
  one_call_equals_single_steps<3>(falling_heap, 1, 1000);
}

// The bonded block had broken bonds in the steps compared (else the check of
// the breakage energy above compares zeros).
TEST(StepCall, TheCimneCaseBreaksBonds) {
  Simulation<3> sim;
  crushed_block<3>(sim, 1);
  sim.step(300);
  EXPECT_GT(sim.stats().broken_tension + sim.stats().broken_shear, 0);
  EXPECT_GT(sim.energy().bond_breakage, 0.0);
  EXPECT_GT(sim.energy().friction, 0.0);
}

}  // namespace
}  // namespace demlab
