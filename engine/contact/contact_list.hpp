#pragma once
// The contacts of one law: pairs sorted by (i, j) and their history in one
// flat block (stride = the law's history size). On a Verlet rebuild the new
// candidate set is merged with the old list in one linear pass: history of
// surviving pairs is carried over, new pairs start from zero, and old pairs
// that left the range are dropped unless their persistent slot is set
// (an intact bond must never be lost to a rebuild).
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/thread_pool.hpp"
#include "engine/laws/contact_law.hpp"

namespace demlab {

// The first pair of a list sorted by particle i whose particle i is at least i.
template <class P>
size_t first_row(const std::vector<P>& list, int i) {
  return std::lower_bound(list.begin(), list.end(), i, [](const P& p, int v) { return p.i < v; }) - list.begin();
}

inline uint64_t pair_key(const Pair& p) { return static_cast<uint64_t>(p.i) << 32 | static_cast<uint32_t>(p.j); }
inline uint64_t pair_key(const WallPair& p) {
  return static_cast<uint64_t>(p.i) << 32 | static_cast<uint32_t>(p.wall);
}

inline bool remap_pair(Pair& p, const std::vector<int>& keep) {
  p.i = keep[p.i];
  p.j = keep[p.j];
  return p.i >= 0 && p.j >= 0;
}
inline bool remap_pair(WallPair& p, const std::vector<int>& keep) {
  p.i = keep[p.i];
  return p.i >= 0;
}

// After a re-ordering (rank[i]: the new index of particle i); true when the
// pair had to be turned round to keep i < j.
inline bool rank_pair(Pair& p, const std::vector<int>& rank) {
  const int i = rank[p.i], j = rank[p.j];
  p.i = std::min(i, j);
  p.j = std::max(i, j);
  return i > j;
}
inline bool rank_pair(WallPair& p, const std::vector<int>& rank) {
  p.i = rank[p.i];
  return false;
}

template <class P>
struct ContactList {
  std::vector<P> pairs;
  std::vector<double> history;
  int stride = 0;
  int persistent = -1;

  int size() const { return static_cast<int>(pairs.size()); }
  double* hist(int k) { return history.data() + static_cast<size_t>(k) * stride; }

  // After a particle removal: keep[i] is the new index of particle i or -1.
  // Contacts of removed particles are closed (dropped with their history);
  // the map is increasing, so the list stays sorted.
  void remap(const std::vector<int>& keep) {
    size_t o = 0;
    for (size_t k = 0; k < pairs.size(); ++k) {
      P pr = pairs[k];
      if (!remap_pair(pr, keep)) continue;
      pairs[o] = pr;
      std::copy(history.begin() + k * stride, history.begin() + (k + 1) * stride, history.begin() + o * stride);
      ++o;
    }
    pairs.resize(o);
    history.resize(o * stride);
  }

  // After a re-ordering of the particles (rank[i]: the new index of particle
  // i): a pair whose order flipped is turned round, turn(h) exchanging the
  // roles of its two particles in its history, and the list is sorted again.
  template <class Turn>
  void reorder(const std::vector<int>& rank, Turn turn) {
    const size_t n = pairs.size();
    order_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      if (rank_pair(pairs[k], rank)) turn(hist(static_cast<int>(k)));
      order_[k] = {pair_key(pairs[k]), k};
    }
    std::sort(order_.begin(), order_.end());
    new_pairs_.resize(n);
    new_history_.resize(n * stride);
    for (size_t k = 0; k < n; ++k) {
      const size_t from = order_[k].second;
      new_pairs_[k] = pairs[from];
      std::copy(history.begin() + from * stride, history.begin() + (from + 1) * stride,
                new_history_.begin() + k * stride);
    }
    pairs.swap(new_pairs_);
    history.swap(new_history_);
  }

  // fresh must be sorted by key. Two passes: where each entry of the new
  // list comes from, then one copy into arrays sized once. (A push_back and
  // an insert per contact made the merge cost 12 ms per rebuild of a
  // 20,000-sphere packing, 4 % of the step loop on two threads, serial.)
  // Both lists are sorted by particle i, so they cut into blocks of rows
  // that merge independently: with a pool, the blocks run in parallel, and
  // the list is the same as without.
  void merge(const std::vector<P>& fresh, ThreadPool* pool = nullptr) {
    const int rows = std::max(pairs.empty() ? 0 : pairs.back().i + 1, fresh.empty() ? 0 : fresh.back().i + 1);
    const int blocks = pool ? std::max(1, (rows + kMergeRows - 1) / kMergeRows) : 1;
    if (static_cast<int>(blocks_.size()) < blocks) blocks_.resize(blocks);
    for (int b = 0; b < blocks; ++b) {
      MergeBlock& m = blocks_[b];
      m.old_begin = b == 0 ? 0 : blocks_[b - 1].old_end;
      m.fresh_begin = b == 0 ? 0 : blocks_[b - 1].fresh_end;
      m.old_end = b + 1 == blocks ? pairs.size() : first_row(pairs, (b + 1) * kMergeRows);
      m.fresh_end = b + 1 == blocks ? fresh.size() : first_row(fresh, (b + 1) * kMergeRows);
    }
    for_each_block(pool, blocks, [&](int b) { find_sources(fresh, blocks_[b]); });
    size_t n = 0;
    for (int b = 0; b < blocks; ++b) {
      blocks_[b].out_begin = n;
      n += blocks_[b].source.size();
    }
    new_pairs_.resize(n);
    new_history_.resize(n * static_cast<size_t>(stride));
    for_each_block(pool, blocks, [&](int b) { copy_sources(fresh, blocks_[b]); });
    pairs.swap(new_pairs_);
    history.swap(new_history_);
  }

 private:
  static constexpr int kMergeRows = 2048;  // rows (particles i) per block of a parallel merge

  struct MergeBlock {
    size_t old_begin = 0, old_end = 0, fresh_begin = 0, fresh_end = 0, out_begin = 0;
    std::vector<int64_t> source;  // per new entry: old index, or ~index in fresh
  };

  void find_sources(const std::vector<P>& fresh, MergeBlock& m) const {
    m.source.clear();
    m.source.reserve(m.fresh_end - m.fresh_begin + 16);
    size_t a = m.old_begin, b = m.fresh_begin;
    const size_t na = m.old_end, nb = m.fresh_end;
    while (a < na || b < nb) {
      const uint64_t ka = a < na ? pair_key(pairs[a]) : UINT64_MAX;
      const uint64_t kb = b < nb ? pair_key(fresh[b]) : UINT64_MAX;
      if (ka == kb) {
        m.source.push_back(static_cast<int64_t>(a++));
        ++b;
      } else if (ka < kb) {
        if (persistent >= 0 && history[a * stride + persistent] != 0.0) m.source.push_back(static_cast<int64_t>(a));
        ++a;
      } else {
        m.source.push_back(~static_cast<int64_t>(b++));  // new: negative
      }
    }
  }

  void copy_sources(const std::vector<P>& fresh, const MergeBlock& m) {
    const size_t w = static_cast<size_t>(stride);
    for (size_t k = 0; k < m.source.size(); ++k) {
      const int64_t from = m.source[k];
      const size_t to = m.out_begin + k;
      double* h = new_history_.data() + to * w;
      if (from >= 0) {
        new_pairs_[to] = pairs[from];
        const double* old = history.data() + static_cast<size_t>(from) * w;
        for (size_t c = 0; c < w; ++c) h[c] = old[c];
      } else {
        new_pairs_[to] = fresh[~from];
        for (size_t c = 0; c < w; ++c) h[c] = 0.0;
      }
    }
  }

  std::vector<P> new_pairs_;
  std::vector<double> new_history_;
  std::vector<std::pair<uint64_t, size_t>> order_;
  std::vector<MergeBlock> blocks_;
};

}  // namespace demlab
