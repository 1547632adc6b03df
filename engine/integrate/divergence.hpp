#pragma once
// The divergence check: a run whose values go non-finite stops within the
// step it happens in, naming the step and the particle, instead of writing
// NaN for the rest of the run. The integrator tests every particle once per
// step with diverged(); only a particle that fails is looked at closer.
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include "engine/core/particle_store.hpp"

namespace demlab {

// The sum of every component: finite if every component is (an overflow of
// the sum of finite values is told apart by non_finite_state), so the check
// costs one isfinite per particle and step.
template <class V>
double component_sum(const V& v) {
  return v.sum();
}
inline double component_sum(double v) { return v; }
inline double component_sum(const Dim<2>::Rot& q) { return q.c + q.s + q.theta; }
inline double component_sum(const Eigen::Quaterniond& q) { return q.coeffs().sum(); }

// "force, velocity, ..." for the non-finite quantities of particle i, in the
// order a step computes them (force and torque, velocities, orientation and
// position); "" if all are finite.
template <int D>
std::string non_finite_state(const ParticleStore<D>& p, int i);

// Whether particle i, just updated, diverged: a non-finite value, or a
// displacement since the last contact search whose square (d2) overflows
// (|Δx| > 1e154 m: a diverging bonded pair can saturate there, the contact
// law's arithmetic keeping every value finite but meaningless). A force or
// torque goes non-finite first and reaches the velocities in this same
// update; a torque reaches the positions only through the contacts of the
// next step, so checking positions alone would be a step late.
template <int D>
inline bool diverged(const ParticleStore<D>& p, int i, double d2) {
  return !std::isfinite(d2) ||
         (!std::isfinite(component_sum(p.f[i]) + component_sum(p.t[i]) + component_sum(p.v[i]) +
                         component_sum(p.w[i]) + component_sum(p.q[i]) + component_sum(p.x[i])) &&
          !non_finite_state(p, i).empty());
}

// Throws SimulationError: step, particle id and index, what is non-finite,
// how many particles failed in the step, Δt against the critical one.
template <int D>
[[noreturn]] void divergence_error(const ParticleStore<D>& p, int64_t step, int first_bad, int n_bad, double dt,
                                   double dt_crit);

}  // namespace demlab
