#pragma once
// Packing files: a specimen prepared once (generated, compacted, dissipated)
// and kept, so that the next virtual test on the same seed starts from it
// instead of compacting again (lab.prepare's packing_cache; a calibration's
// iterations and a sweep's samples differ in the test material only).
//
// A file holds the key of what made the packing (the caller's text: the
// protocol's inputs, the program and library versions), the caller's report
// (name → value, e.g. the compaction's porosity, to be recorded again), and
// the simulation's complete state (Simulation::save_state), closed by an
// FNV-1a checksum as a checkpoint is, and written atomically.
//
// Loading is strict, because a wrong packing would silently change results:
// the key must be the same text; every material a particle uses must be the
// same (name, law, density, every parameter bit for bit) in the file and in
// the simulation being prepared, with the same particle radii; a material
// no particle uses yet (the test material, switched to at bonding) takes
// the simulation's parameters (Simulation::replace_unused_material). Then
// the simulation steps exactly as if it had made the packing itself.
#include <map>
#include <string>

#include "engine/sim/simulation.hpp"

namespace demlab {

using PackingReport = std::map<std::string, std::string>;

template <int D>
void write_packing_file(const std::string& path, const std::string& key, const PackingReport& report,
                        const Simulation<D>& sim);

struct PackingLoad {
  bool loaded = false;
  std::string why_not;  // when not loaded: absent, another key, another material, damaged …
  PackingReport report;
};

// Replaces sim's state by the file's when it matches (see above); leaves
// sim as it was otherwise. A damaged file is a miss, not an error: it is
// a cache, made again by the run that finds it damaged.
template <int D>
PackingLoad load_packing_file(const std::string& path, const std::string& key, Simulation<D>& sim);

}  // namespace demlab
