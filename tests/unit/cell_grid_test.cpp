// Broad phase (DESIGN.md §2.5): CellGrid<D>::find_pairs must return exactly
// the pairs with d − r_i − r_j < skin, each once as (i < j), sorted — the same
// set a brute-force O(N²) check over every pair gives. Random polydisperse
// assemblies (radius ratio 5) of 10,000 particles in 2D and 3D, plus the
// awkward cases: far-away particles (the grid widens its cells), a particle
// so far away that the cell count would overflow an int, flat and collinear
// assemblies, a zero and a wide skin, and tiny inputs. With a pool of 2 or 3
// threads (blocks of 2,048 rows run in parallel) the list must be the very
// same as without.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "engine/contact/cell_grid.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

template <int D>
struct Assembly {
  std::vector<typename Dim<D>::Vec> x;
  std::vector<double> r;
};

// n particles, radii log-uniform in [r_min, 5 r_min] (both ends present), centres uniform in a box
// sized for a solid fraction of about `fill` (overlaps allowed).
template <int D>
Assembly<D> random_assembly(int n, double fill, uint64_t seed) {
  using Vec = typename Dim<D>::Vec;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r_min = 1e-3, ratio = 5.0;
  Assembly<D> a;
  double volume = 0;
  for (int i = 0; i < n; ++i) {
    const double r = i == 0 ? r_min : i == 1 ? ratio * r_min : r_min * std::pow(ratio, u(rng));
    a.r.push_back(r);
    volume += D == 2 ? M_PI * r * r : 4.0 / 3 * M_PI * r * r * r;
  }
  const double side = std::pow(volume / fill, 1.0 / D);
  for (int i = 0; i < n; ++i) {
    Vec p;
    for (int c = 0; c < D; ++c) p[c] = -0.3 * side + side * u(rng);  // straddles the origin
    a.x.push_back(p);
  }
  return a;
}

template <int D>
void expect_same_as_brute_force(const Assembly<D>& a, double skin, const char* what) {
  CellGrid<D> grid;
  std::vector<Pair> got;
  grid.find_pairs(a.x, a.r, skin, got);
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    std::vector<Pair> parallel;
    grid.find_pairs(a.x, a.r, skin, parallel, &pool);
    ASSERT_EQ(parallel.size(), got.size()) << what << ", " << threads << " threads";
    for (size_t k = 0; k < got.size(); ++k)
      ASSERT_TRUE(parallel[k].i == got[k].i && parallel[k].j == got[k].j) << what << ", " << threads << " threads, pair " << k;
  }
  // Each pair once, i < j, sorted by (i, j).
  for (size_t k = 0; k < got.size(); ++k) {
    ASSERT_LT(got[k].i, got[k].j) << what;
    if (k > 0) {
      ASSERT_TRUE(got[k - 1].i < got[k].i || (got[k - 1].i == got[k].i && got[k - 1].j < got[k].j)) << what;
    }
  }
  const auto expect = test::brute_force_pairs<D>(a.x, a.r, skin);
  std::set<std::pair<int, int>> g, e(expect.begin(), expect.end());
  for (const Pair& p : got) g.emplace(p.i, p.j);
  // A pair within round-off of the cut-off could fall either way; none should be missed otherwise.
  auto borderline = [&](const std::pair<int, int>& p) {
    const double gap = (a.x[p.second] - a.x[p.first]).norm() - a.r[p.first] - a.r[p.second];
    return std::abs(gap - skin) <= 1e-12 * (a.r[p.first] + a.r[p.second] + skin);
  };
  int missing = 0, extra = 0;
  for (const auto& p : e)
    if (!g.count(p) && !borderline(p)) ++missing;
  for (const auto& p : g)
    if (!e.count(p) && !borderline(p)) ++extra;
  EXPECT_EQ(missing, 0) << what << ": pairs within the skin that the grid missed";
  EXPECT_EQ(extra, 0) << what << ": pairs the grid returned beyond the skin";
  EXPECT_EQ(g.size(), got.size()) << what << ": duplicates";
  ::testing::Test::RecordProperty(what, std::to_string(expect.size()) + " pairs");
}

template <int D>
void random_cases(uint64_t seed) {
  const Assembly<D> a = random_assembly<D>(10000, 0.5, seed);
  double r_mean = 0;
  for (double r : a.r) r_mean += r / a.r.size();
  expect_same_as_brute_force(a, 0.3 * r_mean, "skin 0.3 r_mean");
  expect_same_as_brute_force(a, 0.0, "skin 0");
  expect_same_as_brute_force(a, 1e-2, "skin 2 r_max");
  const Assembly<D> loose = random_assembly<D>(10000, 0.05, seed + 1);
  expect_same_as_brute_force(loose, 0.3 * r_mean, "loose");
}

TEST(CellGrid, RandomPolydisperse2D) { random_cases<2>(11); }
TEST(CellGrid, RandomPolydisperse3D) { random_cases<3>(12); }

// A few particles far from the rest force the grid to widen its cells; one
// very far away (1e12 m) would need more cells than an int can count.
template <int D>
void outliers() {
  using Vec = typename Dim<D>::Vec;
  Assembly<D> a = random_assembly<D>(3000, 0.5, 21);
  a.x.push_back(Vec::Constant(1e4));
  a.r.push_back(2e-3);
  a.x.push_back(Vec::Constant(1e4) + Vec::Constant(3e-3));  // touches the one before
  a.r.push_back(2e-3);
  Vec far = Vec::Zero();
  far[0] = -1e12;
  a.x.push_back(far);
  a.r.push_back(1e-3);
  expect_same_as_brute_force(a, 5e-4, "outliers");
  a.x.push_back(-far);
  a.r.push_back(1e-3);
  expect_same_as_brute_force(a, 5e-4, "outliers both sides");
}

TEST(CellGrid, FarAwayParticles2D) { outliers<2>(); }
TEST(CellGrid, FarAwayParticles3D) { outliers<3>(); }

// All centres on a line (2D) or in a plane (3D): one cell thick along the flat axis.
template <int D>
void flat() {
  Assembly<D> a = random_assembly<D>(4000, 0.5, 31);
  for (auto& p : a.x) p[D - 1] = 0.25;
  expect_same_as_brute_force(a, 5e-4, "flat");
}

TEST(CellGrid, Flat2D) { flat<2>(); }
TEST(CellGrid, Flat3D) { flat<3>(); }

TEST(CellGrid, TinyInputs) {
  CellGrid<3> grid;
  std::vector<Pair> out{{0, 1}};
  grid.find_pairs({}, {}, 0.1, out);
  EXPECT_TRUE(out.empty());
  grid.find_pairs({Eigen::Vector3d::Zero()}, {1.0}, 0.1, out);
  EXPECT_TRUE(out.empty());
  // Two particles: gap 0.05 < skin 0.1 → a pair; gap 0.15 → none.
  grid.find_pairs({Eigen::Vector3d::Zero(), Eigen::Vector3d(2.05, 0, 0)}, {1.0, 1.0}, 0.1, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].i, 0);
  EXPECT_EQ(out[0].j, 1);
  grid.find_pairs({Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -2.15)}, {1.0, 1.0}, 0.1, out);
  EXPECT_TRUE(out.empty());
  // Centres so far apart that their distance overflows a double, and one touching pair.
  grid.find_pairs({Eigen::Vector3d(-1e308, 0, 0), Eigen::Vector3d(1e308, 1e308, 0), Eigen::Vector3d::Zero(),
                   Eigen::Vector3d(0, 0, 1.9)},
                  {1.0, 1.0, 1.0, 1.0}, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].i, 2);
  EXPECT_EQ(out[0].j, 3);
  // Coincident centres.
  grid.find_pairs({Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones()}, {1.0, 1.0, 1.0}, 0.0, out);
  EXPECT_EQ(out.size(), 3u);
}

}  // namespace
}  // namespace demlab
