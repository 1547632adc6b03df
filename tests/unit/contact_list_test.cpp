// ContactList::merge, the Verlet rebuild's carry-over of contact history,
// against a reference built from a std::map: the new list holds every fresh
// pair plus every old pair whose persistent slot is set (an intact bond),
// sorted by key; an old pair keeps its history, a new one starts from zeros.
// Random lists of up to 3,000 pairs, with and without a persistent slot;
// and the parallel merge (blocks of 2,048 rows on a pool), with rows spread
// over several blocks and some blocks empty, against the same reference.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "engine/contact/contact_list.hpp"
#include "engine/core/thread_pool.hpp"

namespace demlab {
namespace {

Pair make(int i, int j) { return Pair{i, j}; }
WallPair make_wall(int i, int w) { return WallPair{i, w}; }

// Distinct sorted keys drawn from a small key space, so old and fresh
// overlap: 301 rows, particles 0..300, or (spread) rows 0, 10, ..., 1490
// and 9000, 9020, ..., 12000, which leaves the blocks of rows 2048..8191
// empty.
template <class P, class Make>
std::vector<P> random_pairs(std::mt19937_64& rng, int count, Make make_pair, bool spread) {
  std::uniform_int_distribution<int> first(0, 300), second(0, 40);
  std::set<uint64_t> keys;
  while (static_cast<int>(keys.size()) < count) {
    const int row = first(rng);
    const int i = !spread ? row : row < 150 ? 10 * row : 6000 + 20 * row;
    const P p = make_pair(i, second(rng));
    keys.insert(pair_key(p));
  }
  std::vector<P> out;
  for (uint64_t k : keys) out.push_back(make_pair(static_cast<int>(k >> 32), static_cast<int>(k & 0xffffffffu)));
  return out;
}

template <class P, class Make>
void merge_matches_reference(uint64_t seed, int stride, int persistent, Make make_pair, int threads = 1,
                             bool spread = false) {
  std::unique_ptr<ThreadPool> pool = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> size(0, 3000);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  ContactList<P> list;
  list.stride = stride;
  list.persistent = persistent;
  // Several rebuilds in a row: the list's spare buffers are reused between them.
  for (int round = 0; round < 6; ++round) {
    for (double& h : list.history) h = value(rng);
    if (persistent >= 0)
      for (int k = 0; k < list.size(); ++k) list.hist(k)[persistent] = (rng() % 3 == 0) ? 1.0 : 0.0;
    std::map<uint64_t, std::vector<double>> expected;
    for (int k = 0; k < list.size(); ++k)
      if (persistent >= 0 && list.hist(k)[persistent] != 0.0)
        expected[pair_key(list.pairs[k])].assign(list.hist(k), list.hist(k) + stride);
    const std::vector<P> fresh = random_pairs<P>(rng, size(rng), make_pair, spread);
    std::map<uint64_t, const double*> old;
    for (int k = 0; k < list.size(); ++k) old[pair_key(list.pairs[k])] = list.hist(k);
    for (const P& p : fresh) {
      const auto it = old.find(pair_key(p));
      if (it != old.end())
        expected[pair_key(p)].assign(it->second, it->second + stride);
      else
        expected[pair_key(p)].assign(stride, 0.0);
    }

    list.merge(fresh, pool.get());

    ASSERT_EQ(list.size(), static_cast<int>(expected.size())) << "round " << round;
    ASSERT_EQ(list.history.size(), expected.size() * stride) << "round " << round;
    int k = 0;
    for (const auto& [key, hist] : expected) {
      ASSERT_EQ(pair_key(list.pairs[k]), key) << "round " << round << ", entry " << k;
      for (int c = 0; c < stride; ++c)
        ASSERT_EQ(list.hist(k)[c], hist[c]) << "round " << round << ", entry " << k << ", slot " << c;
      ++k;
    }
  }
}

TEST(ContactListMerge, PairsWithABondSlot) { merge_matches_reference<Pair>(11, 10, 0, make); }
TEST(ContactListMerge, PairsWithoutPersistentSlot) { merge_matches_reference<Pair>(12, 4, -1, make); }
TEST(ContactListMerge, WallPairs) { merge_matches_reference<WallPair>(13, 3, -1, make_wall); }
TEST(ContactListMerge, SpreadRowsOneThread) { merge_matches_reference<Pair>(14, 10, 0, make, 1, true); }
TEST(ContactListMerge, SpreadRowsTwoThreads) { merge_matches_reference<Pair>(15, 10, 0, make, 2, true); }
TEST(ContactListMerge, SpreadRowsThreeThreads) { merge_matches_reference<Pair>(16, 4, -1, make, 3, true); }
TEST(ContactListMerge, SpreadWallPairsTwoThreads) { merge_matches_reference<WallPair>(17, 3, -1, make_wall, 2, true); }

}  // namespace
}  // namespace demlab
