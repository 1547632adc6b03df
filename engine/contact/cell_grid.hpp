#pragma once
// Broad phase (monograph §3.7.3.5, "NBS"): a linked-cell grid with cells at
// least one largest diameter plus the Verlet skin wide, so every candidate
// pair lies in the same or a neighbouring cell. The pairs are found row by
// row: particle i against the particles j > i of its cell and the 8 (2D) or
// 26 (3D) cells around it, each row sorted, so the list comes out sorted by
// (i, j) without a global sort, and blocks of rows can run in parallel.
// Cost O(N) for bounded size ratios. The result is sorted so that contact
// history can be carried over by a linear merge and the force loop runs in
// a deterministic order.
#include <array>
#include <vector>

#include "engine/core/dim.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/laws/contact_law.hpp"

namespace demlab {

template <int D>
class CellGrid {
 public:
  using Vec = typename Dim<D>::Vec;
  // All pairs (i < j) with d − r_i − r_j < skin, sorted. With a pool, blocks
  // of rows run in parallel; the list is the same for any thread count.
  void find_pairs(const std::vector<Vec>& x, const std::vector<double>& r, double skin, std::vector<Pair>& out,
                  ThreadPool* pool = nullptr);

  // The particles listed cell by cell (cells as find_pairs bins them):
  // order[k] is the particle to put at k for a cache-friendly re-ordering.
  void cell_order(const std::vector<Vec>& x, const std::vector<double>& r, double skin, std::vector<int>& order);

  // Cell of each particle from the last call, for cache-friendly reordering.
  const std::vector<int>& cell_of() const { return cell_of_; }

 private:
  // Fills dims_, n_cells_, cell_of_, cell_start_ and sorted_ (particles by cell).
  void bin(const std::vector<Vec>& x, const std::vector<double>& r, double skin);

  // The pairs of the rows of block b, into block_pairs_[b].
  void find_rows(const std::vector<Vec>& x, const std::vector<double>& r, double skin, int b);

  std::array<int, D> dims_{};
  int n_cells_ = 0;
  std::vector<int> cell_of_, cell_start_, next_, sorted_;
  std::vector<std::vector<Pair>> block_pairs_;  // per block of rows: its pairs
  std::vector<std::vector<int>> block_row_;     // per block of rows: the row being filled
};

}  // namespace demlab
