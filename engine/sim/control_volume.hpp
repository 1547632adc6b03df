#pragma once
// §3.3 micro density: the solid fraction of a control volume around each
// particle. The monograph defines, per particle i, a control volume V_c and
// its void V_o⁽ⁱ⁾ = V_c − V_i − Σ V_j⁽ⁱ⁾ (V_j⁽ⁱ⁾ the parts of the neighbours
// inside V_c; areas A_c, A_o in 2D), and the micro density
// γ̄⁽ⁱ⁾ = γ (V_c − V_o⁽ⁱ⁾)/V_c, i.e. γ times the control volume's solid
// fraction. Here V_c is the ball of radius r_i + shell about the particle's
// centre, cut by the specimen's outline (a particle at the surface counts
// only the specimen's part of its ball, not the space outside), and the
// solid is the union of the particles inside it: overlapping pairs are not
// counted twice, which the monograph's sum would do (by the overlap, about
// 1e-3 of a diameter after compaction). The volumes are integrated over
// columns along the last axis: along each column every ball and the outline
// are exact chords, and the columns sit on a fixed mid-point grid of
// `samples` per control radius and axis (deterministic, no random sampling),
// which handles the specimen's outline and any overlap alike
// (tests/unit/control_volume_test.cpp holds it against the closed-form lens
// areas and volumes of a regular lattice).
#include <vector>

#include "engine/core/particle_store.hpp"

namespace demlab {

// The specimen's outline: the box lo..hi, cut (when round) to the disc (2D)
// or the cylinder along z (3D) of the given centre (x, y) and radius.
template <int D>
struct SpecimenOutline {
  using Vec = typename Dim<D>::Vec;
  Vec lo, hi;
  bool round = false;
  double cx = 0.0, cy = 0.0, radius = 0.0;

  bool contains(const Vec& x) const {
    if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) return false;
    if (!round) return true;
    const double dx = x[0] - cx, dy = x[1] - cy;
    return dx * dx + dy * dy <= radius * radius;
  }
};

// The solid fraction (V_c − V_o⁽ⁱ⁾)/V_c of every particle's control volume
// (radius r_i + shell [m], shell >= 0), in particle order. samples >= 4.
template <int D>
std::vector<double> control_volume_solid_fractions(const ParticleStore<D>& p, double shell,
                                                   const SpecimenOutline<D>& outline, int samples);

}  // namespace demlab
