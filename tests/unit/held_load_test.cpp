// Walls that hold a load (engine/walls/held_load.hpp), against hand values:
//   - a disc between a fixed floor and a lid holding N: the lid's reaction is
//     N on every step (the disc falls, bounces, settles) to round-off, and
//     at rest both overlaps are N/K_nc, so the lid sits at 2r − 2N/K_nc;
//   - the lid moved in a step is paid for: the energy ledger's balance
//     (kinetic + elastic + dissipated − external work) stays at its start to
//     round-off without damping, where the wall's work is what it does;
//   - a lid that first touches nothing closes on the disc within a step
//     once the disc is within the list's reach, and holds N from then on;
//   - the load that asks for more than a step's travel is counted, not met;
//   - released (load < 0), the lid stays where it was.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

constexpr double kR = 0.01, kRho = 2500, kKnc = 1e7;
using V = Eigen::Vector2d;

struct Press {
  Simulation<2> sim;
  int floor = 0, lid = 0, disc = 0;
};

// A disc resting on the floor at y = 0, the lid above it at `lid_gap` over its top.
void build(Press& s, double xi, double lid_gap) {
  const int mat = s.sim.add_material(test::cimne("m", kRho, kKnc, kKnc, 0.5 * kKnc, 1e6, 1e6, 0.5, xi));
  s.disc = s.sim.add_particle(V(0.0, kR), kR, mat);
  s.floor = s.sim.add_wall(V(0.0, 0.0), V(0.0, 1.0));
  s.lid = s.sim.add_wall(V(0.0, 2 * kR + lid_gap), V(0.0, -1.0));
}

double lid_load(Press& s) { return -s.sim.walls()[s.lid].force.dot(s.sim.walls()[s.lid].normal); }

TEST(HeldLoad, TheLidHoldsItsLoadEveryStepAndSettlesWhereTheSpringsSay) {
  Press s;
  build(s, 0.3, 0.0);
  const double N = 50.0;
  s.sim.set_wall_load(s.lid, N);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    s.sim.step();
    worst = std::max(worst, std::abs(lid_load(s) - N) / N);
  }
  EXPECT_LT(worst, 1e-12) << "the lid's reaction left N";
  EXPECT_EQ(s.sim.stats().held_out_of_reach, 0);
  // at rest: floor overlap N/K_nc (no gravity: the lid's push alone), lid overlap N/K_nc
  EXPECT_NEAR(s.sim.particles().x[s.disc].y(), kR - N / kKnc, 1e-9 * kR);
  EXPECT_NEAR(s.sim.walls()[s.lid].point.y(), 2 * kR - 2 * N / kKnc, 1e-9 * kR);
  EXPECT_NEAR(s.sim.walls()[s.floor].force.y(), -N, 1e-6 * N);
}

// The largest |balance − start| over the largest kinetic + elastic energy,
// no damping, at a time step `fraction` of the critical one, over 64,000
// steps × 0.05/fraction: with the lid holding a load that swings between 20
// and 50 N over 800 such steps (held), or with the lid fixed at 4 μm into
// the disc, which rings (the integrator's own error, for reference).
double ledger_error(double fraction, bool held) {
  Press s;
  build(s, 0.0, held ? 0.0 : -4e-6);
  s.sim.set_time_step_fraction(fraction);
  s.sim.step();
  const double start = s.sim.energy().balance();
  const int steps = static_cast<int>(64000 * 0.05 / fraction), period = static_cast<int>(800 * 0.05 / fraction);
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < steps; ++k) {
    if (held) s.sim.set_wall_load(s.lid, 35.0 - 15.0 * std::cos(2 * M_PI * k / period));
    s.sim.step();
    worst = std::max(worst, std::abs(s.sim.energy().balance() - start));
    scale = std::max(scale, s.sim.energy().kinetic() + s.sim.energy().elastic);
  }
  EXPECT_GT(scale, 0.0);
  return worst / scale;
}

// Bounded as the integrator's own error with a fixed lid, and shrinking as
// Δt² (a quarter of the step: a sixteenth of the error). A work that
// missed part of the jumps' cost would leave an error that grows step by
// step and does not shrink with Δt.
TEST(HeldLoad, TheLidsJumpsArePaidForInTheEnergyLedger) {
  const double coarse = ledger_error(0.2, true), fine = ledger_error(0.05, true);
  const double fixed = ledger_error(0.2, false);
  EXPECT_LT(coarse, fixed) << "held " << coarse << ", fixed lid " << fixed;
  EXPECT_LT(fine, coarse / 10) << "coarse " << coarse << ", fine " << fine;
}

TEST(HeldLoad, ALidAboveTheDiscClosesOnItWithinTheListsReach) {
  Press s;
  build(s, 0.3, 0.0);
  // the lid holds nothing first: moved off by a hair, then asked for 10 N
  s.sim.walls()[s.lid].point = V(0.0, 2 * kR + 1e-6 * kR);
  s.sim.step();
  ASSERT_EQ(lid_load(s), 0.0);
  ASSERT_EQ(s.sim.stats().wall_contacts, 1) << "the floor's only";
  s.sim.set_wall_load(s.lid, 10.0);
  s.sim.step();
  EXPECT_NEAR(lid_load(s), 10.0, 1e-10);
  EXPECT_EQ(s.sim.stats().wall_contacts, 2);
  EXPECT_LT(s.sim.walls()[s.lid].point.y(), 2 * kR) << "it moved onto the disc";
}

TEST(HeldLoad, ALoadBeyondAStepsTravelIsCountedNotMet) {
  Press s;
  build(s, 0.3, 0.0);
  s.sim.set_wall_load(s.lid, 1e9);  // K_nc × a tenth of the skin is far below it
  s.sim.step();
  EXPECT_LT(lid_load(s), 1e9);
  EXPECT_EQ(s.sim.stats().held_out_of_reach, 1);
}

TEST(HeldLoad, AReleasedLidStaysWhereItWas) {
  Press s;
  build(s, 0.3, 0.0);
  s.sim.set_wall_load(s.lid, 30.0);
  s.sim.step(200);
  const double y = s.sim.walls()[s.lid].point.y();
  s.sim.set_wall_load(s.lid, -1.0);
  EXPECT_LT(s.sim.walls()[s.lid].held_load, 0.0);
  s.sim.step(200);
  EXPECT_EQ(s.sim.walls()[s.lid].point.y(), y);
}

TEST(HeldLoad, BadLoadsAreRefused) {
  Press s;
  build(s, 0.3, 0.0);
  EXPECT_THROW(s.sim.set_wall_load(s.lid, NAN), InputError);
  EXPECT_THROW(s.sim.set_wall_load(7, 1.0), InputError);
}

}  // namespace
}  // namespace demlab
