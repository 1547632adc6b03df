#include "engine/sim/control_volume.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "engine/contact/cell_grid.hpp"
#include "engine/core/error.hpp"

namespace demlab {
namespace {

// The neighbours of every particle whose ball can reach into its control
// volume: d_ij < (r_i + shell) + r_j, i.e. a gap d − r_i − r_j below shell,
// which is what the contact grid finds with a skin of shell.
template <int D>
std::vector<std::vector<int>> neighbours(const ParticleStore<D>& p, double shell) {
  std::vector<Pair> pairs;
  CellGrid<D> grid;
  grid.find_pairs(p.x, p.r, shell, pairs);
  std::vector<std::vector<int>> out(p.size());
  for (const Pair& pr : pairs) {
    out[pr.i].push_back(pr.j);
    out[pr.j].push_back(pr.i);
  }
  return out;
}

// One particle's control volume cut into columns along the last axis, on a
// mid-point grid of 2s columns per other axis (spacing h = R_c / s). Along a
// column every ball is an interval, worked out exactly, so only the sum
// over the columns is approximate: its error falls as about h^1.5 (the
// square-root ends of the chords), where counting points would fall as h.
template <int D>
class Columns {
 public:
  using Vec = typename Dim<D>::Vec;
  static constexpr int kAlong = D - 1;  // the columns' axis

  Columns(int s, const SpecimenOutline<D>& outline) : s_(s), outline_(outline) { chords_.reserve(64); }

  // The solid fraction of the ball (centre c, radius rc) cut by the outline;
  // the solid: the balls (x[k], r[k]) for k in `balls`.
  template <class Balls>
  double solid_fraction(const Vec& c, double rc, const Balls& balls, const std::vector<Vec>& x,
                        const std::vector<double>& r) {
    const double h = rc / s_;
    double total = 0.0, solid = 0.0;
    std::array<int, D - 1> k{};
    for (;;) {
      Vec at = c;  // the column's position across (its along-coordinate is unused)
      double rho2 = 0.0;
      for (int a = 0; a < D - 1; ++a) {
        const double off = (k[a] + 0.5) * h - rc;
        at[a] += off;
        rho2 += off * off;
      }
      if (rho2 < rc * rc) {
        const double half = std::sqrt(rc * rc - rho2);
        double lo = c[kAlong] - half, hi = c[kAlong] + half;
        if (clip(at, lo, hi)) {
          total += hi - lo;
          solid += covered(at, lo, hi, balls, x, r);
        }
      }
      int a = 0;  // next column
      while (a < D - 1 && ++k[a] == 2 * s_) k[a++] = 0;
      if (a == D - 1) break;
    }
    return total > 0.0 ? solid / total : 0.0;
  }

 private:
  // Cuts the chord lo..hi of the column at `at` to the outline; false if nothing is left.
  bool clip(const Vec& at, double& lo, double& hi) const {
    for (int a = 0; a < D - 1; ++a)
      if (at[a] < outline_.lo[a] || at[a] > outline_.hi[a]) return false;
    lo = std::max(lo, outline_.lo[kAlong]);
    hi = std::min(hi, outline_.hi[kAlong]);
    if (outline_.round) {
      const double dx = at[0] - outline_.cx;
      if constexpr (D == 2) {  // the disc's chord along y
        const double q = outline_.radius * outline_.radius - dx * dx;
        if (q <= 0.0) return false;
        lo = std::max(lo, outline_.cy - std::sqrt(q));
        hi = std::min(hi, outline_.cy + std::sqrt(q));
      } else {  // the cylinder's axis is the columns' own: in or out
        const double dy = at[1] - outline_.cy;
        if (dx * dx + dy * dy > outline_.radius * outline_.radius) return false;
      }
    }
    return hi > lo;
  }

  // Length of lo..hi covered by the union of the balls' chords.
  template <class Balls>
  double covered(const Vec& at, double lo, double hi, const Balls& balls, const std::vector<Vec>& x,
                 const std::vector<double>& r) {
    chords_.clear();
    for (int j : balls) {
      double rho2 = 0.0;
      for (int a = 0; a < D - 1; ++a) rho2 += (at[a] - x[j][a]) * (at[a] - x[j][a]);
      if (rho2 >= r[j] * r[j]) continue;
      const double half = std::sqrt(r[j] * r[j] - rho2);
      const double a = std::max(lo, x[j][kAlong] - half), b = std::min(hi, x[j][kAlong] + half);
      if (b > a) chords_.push_back({a, b});
    }
    std::sort(chords_.begin(), chords_.end());
    double len = 0.0, end = lo;
    for (const auto& [a, b] : chords_) {
      if (b <= end) continue;
      len += b - std::max(a, end);
      end = b;
    }
    return len;
  }

  int s_;
  const SpecimenOutline<D>& outline_;
  std::vector<std::pair<double, double>> chords_;
};

}  // namespace

template <int D>
std::vector<double> control_volume_solid_fractions(const ParticleStore<D>& p, double shell,
                                                   const SpecimenOutline<D>& outline, int samples) {
  if (!(shell >= 0.0) || !std::isfinite(shell))
    input_error("control volume: shell = ", shell, " m, expected a finite value >= 0");
  if (samples < 4 || samples > 512) input_error("control volume: samples = ", samples, ", expected 4 .. 512");
  std::vector<double> out(p.size(), 0.0);
  if (p.size() == 0) return out;
  std::vector<std::vector<int>> near = neighbours(p, shell);
  Columns<D> columns(samples, outline);
  for (int i = 0; i < p.size(); ++i) {
    near[i].push_back(i);  // the particle's own ball is solid too
    out[i] = columns.solid_fraction(p.x[i], p.r[i] + shell, near[i], p.x, p.r);
  }
  return out;
}

template std::vector<double> control_volume_solid_fractions(const ParticleStore<2>&, double,
                                                            const SpecimenOutline<2>&, int);
template std::vector<double> control_volume_solid_fractions(const ParticleStore<3>&, double,
                                                            const SpecimenOutline<3>&, int);

}  // namespace demlab
