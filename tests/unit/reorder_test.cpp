// Removal and re-ordering maps (engine/sim/reorder.hpp): the removal map
// keeps order and refuses indices out of range, arrays follow a map only
// when they are per-particle, and the sort schedule is due at the first
// rebuild after it is set, then every k-th.
#include <gtest/gtest.h>

#include "engine/core/error.hpp"
#include "engine/sim/reorder.hpp"

namespace demlab {
namespace {

TEST(Reorder, RemovalMapKeepsTheOrder) {
  EXPECT_EQ(removal_map({3, 1, 3}, 5), (std::vector<int>{0, -1, 1, -1, 2}));
  EXPECT_TRUE(removal_map({}, 5).empty());
  EXPECT_THROW(removal_map({5}, 5), InputError);
  EXPECT_THROW(removal_map({-1}, 5), InputError);
}

TEST(Reorder, ArraysFollowOnlyWhenPerParticle) {
  std::vector<double> a{10, 11, 12, 13}, stale{1, 2};
  compact_array(a, {0, -1, 1, 2});
  EXPECT_EQ(a, (std::vector<double>{10, 12, 13}));
  compact_array(stale, {0, -1, 1, 2});
  EXPECT_EQ(stale.size(), 2u);
  std::vector<int> order{2, 0, 1}, rank;
  permute_array(a, order);
  EXPECT_EQ(a, (std::vector<double>{13, 10, 12}));
  rank_of(order, rank);
  EXPECT_EQ(rank, (std::vector<int>{1, 2, 0}));
}

TEST(Reorder, SortScheduleIsDueAtTheNextRebuildThenEveryKth) {
  SortSchedule s;
  EXPECT_FALSE(s.due()) << "off by default";
  s.set_interval(3);
  EXPECT_TRUE(s.due());
  s.sorted();
  int sorts = 0;
  for (int rebuild = 0; rebuild < 9; ++rebuild) {
    if (s.due()) {
      s.sorted();
      ++sorts;
    }
    s.rebuilt();
  }
  EXPECT_EQ(sorts, 2);
  EXPECT_THROW(s.set_interval(-1), InputError);
}

}  // namespace
}  // namespace demlab
