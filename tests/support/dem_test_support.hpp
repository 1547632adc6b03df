#pragma once
// Small helpers shared by the engine tests: material rows, closed-form
// particle masses and a brute-force pair search. Everything here is written
// from the formulas in DESIGN.md §2, not from the engine code, so that tests
// compare the engine with an independent calculation.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "engine/sim/simulation.hpp"

namespace demlab::test {

// Bit-for-bit equality (of arrays of, or single, Eigen vectors, energies,
// statistics): what runs that must be the same run are compared with.
template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0;
}
template <class V>
bool same_bits(const V& a, const V& b) {
  return std::memcmp(&a, &b, sizeof(V)) == 0;
}

// A CIMNE material; unspecified keys take the given defaults.
inline Material cimne(const std::string& name, double density, double knc, double knt, double kt, double rn,
                      double rt, double mu, double xi = 0.0) {
  return Material{name, density, "cimne_bonded",
                  {{"knc", knc}, {"knt", knt}, {"kt", kt}, {"rn", rn}, {"rt", rt}, {"mu", mu}, {"xi", xi}}};
}

// §3.3: m = γ V; a disc of thickness t in 2D, a sphere in 3D.
template <int D>
double mass(double density, double r, double thickness = 1.0) {
  if constexpr (D == 2) return density * M_PI * r * r * thickness;
  return density * 4.0 / 3.0 * M_PI * r * r * r;
}

// eq. 31–32.
template <int D>
double inertia(double m, double r) {
  return (D == 2 ? 0.5 : 0.4) * m * r * r;
}

// A unit vector.
template <int D>
typename Dim<D>::Vec unit(typename Dim<D>::Vec v) {
  return v / v.norm();
}

// A unit vector perpendicular to n (2D: n rotated by +90°).
inline Eigen::Vector2d perpendicular(const Eigen::Vector2d& n) { return Eigen::Vector2d(-n.y(), n.x()); }
inline Eigen::Vector3d perpendicular(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(a).normalized();
}

// All pairs i < j whose gap d − r_i − r_j is below `limit` (strictly), by
// checking every pair: O(N²), the reference for the broad phase.
template <int D>
std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<typename Dim<D>::Vec>& x,
                                                   const std::vector<double>& r, double limit, bool inclusive = false) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double gap = (x[j] - x[i]).norm() - r[i] - r[j];
      if (inclusive ? gap <= limit : gap < limit) out.emplace_back(i, j);
    }
  return out;
}

// A bonded block of na × nb × nc slightly jittered particles (nb ignored in
// 2D) on a square lattice of spacing 2 r0, r0 = 1 mm, added in a scrambled
// order (so a sort really moves particles), crushed between a clamped bottom
// layer "bottom" at rest and a top layer "top" pushed down at 0.5 m/s: bonds
// break and frictional contacts slide within a few hundred steps. A small
// Verlet tolerance makes for many rebuilds. With two_laws every third
// particle is of a second, stiffer rock, and the pairs of the two rocks have
// a law of their own: three laws, each with its own contact list.
template <int D>
void bonded_crush(Simulation<D>& sim, std::array<int, 3> cells_per_axis, uint64_t seed = 7, bool two_laws = false,
                  const LawParams& rock_extra = {}) {
  using Vec = typename Dim<D>::Vec;
  const double r0 = 1e-3;
  Material rock = cimne("rock", 2600, 1e7, 5e6, 3e6, 40.0, 60.0, 0.5, 0.1);
  for (const auto& [key, value] : rock_extra) rock.params[key] = value;  // e.g. moment-carrying bonds
  sim.add_material(rock);
  if (two_laws) {
    sim.add_material(cimne("stiff_rock", 2700, 2e7, 1e7, 6e6, 50.0, 70.0, 0.6, 0.1));
    sim.set_interaction(0, 1, "cimne_bonded",
                        {{"knc", 1.5e7}, {"knt", 7e6}, {"kt", 4e6}, {"rn", 45.0}, {"rt", 65.0}, {"mu", 0.55}, {"xi", 0.1}});
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.03 * r0, 0.03 * r0);
  std::uniform_real_distribution<double> size(0.97 * r0, 1.0 * r0);
  const int na = cells_per_axis[0], nb = D == 2 ? 1 : cells_per_axis[1], nc = cells_per_axis[2];
  std::vector<int> bottom, top;
  std::vector<std::array<int, 3>> cells;
  for (int c = 0; c < nc; ++c)
    for (int b = 0; b < nb; ++b)
      for (int a = 0; a < na; ++a) cells.push_back({a, b, c});
  std::shuffle(cells.begin(), cells.end(), rng);
  for (auto [a, b, c] : cells) {
    Vec x = Vec::Zero();
    x[0] = 2 * r0 * a + jitter(rng);
    x[D - 1] = 2 * r0 * c + jitter(rng);
    if constexpr (D == 3) x[1] = 2 * r0 * b + jitter(rng);
    const int i = sim.add_particle(x, size(rng), two_laws && sim.particles().size() % 3 == 2 ? 1 : 0);
    if (c == 0) bottom.push_back(i);
    if (c == nc - 1) top.push_back(i);
  }
  Vec up = Vec::Zero();
  up[D - 1] = 1.0;
  sim.add_group("bottom", bottom);
  sim.add_group("top", top, -0.5 * up);
  sim.set_skin(0.02 * r0);
  sim.create_bonds(0.05 * r0);
}

}  // namespace demlab::test
