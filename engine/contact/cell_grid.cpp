#include "engine/contact/cell_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace demlab {
namespace {

constexpr int kRowBlock = 2048;  // particles per block of rows

}  // namespace

template <int D>
void CellGrid<D>::bin(const std::vector<Vec>& x, const std::vector<double>& r, double skin) {
  const int n = static_cast<int>(x.size());
  Vec lo = x[0], hi = x[0];
  double r_max = 0.0;
  for (int i = 0; i < n; ++i) {
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
    r_max = std::max(r_max, r[i]);
  }
  double h = 2.0 * r_max + skin;
  // A few particles far away would make a dense grid huge: widen the cells
  // until the grid has at most a few cells per particle. The cell counts are
  // worked out in double: a particle flung far away (a diverging run, before
  // its position becomes non-finite) must not overflow an int. An extent too
  // large for a double is capped, which still ends in a one-cell grid.
  std::array<int, D>& dims = dims_;
  Vec extent;
  for (int a = 0; a < D; ++a) extent[a] = std::min(hi[a] - lo[a], std::numeric_limits<double>::max());
  const double max_cells = 4.0 * n + 64.0;
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < D; ++a) cells *= std::floor(extent[a] / h) + 1.0;
    if (cells <= max_cells) break;
    h *= std::pow(cells / max_cells, 1.0 / D) * 1.01;  // h = inf when cells overflowed: one cell
  }
  int n_cells = 1;
  for (int a = 0; a < D; ++a) {
    dims[a] = static_cast<int>(std::floor(extent[a] / h)) + 1;
    n_cells *= dims[a];
  }
  const double inv_h = 1.0 / h;

  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  for (int i = 0; i < n; ++i) {
    int c = 0, stride = 1;
    for (int a = 0; a < D; ++a) {
      // In double first: with a one-cell grid (inv_h = 0) an overflowed offset gives inf · 0 = NaN.
      const double at = std::max(0.0, (x[i][a] - lo[a]) * inv_h);
      const int k = static_cast<int>(std::min(at, static_cast<double>(dims[a] - 1)));
      c += k * stride;
      stride *= dims[a];
    }
    cell_of_[i] = c;
    ++cell_start_[c + 1];
  }
  for (int c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  next_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) sorted_[next_[cell_of_[i]]++] = i;
  n_cells_ = n_cells;
}

template <int D>
void CellGrid<D>::cell_order(const std::vector<Vec>& x, const std::vector<double>& r, double skin,
                             std::vector<int>& order) {
  order.resize(x.size());
  if (x.empty()) return;
  bin(x, r, skin);
  order = sorted_;
}

template <int D>
void CellGrid<D>::find_rows(const std::vector<Vec>& x, const std::vector<double>& r, double skin, int b) {
  const int n = static_cast<int>(x.size());
  std::vector<Pair>& out = block_pairs_[b];
  std::vector<int>& row = block_row_[b];
  out.clear();
  // Particle i against the particles j > i listed from sorted_[s] to sorted_[e].
  const auto test = [&](int i, int s, int e) {
    for (; s < e; ++s) {
      const int j = sorted_[s];
      if (j <= i) continue;
      const double reach = r[i] + r[j] + skin;
      if ((x[i] - x[j]).squaredNorm() < reach * reach) {
        // Into its place: a row holds a few particles, and a call to a sort
        // per row cost more than the tests.
        size_t k = row.size();
        row.push_back(j);
        for (; k > 0 && row[k - 1] > j; --k) row[k] = row[k - 1];
        row[k] = j;
      }
    }
  };
  for (int i = b * kRowBlock, end = std::min(n, (b + 1) * kRowBlock); i < end; ++i) {
    row.clear();
    std::array<int, D> lo, hi;
    for (int a = 0, rem = cell_of_[i]; a < D; ++a) {
      const int k = rem % dims_[a];
      rem /= dims_[a];
      lo[a] = std::max(k - 1, 0);
      hi[a] = std::min(k + 1, dims_[a] - 1);
    }
    // The cells lo[0]..hi[0] of a line along the first axis are numbered in
    // a row, so their particles are one run of sorted_.
    if constexpr (D == 2) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        const int line = y * dims_[0];
        test(i, cell_start_[line + lo[0]], cell_start_[line + hi[0] + 1]);
      }
    } else {
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y) {
          const int line = (z * dims_[1] + y) * dims_[0];
          test(i, cell_start_[line + lo[0]], cell_start_[line + hi[0] + 1]);
        }
    }
    for (int j : row) out.push_back(Pair{i, j});
  }
}

template <int D>
void CellGrid<D>::find_pairs(const std::vector<Vec>& x, const std::vector<double>& r, double skin,
                             std::vector<Pair>& out, ThreadPool* pool) {
  out.clear();
  if (x.size() < 2) return;
  bin(x, r, skin);
  const int n = static_cast<int>(x.size());
  const int blocks = (n + kRowBlock - 1) / kRowBlock;
  if (static_cast<int>(block_pairs_.size()) < blocks) {
    block_pairs_.resize(blocks);
    block_row_.resize(blocks);
  }
  for_each_block(pool, blocks, [&](int b) { find_rows(x, r, skin, b); });
  size_t total = 0;
  for (int b = 0; b < blocks; ++b) total += block_pairs_[b].size();
  out.resize(total);
  auto at = out.begin();
  for (int b = 0; b < blocks; ++b) at = std::copy(block_pairs_[b].begin(), block_pairs_[b].end(), at);
}

template class CellGrid<2>;
template class CellGrid<3>;

}  // namespace demlab
