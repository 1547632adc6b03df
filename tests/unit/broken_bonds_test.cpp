// The record of failed bonds (Simulation::broken_bonds): two bonded pairs far
// apart, one pulled apart along its bond (tension), one sheared across it.
// Each pair's particles are clamped, so the bond's relative displacement at
// configuration n is s = n Δt V in closed form (as in bond_failure_test.cpp):
//   tension: F_n = K_nt s, F_T = 0;
//   shear:   L = √(d0² + s²), |F_T| = K_T s d0 / L, F_n = K_nt s² / L.
// The strengths are set halfway between the forces at configurations n* − 1
// and n*, so the tension bond fails in the step that evaluates n*_t = 180 and
// the shear bond in the one that evaluates n*_s = 120: after n* + 1 steps.
// The record must hold exactly those two pairs (by stable particle id), with
// those modes and steps, shear first, and survive a checkpoint.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/checkpoint.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

TEST(BrokenBonds, RecordHoldsEachFailedPairWithItsModeAndStep) {
  using Vec = Eigen::Vector2d;
  const double knt = 4e7, kt = 1.5e7;  // [N/m²] per unit thickness
  const double r1 = 0.01, r2 = 0.013, g0 = 2e-5, v = 0.02, dt = 1e-6;
  const int nt = 180, ns = 120;
  const double d0 = r1 + r2 + g0;
  auto s_of = [&](int n) { return n * dt * v; };
  auto ft_shear = [&](int n) { return kt * s_of(n) * d0 / std::hypot(d0, s_of(n)); };
  const double rn = knt * (nt - 0.5) * dt * v;          // tension pair: F_n crosses R_n between 179 and 180
  const double rt = 0.5 * (ft_shear(ns - 1) + ft_shear(ns));
  ASSERT_LT(knt * s_of(ns + 5) * s_of(ns + 5) / d0, rn);  // the sheared pair stays far from R_n

  Simulation<2> sim(1.0);
  const int mat = sim.add_material(test::cimne("rock", 2600, 6e7, knt, kt, rn, rt, 0.5));
  const Vec n0 = test::unit<2>(Vec(0.8, 0.35)), t0 = test::perpendicular(n0);
  const Vec far(1.0, 0.0);  // the second pair, out of reach of the first
  const int a = sim.add_particle(Vec::Zero(), r1, mat);
  const int b = sim.add_particle(d0 * n0, r2, mat);
  const int c = sim.add_particle(far, r1, mat);
  const int d = sim.add_particle(far + d0 * n0, r2, mat);
  sim.add_group("fixed", {a, c});
  sim.add_group("pulled", {b}, n0 * v);
  sim.add_group("sheared", {d}, t0 * v);
  sim.set_time_step(dt);
  ASSERT_EQ(sim.create_bonds(1.01 * g0), 2);
  EXPECT_TRUE(sim.broken_bonds().empty());

  sim.step(nt + 10);
  ASSERT_EQ(sim.stats().broken_tension, 1);
  ASSERT_EQ(sim.stats().broken_shear, 1);
  const auto& rec = sim.broken_bonds();
  ASSERT_EQ(rec.size(), 2u);
  const auto& ids = sim.particles().id;
  // Shear first: it failed 60 steps earlier.
  EXPECT_EQ(rec[0].id_i, ids[c]);
  EXPECT_EQ(rec[0].id_j, ids[d]);
  EXPECT_EQ(rec[0].mode, static_cast<int64_t>(BreakMode::shear));
  EXPECT_EQ(rec[0].step, ns + 1);
  EXPECT_EQ(rec[1].id_i, ids[a]);
  EXPECT_EQ(rec[1].id_j, ids[b]);
  EXPECT_EQ(rec[1].mode, static_cast<int64_t>(BreakMode::tension));
  EXPECT_EQ(rec[1].step, nt + 1);

  // Part of the checkpointed state.
  ByteWriter w;
  sim.save_state(w);
  Simulation<2> back;
  ByteReader r(w.buffer().data(), w.buffer().size(), "test");
  back.load_state(r);
  ASSERT_EQ(back.broken_bonds().size(), 2u);
  EXPECT_EQ(back.broken_bonds()[1].step, nt + 1);
  EXPECT_EQ(back.broken_bonds()[0].mode, 1);
}

}  // namespace
}  // namespace demlab
