#pragma once
// The time step: eq. 19–20, 28–34 give the critical Δt of the explicit
// scheme from the stiffest contact law each particle's material has and
// the particle's mass and inertia; Δt is a fraction of it unless set, and
// an explicit Δt above it is refused unless forced.
#include <vector>

#include "engine/core/particle_store.hpp"
#include "engine/laws/contact_law.hpp"

namespace demlab {

class Archive;

// eq. 20 over the free particles; material_law[m] is material m's law. +∞ without free particles.
template <int D>
double critical_time_step(const ParticleStore<D>& p, const std::vector<const ContactLaw<D>*>& material_law);

struct TimeStep {
  double dt = -1.0;        // [s]; <= 0 until resolved
  double fraction = 0.2;   // Δt = fraction · Δt_crit when automatic
  bool forced = false;     // an explicit Δt above the critical one allowed
  bool automatic = true;   // Δt follows the critical one until set explicitly

  void set(double dt, bool force);   // throws InputError unless finite and > 0
  void set_fraction(double f);       // throws InputError unless in (0, 1]
  // At validation: Δt from the critical one, or the explicit one checked
  // against it (InputError when above and not forced).
  void resolve(double dt_crit);
  void serialize(Archive& ar);  // dt, fraction, forced (u8), automatic (u8)
};

}  // namespace demlab
