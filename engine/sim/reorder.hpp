#pragma once
// Particle removal and re-ordering change particle indices; every part that
// holds indices or per-particle arrays follows the same map (the store, the
// contact lists, the clamp groups, the Verlet reference positions, the
// thermal arrays). These are the maps and the array operations they share,
// and the schedule of the cell-order sort.
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace demlab {

class Archive;

// keep[i]: the new index of particle i of n, -1 if removed. Increasing over
// the kept ones, so every sorted (i, j) list stays sorted after remapping.
// Duplicates are ignored; an index out of range throws InputError. Empty when
// nothing is removed.
std::vector<int> removal_map(std::vector<int> indices, int n);

// a[i] moves to keep[i] (dropped when -1). Arrays of another length than keep
// (per-particle arrays not kept up to date) are left alone.
template <class A>
void compact_array(A& a, const std::vector<int>& keep) {
  if (a.size() != keep.size()) return;
  size_t o = 0;
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i] >= 0) a[o++] = a[i];
  a.resize(o);
}

// The element at order[k] moves to k. Arrays of another length are left alone.
template <class A>
void permute_array(A& a, const std::vector<int>& order) {
  if (a.size() != order.size()) return;
  std::remove_reference_t<A> out(a.size());
  for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}

// The inverse of a permutation: rank[order[k]] = k.
void rank_of(const std::vector<int>& order, std::vector<int>& rank);

// When the particles are re-ordered cell by cell: at the next contact search
// after set_interval(k > 0), then every k-th search; never with k = 0.
struct SortSchedule {
  int interval = 0;  // re-order every k-th rebuild, 0: never
  int since = -1;    // rebuilds since the last sort, -1: due at the next rebuild

  void set_interval(int rebuilds);  // throws InputError for k < 0
  bool due() const { return interval > 0 && (since < 0 || since >= interval); }
  void sorted() { since = 0; }
  void rebuilt() {
    if (since >= 0) ++since;
  }
  void serialize(Archive& ar);  // interval, since (int32 each)
};

}  // namespace demlab
