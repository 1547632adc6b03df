#pragma once
// The deterministic parallel force schedule. Every result of a step is
// bitwise the same for any thread count, so a particle's force must be the
// same additions in the same order as in one serial pass over the contacts
// (law by law, in list order). The contacts are cut into fixed blocks that
// follow the particle blocks (engine/schedule/blocks.hpp); the first block in
// contact order that touches a particle adds its contributions straight into
// the particle arrays, and a later block writes its contribution to a slot
// (ContactSlots in engine/laws/contact_law.hpp). Each particle then gathers,
// in contact order, its slots and its wall contacts' results ("late
// additions"), which the integrator adds just before it uses the force: no
// pass and no barrier of their own.
//
// The index behind this (the slots, the late additions per particle, the
// blocks) depends only on the contact lists, so it is rebuilt when they
// change: after a contact search, a removal or a re-ordering (invalidate())
// or when the thread count changes between one and more.
#include <vector>

#include "engine/contact/law_slot.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/walls/plane_wall.hpp"

namespace demlab {

// What the integrator adds to particle i's force after the contact pass.
template <int D>
struct LateAdds {
  using Vec = typename Dim<D>::Vec;
  using Ang = typename Dim<D>::Ang;
  const int* start;   // particle i's entries are [start[i], start[i + 1])
  const int* entry;   // 2·slot + role (role 1: particle j), or ~k for wall contact k
  const Vec* slot_f;
  const Ang* slot_t;
  const WallContactResult<D>* wall_out;

  void add(int i, Vec& f_i, Ang& t_i) const {
    if (int e = start[i], end = start[i + 1]; e < end) {
      Vec f = f_i;
      Ang t = t_i;
      for (; e < end; ++e) {
        const int k = entry[e];
        if (k >= 0) {
          // −1·F is exact, and a + (−b) is a − b: the scatter's own arithmetic.
          f += (1.0 - 2.0 * (k & 1)) * slot_f[k >> 1];
          t += slot_t[k];
        } else if (const WallContactResult<D>& o = wall_out[~k]; o.active) {
          f += o.f;
          t += o.t;
        }
      }
      f_i = f;
      t_i = t;
    }
  }
};

template <int D>
class ForceSchedule {
 public:
  using Vec = typename Dim<D>::Vec;
  using Ang = typename Dim<D>::Ang;

  // The contact lists changed: the index is rebuilt at the next contact pass.
  void invalidate() { stale_ = true; }

  // Zeroes the particles' forces and torques and runs every law's contacts
  // and wall contacts, block by block (in parallel with a pool and more than
  // one particle block, else the plain scatter in contact order). Tallies
  // are added in block order into `tally`; wall results wait in wall_out for
  // the late additions and sum_wall_results.
  void contact_pass(std::vector<LawSlot<D>>& laws, ParticleStore<D>& p, const PlaneWall<D>* walls, double dt,
                    ThreadPool* pool, LawTally& tally, bool instant);
  // The wall contacts' reactions (into wall_force), works (wall_work) and
  // tallies, in contact order: the additions of one serial pass.
  void sum_wall_results(const std::vector<LawSlot<D>>& laws, const std::vector<PlaneWall<D>>& walls, double dt,
                        Vec* wall_force, double* wall_work, LawTally& tally, bool instant) const;
  // Law `law`'s wall contact results, in its list order: valid (and open to
  // correction, engine/walls/held_load.hpp) after contact_pass, until the next one.
  WallContactResult<D>* wall_results(int law) { return wall_out_.data() + wall_offset_[law]; }
  // Valid after contact_pass, until the next one.
  LateAdds<D> late_adds() const {
    return {late_start_.data(), late_entry_.data(), slot_f_.data(), slot_t_.data(), wall_out_.data()};
  }

  // The bonds that failed in the last contact pass, in contact order (law by
  // law, in list order): which law, and its contact k and mode.
  struct LawBreak {
    int law;
    ContactBreak brk;
  };
  const std::vector<LawBreak>& breaks() const { return breaks_; }

  // For tests: the slots in use, and particle i's late additions.
  int slots() const { return static_cast<int>(slot_f_.size()); }
  std::vector<int> late_entries(int i) const {
    return {late_entry_.begin() + late_start_[i], late_entry_.begin() + late_start_[i + 1]};
  }

 private:
  // The contact pass's blocks: law `law`'s contacts [begin, end), tallied in
  // block_tally_[tally], and its wall contacts [wall_begin, wall_end), whose
  // results go to wall_out_ (law k's from wall_offset_[k]).
  struct ContactJob {
    int law, tally, begin, end, wall_begin, wall_end;
  };
  void build_index(const std::vector<LawSlot<D>>& laws, int particles, bool gather, int contacts, int wall_contacts);
  void plan_jobs(const std::vector<LawSlot<D>>& laws, int particle_blocks);
  static int contact_block(int law, int i, int particle_blocks);

  // Every law's contacts back to back (law k's start at slot_offset_[k]),
  // each one's slot code (slot_late_, see ContactSlots), the slots, the first
  // contact block touching each particle, and per particle the late
  // additions in order (late_start_, late_entry_: see LateAdds).
  std::vector<Vec> slot_f_;
  std::vector<Ang> slot_t_;
  std::vector<int> slot_offset_, slot_late_, first_block_;
  std::vector<int> late_start_, late_entry_;
  bool stale_ = true;
  bool index_gather_ = false;  // whether the index has the slots
  int index_contacts_ = -1, index_walls_ = -1;  // the contacts it was built for
  std::vector<LawTally> block_tally_;
  std::vector<std::vector<ContactBreak>> job_breaks_;  // per job; cleared, not freed, every pass
  std::vector<LawBreak> breaks_;
  std::vector<ContactJob> jobs_;
  std::vector<WallContactResult<D>> wall_out_;
  std::vector<int> wall_offset_;
};

}  // namespace demlab
