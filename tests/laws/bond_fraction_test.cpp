// create_bonds with a fraction below 1 (the protocol library's bond_fraction):
// on a square lattice of touching discs, whose 2 n (n − 1) lattice pairs are
// all within the tolerance, the number bonded is binomial about fraction × all;
// a pair's draw is its own (a smaller fraction's bonds are a subset of a
// larger one's under the same seed, another seed draws other pairs);
// fraction 1 is the plain call; a fraction outside (0, 1] is refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

constexpr int kSide = 40;  // 40 × 40 discs: 2 × 40 × 39 = 3,120 lattice pairs

void touching_square_lattice(Simulation<2>& sim) {
  const double r = 1e-3;
  const int id = sim.add_material(test::cimne("rock", 2600, 1e9, 1e9, 3e8, 100.0, 100.0, 0.5));
  for (int a = 0; a < kSide; ++a)
    for (int b = 0; b < kSide; ++b) sim.add_particle(Dim<2>::Vec(2 * r * a, 2 * r * b), r, id);
  sim.set_time_step(1e-7);
}

// The particle-id pairs bonded after create_bonds(1e-9, fraction, seed).
std::set<std::pair<int64_t, int64_t>> bonded(double fraction, uint64_t seed, int64_t* made = nullptr) {
  Simulation<2> sim;
  touching_square_lattice(sim);
  const int64_t n = sim.create_bonds(1e-9, fraction, seed);
  if (made) *made = n;
  std::set<std::pair<int64_t, int64_t>> out;
  const auto& c = sim.contacts(0);
  const int stride = sim.law(0).history_size();
  const auto& id = sim.particles().id;
  for (int k = 0; k < c.size(); ++k)
    if (c.history[static_cast<size_t>(k) * stride] != 0.0)  // cimne_bonded's bond flag β
      out.insert(std::minmax(id[c.pairs[k].i], id[c.pairs[k].j]));
  return out;
}

TEST(BondFraction, EveryLatticePairIsBondedAtFractionOne) {
  int64_t made = 0;
  const auto all = bonded(1.0, 5, &made);
  EXPECT_EQ(made, 2 * kSide * (kSide - 1));
  EXPECT_EQ(static_cast<int64_t>(all.size()), made);
  Simulation<2> plain;
  touching_square_lattice(plain);
  EXPECT_EQ(plain.create_bonds(1e-9), made);  // the call without a fraction
}

TEST(BondFraction, TheCountIsBinomialAboutTheFraction) {
  const double all = 2.0 * kSide * (kSide - 1);
  for (const double f : {0.25, 0.5, 0.8})
    for (const uint64_t seed : {1u, 2u, 3u}) {
      int64_t made = 0;
      bonded(f, seed, &made);
      const double sd = std::sqrt(all * f * (1 - f));
      EXPECT_NEAR(static_cast<double>(made), f * all, 4 * sd) << "fraction " << f << ", seed " << seed;
    }
}

TEST(BondFraction, ASmallerFractionsBondsAreASubsetAndAnotherSeedDrawsOthers) {
  const auto few = bonded(0.3, 11), more = bonded(0.6, 11), other = bonded(0.3, 12);
  EXPECT_TRUE(std::includes(more.begin(), more.end(), few.begin(), few.end()));
  EXPECT_GT(more.size(), few.size());
  std::vector<std::pair<int64_t, int64_t>> shared;
  std::set_intersection(few.begin(), few.end(), other.begin(), other.end(), std::back_inserter(shared));
  // two independent draws of 30 % share about 9 % of the pairs, not 30 %
  EXPECT_LT(static_cast<double>(shared.size()), 0.5 * few.size());
}

TEST(BondFraction, AFractionOutsideZeroToOneIsRefused) {
  for (const double f : {0.0, -0.5, 1.5, std::nan("")}) {
    Simulation<2> sim;
    touching_square_lattice(sim);
    try {
      sim.create_bonds(1e-9, f, 1);
      ADD_FAILURE() << "fraction " << f << " was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("expected in (0, 1]")) << f;
    }
  }
}

}  // namespace
}  // namespace demlab
