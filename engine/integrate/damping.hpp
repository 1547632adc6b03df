#pragma once
// §3.2: global damping. Viscous: F = −α m u̇. Non-viscous (Cundall's local
// damping): F = −α |F| sign(u̇), applied per component as in PFC, with
// sign(0) = 0 so a particle at rest gets no damping force. The integrator
// calls these per particle; they are inline so the pass stays one loop.
#include <cmath>

#include "engine/core/dim.hpp"

namespace demlab {

class Archive;

struct GlobalDamping {
  enum Kind { kNone, kViscous, kLocal };
  Kind kind = kNone;
  double alpha_t = 0.0;  // translation: [1/s] viscous, [-] local
  double alpha_r = 0.0;  // rotation, likewise

  // Throws InputError for a negative or non-finite α, or a local α >= 1.
  void check() const;
  void serialize(Archive& ar);  // kind (int32), alpha_t, alpha_r
};

inline double sign(double v) { return (v > 0.0) - (v < 0.0); }

// The damping force on a particle of mass m with force f and velocity v.
template <int D>
typename Dim<D>::Vec damping_force(const GlobalDamping& d, double m, const typename Dim<D>::Vec& f,
                                   const typename Dim<D>::Vec& v) {
  typename Dim<D>::Vec fd = Dim<D>::Vec::Zero();
  if (d.kind == GlobalDamping::kViscous) {
    fd = -d.alpha_t * m * v;
  } else if (d.kind == GlobalDamping::kLocal) {
    for (int c = 0; c < D; ++c) fd[c] = -d.alpha_t * std::abs(f[c]) * sign(v[c]);
  }
  return fd;
}

// The damping torque on a particle of inertia I with torque t and angular velocity w.
template <int D>
typename Dim<D>::Ang damping_torque(const GlobalDamping& d, double inertia, const typename Dim<D>::Ang& t,
                                    const typename Dim<D>::Ang& w) {
  typename Dim<D>::Ang td = Dim<D>::ang_zero();
  if (d.kind == GlobalDamping::kViscous) {
    td = -d.alpha_r * inertia * w;
  } else if (d.kind == GlobalDamping::kLocal) {
    if constexpr (D == 2) {
      td = -d.alpha_r * std::abs(t) * sign(w);
    } else {
      for (int c = 0; c < 3; ++c) td[c] = -d.alpha_r * std::abs(t[c]) * sign(w[c]);
    }
  }
  return td;
}

}  // namespace demlab
