// Threads change nothing. A bonded block crushed until bonds break, pressed
// against a side wall, under gravity and local damping, re-sorted every 3rd
// rebuild, runs on 1, 2 and 3 threads, and every particle array, the
// energies, the step statistics and the wall and group forces must agree to
// the bit. One thread scatters the forces straight into the particles; more
// threads scatter only from the first contact block touching a particle and
// pass the later blocks' contributions through slots, gathered afterwards:
// two code paths, so the test compares the gather with an independent
// reference. The specimens span two blocks of the parallel passes (2048
// particles; the contact blocks follow them), so blocks really go to
// different threads; a second case spreads the contacts over three laws,
// whose blocks are numbered across the laws.
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/io/archive.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

template <int D>
void build(Simulation<D>& sim, int threads, bool two_laws) {
  using Vec = typename Dim<D>::Vec;
  sim.set_threads(threads);
  test::bonded_crush(sim, D == 2 ? std::array<int, 3>{60, 1, 40} : std::array<int, 3>{16, 12, 14}, 7, two_laws);
  Vec side = Vec::Zero();
  side[0] = -0.98e-3;  // the left column overlaps it by up to ~5 % of r
  sim.add_wall(side, Vec::UnitX(), Vec::Zero(), "side");
  // And a floor under the bottom layer. The side wall touches particles of
  // both particle blocks, so that wall contacts are shared too.
  Vec floor = Vec::Zero(), up = Vec::Zero();
  floor[D - 1] = -0.98e-3;
  up[D - 1] = 1.0;
  sim.add_wall(floor, up, Vec::Zero(), "floor");
  Vec g = Vec::Zero();
  g[D - 1] = -9.81;
  sim.set_gravity(g);
  sim.set_damping({GlobalDamping::kLocal, 0.3, 0.3});
  sim.set_sort_interval(3);
}

template <int D>
void same_bits_for_any_thread_count(int64_t steps, bool two_laws = false) {
  Simulation<D> one;
  build(one, 1, two_laws);
  one.step(steps);
  ASSERT_GT(one.particles().size(), 2048);
  int contacts = 0;
  for (int k = 0; k < one.law_count(); ++k) contacts += one.contacts(k).size();
  ASSERT_GT(contacts, 4096);
  if (two_laws) {
    ASSERT_EQ(one.law_count(), 3);
    for (int k = 0; k < 3; ++k) ASSERT_GT(one.contacts(k).size(), 100) << "law " << k;
  }
  ASSERT_GT(one.stats().broken_tension + one.stats().broken_shear, 0) << "no bond broke: the test sees too little";
  ASSERT_GT(one.stats().rebuilds, 5);
  ASSERT_GT(one.stats().wall_contacts, 0);
  {  // wall contacts in both particle blocks, so in jobs run by different threads
    bool first_block = false, second_block = false;
    for (int k = 0; k < one.law_count(); ++k)
      for (const WallPair& w : one.wall_contacts(k).pairs) (w.i < 2048 ? first_block : second_block) = true;
    ASSERT_TRUE(first_block && second_block);
  }
  for (int threads : {2, 3}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    Simulation<D> many;
    build(many, threads, two_laws);
    EXPECT_EQ(many.threads(), threads);
    many.step(steps);
    // The whole state, as a checkpoint holds it (particles, contact
    // histories, walls, groups, energies, statistics), member by member.
    EXPECT_EQ(first_difference(one.digest(), many.digest()), "");
  }
}

TEST(Parallel, SameBitsForAnyThreadCount2D) { same_bits_for_any_thread_count<2>(800); }
TEST(Parallel, SameBitsForAnyThreadCount3D) { same_bits_for_any_thread_count<3>(1200); }
TEST(Parallel, SameBitsForAnyThreadCountThreeLaws2D) { same_bits_for_any_thread_count<2>(800, true); }
TEST(Parallel, SameBitsForAnyThreadCountThreeLaws3D) { same_bits_for_any_thread_count<3>(1200, true); }

TEST(Parallel, ThreadsBelowOneAreRefused) {
  Simulation<3> sim;
  EXPECT_THROW(sim.set_threads(0), InputError);
}

}  // namespace
}  // namespace demlab
