#pragma once
// A bonded pair whose particle `moving` is pulled along n0 at v from rest,
// the other clamped: at configuration n the bond carries k n Δt v, until the
// configuration n_star where it must have broken in tension, and nothing
// after (the pair then apart). Checked for n_star + after configurations.
#include <gtest/gtest.h>

#include "engine/sim/simulation.hpp"

namespace demlab::test {

template <int D>
void expect_pull_to_break(Simulation<D>& sim, int moving, const typename Dim<D>::Vec& n0, double k, double dt,
                          double v, int n_star, double strength, int after) {
  sim.set_group_velocity(moving, v * n0);
  for (int n = 0; n < n_star + after; ++n) {
    sim.step();  // configuration n of the pull
    const double f = -sim.groups()[moving].force.dot(n0);
    if (n < n_star) {
      ASSERT_EQ(sim.stats().bonds_intact, 1) << "broke early, at configuration " << n;
      EXPECT_NEAR(f, k * n * dt * v, 1e-9 * strength) << "configuration " << n;
    } else {
      ASSERT_EQ(sim.stats().bonds_intact, 0) << "still intact at configuration " << n;
      EXPECT_EQ(f, 0.0);  // apart: no force
    }
  }
  EXPECT_EQ(sim.stats().broken_tension, 1);
}

}  // namespace demlab::test
