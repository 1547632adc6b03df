#pragma once
// The record of every bond that failed in a simulation (Fig. 10), in the
// order the engine saw them: what a snapshot stores so that a picture of the
// specimen (reports/report_run.cpp) and VTK show where the cracks are and how
// each bond went. Kept by the stable particle ids (ParticleStore::id), which
// survive re-ordering and removals, so the record never needs rewriting; a
// snapshot turns them into its rows (engine/io/snapshot.hpp). Append-only and
// small (one entry per failure, a few hundred in a test); part of the
// checkpointed state.
#include <cstdint>

namespace demlab {

struct BrokenBond {
  // All four 64-bit, so the struct has no padding: the checkpoint writes the
  // array raw and must be the same bytes on every run.
  int64_t id_i, id_j;  // stable ids of the two particles (ParticleStore::id)
  int64_t mode;        // 0 tension (R_n), 1 shear (R_T): BreakMode
  int64_t step;        // Simulation::steps() once the step it failed in is done: a
                       // snapshot taken at step S shows the bonds with step <= S broken
};

}  // namespace demlab
