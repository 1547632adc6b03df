#pragma once
// Probes: the quantities a protocol reads every record row (a boundary's
// force or position, the mean position of a gauge's particles, the mean
// distance of a ring's particles from its axis, a step statistic or an
// energy), declared once and read together in one call.
//
// A probe is addressed by a ProbeId {index, generation, owner}, as Box2D
// addresses its bodies: removing a probe bumps its slot's generation, so an
// old id is refused instead of reading the probe that reuses the slot, and
// the owner tag refuses an id from another simulation's set.
//
// A probe over particles holds them by stable particle id (ParticleStore::id),
// in the order they were given, and keeps a cache of their current indices.
// A read checks each cached index against the id stored there and resolves
// the ids again when anything moved (a re-sort, a removal, a restart): no
// notification from the parts that move particles is needed, and removed
// particles simply drop out of the mean. The sums run over the members in the
// order given, one operation at a time, so a probe gives the bits the same
// arithmetic written in Lua gave (probe_set.cpp is compiled without
// floating-point contraction for that reason).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/dim.hpp"

namespace demlab {

class Archive;
template <int D>
class Simulation;

struct ProbeId {
  uint32_t index = 0;
  uint32_t generation = 0;  // 0 is never a live probe's
  uint32_t owner = 0;       // the probe set's tag, unique in the process

  // One integer for scripting languages: owner in bits 40–62, generation in
  // 20–39, index in 0–19. Always > 0 for a real id.
  int64_t key() const;
  static ProbeId from_key(int64_t key);
  bool operator==(const ProbeId& o) const {
    return index == o.index && generation == o.generation && owner == o.owner;
  }
};

enum class ProbeKind : uint8_t {
  kForce,     // a wall's reaction or a clamped group's force, one component [N]
  kPosition,  // a wall's point, or the mean position of particles, one component [m]
  kRadial,    // mean distance of the particles from the line along `axis` through their centroid [m]
  kStat,      // a StepStats field, the time or the step count
  kEnergy,    // an Energy field or sum [J]
  kOverlap,   // the deepest particle–particle overlap [m]
};

enum class ProbeSource : uint8_t { kNone, kWall, kGroup, kParticles };

// What to measure. `particles` are indices at the time the probe is added.
struct ProbeSpec {
  ProbeKind kind = ProbeKind::kPosition;
  ProbeSource source = ProbeSource::kNone;
  int index = -1;  // the wall or the group
  int axis = 0;    // component, 0-based
  std::vector<int> particles;
  std::string quantity;  // kStat, kEnergy: the name (probe_quantities())
};

// The names a kStat or kEnergy probe may read.
const std::vector<std::string>& probe_quantities(ProbeKind kind);

template <int D>
class ProbeSet {
 public:
  // Checks the spec against the simulation (walls, groups, particle indices,
  // axis, quantity); throws InputError naming what is wrong.
  ProbeId add(const Simulation<D>& sim, const ProbeSpec& spec);
  void remove(ProbeId id);
  // Throws InputError for an id that is not a live probe of this set, saying why.
  void check(ProbeId id) const;
  bool live(ProbeId id) const;
  // The live probes, in slot order.
  std::vector<ProbeId> ids() const;

  double read(const Simulation<D>& sim, ProbeId id) const;

  // owner tag, slots (kind, source, index, axis, quantity, particle ids,
  // generation) and the free list; the index caches are rebuilt on use. The
  // tag is state too: a loaded set answers the ids the saved one gave, and
  // two simulations built apart, both with probes, differ in it (digest).
  void serialize(Archive& ar);

 private:
  struct Slot {
    uint32_t generation = 1;
    bool live = false;
    ProbeKind kind = ProbeKind::kPosition;
    ProbeSource source = ProbeSource::kNone;
    int index = -1;
    int axis = 0;
    int quantity = -1;         // index into probe_quantities(kind)
    std::vector<int64_t> ids;  // particle ids, in the order given
    mutable std::vector<int> at;  // their indices now, -1: removed
  };

  const Slot& slot(ProbeId id) const;  // checked
  void resolve(const Simulation<D>& sim, const Slot& s) const;
  double mean_component(const Simulation<D>& sim, const Slot& s) const;
  double radial_mean(const Simulation<D>& sim, const Slot& s) const;

  uint32_t owner_ = 0;  // given at the first add (0: none yet)
  std::vector<Slot> slots_;
  std::vector<uint32_t> free_;
};

}  // namespace demlab
