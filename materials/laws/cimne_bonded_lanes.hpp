#pragma once
// The CIMNE bonded law's contacts four at a time, in the four lanes of one
// AVX2 register: intact bonds (with or without moment springs), and
// touching unbonded contacts (friction and dashpot); release = 0. Each lane
// performs the scalar loop's floating-point operations in the scalar loop's
// order (no fused multiply-add, no reassociation), so the forces, torques,
// friction springs and tallies keep their bits; tests/laws compares the two
// paths bit for bit.
//
// When a lane would take another branch of the scalar loop (a bond failing
// this step, a contact that is not touching after all), the kernel returns
// false having written nothing, and the caller runs the four through the
// scalar loop.
#include "engine/core/particle_store.hpp"
#include "engine/laws/contact_law.hpp"

namespace demlab {

// The law's constants the lanes read (CimneBonded's members).
struct LaneConstants {
  double knc, knt, kt, rn, rt, mub, hide, xi, mu, kr, mr, dt;
  double half_inv_knc, half_inv_knt, half_inv_kt;
};

// Four contacts' outcome, lane l for contact ks[l]: the force on i (j takes
// −f), the torques on i and j (2D: row 0, about z), and each contact's tally
// terms.
struct LaneOutcome {
  alignas(32) double f[3][4];
  alignas(32) double ti[3][4];
  alignas(32) double tj[3][4];
  alignas(32) double damping_work[4];
  alignas(32) double friction_work[4];  // touching_lanes only
  alignas(32) double elastic_energy[4];
  alignas(32) double moment_energy[4];  // bonded_lanes<D, true> only
  alignas(32) double force_norm[4];
};

// Whether this CPU runs the lanes, and whether they are used (on by default
// where the CPU has AVX2; a law reads the switch when it is made).
bool bonded_lanes_supported();
bool bonded_lanes_enabled();
void set_bonded_lanes_enabled(bool on);

// Contacts ks[0..3] of pairs/history, all bonded (Moment: with moment
// springs, stride CimneBonded<D>::kHist + kMomentSize; else kHist). Returns
// false, having written nothing, when one of the bonds fails this step; else
// fills out and, with Moment, writes each bond's moment spring.
template <int D, bool Moment>
bool bonded_lanes(const ParticleStore<D>& p, const Pair* pairs, double* history, const int* ks,
                  const LaneConstants& c, LaneOutcome& out);

// Contacts ks[0..3] (history stride `stride`), all unbonded. Returns false,
// having written nothing, when one of them is not touching; else fills out
// and writes each contact's friction spring.
template <int D>
bool touching_lanes(const ParticleStore<D>& p, const Pair* pairs, double* history, int stride, const int* ks,
                    const LaneConstants& c, LaneOutcome& out);

}  // namespace demlab
