#pragma once
// Walls that hold a load: a confining platen driven by a perfect force
// actuator. After the contact pass, each wall with PlaneWall::held_load >= 0
// moves along its normal by the δ at which its contacts push it with that
// normal force, within the same step, and its contacts' results are corrected
// to that position before the particles are integrated. A velocity servo can
// only answer the forces of a step in a later step; a burst of bond failures
// next to the wall then shows in the readings before the wall answers it.
//
// A contact of normal stiffness k (ContactLaw::wall_normal_stiffness) whose
// gap to the wall is g (< 0: overlap) pushes with f + k δ while the overlap
// −g + δ stays positive, nothing once it opens, and a candidate not touching
// (g > 0) with k (δ − g) once δ closes it: the wall's load N(δ) is piecewise
// linear and rising, and δ is its root, bracketed within ±max_travel (the
// contact list stays valid: it holds the pairs within the skin). The normal
// correction acts through the particle's centre (no torque); the friction
// springs and dashpots keep what the law computed at the step's position.
// The wall's work over the jump is δ times the mean of its load on the last
// step and on this one (the trapezoid): N δ for a wall that follows the
// particles at a constant load, and second order in Δt, as the energy
// ledger's other terms, for a load that changes with time.
#include <vector>

#include "engine/contact/law_slot.hpp"
#include "engine/core/particle_store.hpp"
#include "engine/schedule/force_schedule.hpp"
#include "engine/walls/plane_wall.hpp"

namespace demlab {

// wall_work: per wall, the work done on the particles this step, to which
// the jumps' work is added [J]. Returns the number of walls whose load was
// out of reach within max_travel (the δ then stops at the bound).
template <int D>
int hold_wall_loads(const std::vector<LawSlot<D>>& laws, ForceSchedule<D>& schedule, const ParticleStore<D>& p,
                    std::vector<PlaneWall<D>>& walls, const std::vector<uint8_t>& active, double max_travel,
                    double* wall_work, bool instant);

}  // namespace demlab
