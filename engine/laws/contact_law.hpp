#pragma once
// The contact-law interface. The engine never calls a law once per contact:
// it hands each law all of its contacts as one contiguous batch per step
// (particle–particle) and one per step for particle–wall contacts, so the
// virtual dispatch costs one call per law per step and the law's inner loop
// is a plain loop the compiler can optimise. Per-contact state ("history",
// e.g. a bond's reference points or the friction spring) lives in one flat
// block whose stride the law declares (LAMMPS' size_history).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/particle_store.hpp"
#include "engine/walls/plane_wall.hpp"

namespace demlab {

struct Pair {
  int i, j;  // particle indices, i < j
};

struct WallPair {
  int i;     // particle index
  int wall;  // wall index
};

// Sums each batch adds to; the engine zeroes them every step. The two
// instantaneous sums are only needed on a batch marked `instant` (see
// ContactBatch); the works are needed on every step.
struct LawTally {
  double elastic_energy = 0.0;     // stored in springs and bonds now [J] (instant batches)
  double friction_work = 0.0;      // dissipated by Coulomb slip this step [J]
  double damping_work = 0.0;       // dissipated by contact dashpots this step [J]
  double broken_bond_energy = 0.0; // elastic energy released by bonds failing this step [J]
  double force_sum = 0.0;          // Σ ‖F‖ over active contacts [N] (instant batches)
  int64_t active = 0;              // contacts carrying force
  int64_t bonds_intact = 0;
  int64_t broke_tension = 0;       // bonds failed this step in tension (R_n)
  int64_t broke_shear = 0;         // bonds failed this step in shear (R_T)

  LawTally& operator+=(const LawTally& o) {
    elastic_energy += o.elastic_energy;
    friction_work += o.friction_work;
    damping_work += o.damping_work;
    broken_bond_energy += o.broken_bond_energy;
    force_sum += o.force_sum;
    active += o.active;
    bonds_intact += o.bonds_intact;
    broke_tension += o.broke_tension;
    broke_shear += o.broke_shear;
    return *this;
  }
};

// How a bond failed (Fig. 10): its normal force passed R_n, or its
// tangential force R_T.
enum class BreakMode : int8_t { tension = 0, shear = 1 };

// One bond that failed in a batch: contact k of the batch's list. Bonds fail
// rarely (a few hundred in a whole test), so a law appends to a list the
// engine hands each block; the engine turns k into the pair's particle ids.
struct ContactBreak {
  int k;
  BreakMode mode;
};

// Where the particle–particle forces go. With one thread the law adds them
// straight into the particle arrays (scatter). With more, the contacts are
// cut into fixed blocks run concurrently, and a particle's contributions
// must still be added in contact order for the forces to keep their bits.
// So the first block (in contact order) that touches a particle adds its
// contributions straight in, that block's being the first ones; a later
// block touching it writes the contribution to a slot instead, and the
// engine adds the slots afterwards, in contact order. The same additions in
// the same order as the one-thread scatter: forces are bitwise the same for
// every thread count, and only the particles on a block's edge need a slot.
template <int D>
struct ForceSink {
  typename Dim<D>::Vec* f;
  typename Dim<D>::Ang* t;
};

template <int D>
struct ContactSlots {
  // Per contact: 0 when both particles take the force straight from this
  // contact's block, else 4·(s + 1) + which, s the contact's slot and which
  // bit 1 for i, bit 2 for j taking it through the slot. nullptr: all straight.
  const int* late = nullptr;
  typename Dim<D>::Vec* f = nullptr;  // per slot: force on i (−f on j)
  typename Dim<D>::Ang* t = nullptr;  // per slot: torque on i at 2s, on j at 2s + 1
};

template <int D>
struct ContactBatch {
  using Vec = typename Dim<D>::Vec;
  using Ang = typename Dim<D>::Ang;
  const ParticleStore<D>* p;
  const Pair* pairs;
  double* history;  // stride = law.history_size()
  int begin, end;   // the range of this call (one block of contacts)
  double dt;
  ForceSink<D> sink;
  LawTally* tally;
  ContactSlots<D> slots = {};
  // Whether the instantaneous sums (elastic energy, Σ‖F‖) are wanted. They
  // are read only after the last step of a Simulation::step(n) call, so the
  // engine asks for them on that step alone; the law may skip them on the
  // others (their root is a fifth of the bench contact loop's divider work).
  bool instant = true;
  // Where a law that breaks bonds lists each failure (every one it counts in
  // tally->broke_tension or broke_shear); nullptr: nobody asks.
  std::vector<ContactBreak>* breaks = nullptr;
  // create_bonds only: contact k may be bonded when bondable[k] != 0
  // (Simulation::create_bonds' fraction); nullptr: every contact may.
  const uint8_t* bondable = nullptr;

  // Contact k (pair i, j) pushes i with f and j with −f and twists them by ti and tj.
  void emit(int k, int i, int j, const Vec& f, const Ang& ti, const Ang& tj) const {
    const int late = slots.late ? slots.late[k] : 0;
    if (late == 0) {
      sink.f[i] += f;
      sink.f[j] -= f;
      sink.t[i] += ti;
      sink.t[j] += tj;
      return;
    }
    const int s = (late >> 2) - 1;
    slots.f[s] = f;
    if (late & 1) {
      slots.t[2 * s] = ti;
    } else {
      sink.f[i] += f;
      sink.t[i] += ti;
    }
    if (late & 2) {
      slots.t[2 * s + 1] = tj;
    } else {
      sink.f[j] -= f;
      sink.t[j] += tj;
    }
  }
  // Contact k carries no force this step (its slot would hold last step's).
  void emit_none(int k) const {
    const int late = slots.late ? slots.late[k] : 0;
    if (late == 0) return;
    const int s = (late >> 2) - 1;
    slots.f[s] = Vec::Zero();
    slots.t[2 * s] = Dim<D>::ang_zero();
    slots.t[2 * s + 1] = Dim<D>::ang_zero();
  }
};

// One particle–wall contact's outcome this step. The law writes it; the
// engine then adds the contacts up in contact order (force and torque on the
// particle, reaction and work on the wall, the tallies), so the wall
// contacts can be computed in parallel blocks and still give the bits of
// one serial pass.
template <int D>
struct WallContactResult {
  typename Dim<D>::Vec f;  // force on the particle [N]; the wall takes −f
  typename Dim<D>::Ang t;  // torque on the particle [N m]
  double friction_work;    // dissipated by Coulomb slip this step [J]
  double damping_work;     // dissipated by the dashpot this step [J]
  double elastic_energy;   // stored now [J] (instant batches)
  double force_norm;       // ‖F‖ [N] (instant batches)
  bool active;             // carries force; when false the rest is not read
};

template <int D>
struct WallBatch {
  const ParticleStore<D>* p;
  const PlaneWall<D>* walls;
  const WallPair* pairs;
  double* history;  // stride = law.wall_history_size()
  int begin, end;   // the range of this call (one block of wall contacts)
  double dt;
  WallContactResult<D>* out;  // entry k for contact k
  bool instant = true;        // as in ContactBatch
};
// What the thermal and wear module (engine/thermal) needs from a contact,
// read after the force pass by ContactLaw::sample(): the law owns the contact
// geometry and the friction state, so it recomputes them from the positions,
// velocities and the history just written, and the force loop itself does no
// extra work for runs without heat or wear.
struct ContactSample {
  bool touching;      // carries force now (overlap, or an intact bond)
  double d;           // centre distance (to a wall: centre to plane) [m]
  double fn;          // elastic normal force, positive in compression [N]
  double slip_power;  // |F_T · v_rT| at a sliding contact, 0 when it sticks [W]
  double slip_speed;  // |v_rT| at a sliding contact, 0 when it sticks [m/s]
};

template <int D>
struct SampleBatch {
  const ParticleStore<D>* p;
  const Pair* pairs;
  const double* history;  // as left by the last compute()
  int n;
  ContactSample* out;     // n entries
};

template <int D>
struct WallSampleBatch {
  const ParticleStore<D>* p;
  const PlaneWall<D>* walls;
  const WallPair* pairs;
  const double* history;  // as left by the last compute_walls()
  int n;
  ContactSample* out;
};

struct StiffnessEstimate {
  double kn;  // largest normal stiffness [N/m]
  double kt;  // tangential stiffness [N/m]
  double xi;  // fraction of critical damping at the contact
};

using LawParams = std::map<std::string, double>;
struct LawSchema;  // engine/laws/law_schema.hpp

template <int D>
class ContactLaw {
 public:
  virtual ~ContactLaw() = default;
  virtual std::string name() const = 0;
  // The law's parameters: names, units, bounds, radius scaling, groups.
  virtual const LawSchema& schema() const = 0;
  // Pairs up to this gap are bonded when a protocol bonds with the law's own
  // tolerance [m]; laws without bonds keep 0.
  virtual double bonding_gap() const { return 0.0; }
  // How much farther than the tolerance it is given the law bonds on its own
  // (an interaction range), for pairs whose radii sum to at most sum_radii [m].
  virtual double bonding_reach(double /*sum_radii*/) const { return 0.0; }
  virtual int history_size() const { return 0; }
  virtual int wall_history_size() const { return 0; }
  // Index of a history slot that, when non-zero, keeps the contact alive when
  // the pair leaves the Verlet range (an intact bond); -1 if none.
  virtual int persistent_slot() const { return -1; }
  virtual void compute(ContactBatch<D>& batch) const = 0;
  virtual void compute_walls(WallBatch<D>& batch) const = 0;
  // Bonds the contacts of the batch whose gap is at most gap_tol (negative:
  // the law's own tolerance); returns how many were bonded.
  virtual int64_t create_bonds(ContactBatch<D>& /*batch*/, double /*gap_tol*/) const { return 0; }
  // Counts the intact bonds among n contacts' history.
  virtual int64_t count_bonds(const double* /*history*/, int /*n*/) const { return 0; }
  // Re-ordering particles for cache locality (Simulation::sort_particles) can
  // turn a pair round (i ↔ j): turn(h) rewrites one contact's history for
  // the turned pair. A law whose history is not symmetric and that cannot
  // turn it says so, and the particles then keep their order.
  virtual bool can_turn() const { return history_size() == 0; }
  virtual void turn(double* /*history*/) const {}
  // Contact samples for heat and wear, called between the force pass and the
  // integration (positions at n, velocities at n−1/2, as compute() saw them).
  // A law that does not provide them refuses thermal runs.
  virtual bool has_samples() const { return false; }
  virtual void sample(const SampleBatch<D>& /*batch*/) const {}
  virtual void sample_walls(const WallSampleBatch<D>& /*batch*/) const {}
  virtual StiffnessEstimate stiffness(double r_eff, double m_eff) const = 0;
  // d f_n / d overlap of a wall contact [N/m], by which a wall holding a load
  // (PlaneWall::held_load) moves within the step. The default, the largest
  // normal stiffness, is exact for a linear law whose wall contacts have it.
  virtual double wall_normal_stiffness() const { return stiffness(0.0, 0.0).kn; }
  virtual const LawParams& params() const = 0;
};

}  // namespace demlab
