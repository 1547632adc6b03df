// The state of a Simulation as one member list (serialize), for checkpoint
// save and load (engine/io/checkpoint.cpp) and the identity check (digest).
// The order is the checkpoint format: a member moved here changes the file.
#include <cmath>

#include "engine/io/archive.hpp"
#include "engine/laws/registry.hpp"
#include "engine/sim/simulation.hpp"

namespace demlab {
namespace {

constexpr uint32_t kSimulationTag = 0x534d4953u;  // "SIMS"

void serialize_params(Archive& ar, const char* name, LawParams& p) {
  string_map(ar, name, p, [&](double& v) { ar.raw(&v, sizeof v); });
}

template <class P>
void serialize_list(Archive& ar, const char* name, ContactList<P>& list) {
  Archive::Name n(ar, name);
  ar.array("pairs", list.pairs), ar.array("history", list.history);
  ar.value_as<int32_t>("stride", list.stride), ar.value_as<int32_t>("persistent", list.persistent);
}

}  // namespace

void StepStats::serialize(Archive& ar) {
  Archive::Name n(ar, "stats");
  ar.value("contacts", contacts), ar.value("wall_contacts", wall_contacts), ar.value("bonds_intact", bonds_intact);
  ar.value("broken_tension", broken_tension), ar.value("broken_shear", broken_shear);
  ar.value("mean_contact_force", mean_contact_force), ar.value("unbalanced_ratio", unbalanced_ratio);
  ar.value("rebuilds", rebuilds), ar.value("held_out_of_reach", held_out_of_reach);
}

template <int D>
void Simulation<D>::serialize(Archive& ar) {
  ar.begin_section(kSimulationTag, "simulation");
  int dim = D;
  ar.value_as<int32_t>("dimension", dim);
  if (dim != D) ar.fail(cat("a ", dim, "D simulation where a ", D, "D one was expected"));
  ar.value("thickness", thickness_);
  if (ar.loading() && !(thickness_ > 0.0 && std::isfinite(thickness_))) ar.fail("damaged disc thickness");
  // materials and the law slots (name and parameters; the law objects hold no other state)
  {
    Archive::Name n(ar, "materials");
    const uint64_t nm = ar.count(materials_.size(), 3 * sizeof(uint64_t) + sizeof(double));
    if (ar.loading()) materials_.assign(nm, Material{});
    for (uint64_t k = 0; k < nm; ++k) {
      Archive::Name item(ar, "material", static_cast<int>(k));
      Material& m = materials_[k];
      ar.string("name", m.name), ar.value("density", m.density), ar.string("law", m.law);
      serialize_params(ar, "params", m.params);
    }
  }
  ar.array("material_law", material_law_);
  {
    Archive::Name n(ar, "interaction");
    const uint64_t rows = ar.count(interaction_.size(), sizeof(uint64_t));
    if (ar.loading()) interaction_.assign(rows, {});
    for (auto& row : interaction_) ar.array("row", row);
  }
  {
    Archive::Name n(ar, "laws");
    const uint64_t nl = ar.count(laws_.size(), 2 * sizeof(uint64_t));
    if (ar.loading()) {
      laws_.clear();
      laws_.resize(nl);
    }
    for (uint64_t k = 0; k < nl; ++k) {
      Archive::Name item(ar, "law", static_cast<int>(k));
      LawSlot& slot = laws_[k];
      std::string name = ar.loading() ? std::string() : slot.law->name();
      LawParams params = ar.loading() ? LawParams() : slot.law->params();
      ar.string("name", name);
      serialize_params(ar, "params", params);
      if (ar.loading()) {
        try {
          slot.law = make_law<D>(name, params, thickness_);
        } catch (const InputError& e) {
          ar.fail(cat("contact law '", name, "' cannot be made again: ", e.what()));
        }
      }
      serialize_list(ar, "contacts", slot.contacts);
      serialize_list(ar, "wall_contacts", slot.wall_contacts);
      if (ar.loading() &&
          (slot.contacts.stride != slot.law->history_size() ||
           slot.wall_contacts.stride != slot.law->wall_history_size() ||
           slot.contacts.history.size() != slot.contacts.pairs.size() * size_t(slot.contacts.stride) ||
           slot.wall_contacts.history.size() != slot.wall_contacts.pairs.size() * size_t(slot.wall_contacts.stride)))
        ar.fail(cat("contact list of law '", name, "' does not match its history size"));
    }
  }
  if (ar.loading() && (material_law_.size() != materials_.size() || interaction_.size() != materials_.size()))
    ar.fail("material tables of different sizes");
  p_.serialize(ar);
  bounds_.serialize(ar);
  // Verlet bookkeeping: when the list is rebuilt next
  fixed_array(ar, "x_at_build", x_at_build_), fixed_array(ar, "wall_at_build", wall_at_build_);
  ar.value("max_disp2", max_disp2_);
  // settings and clocks
  integrator_.serialize(ar);
  ar.value("skin", skin_), ar.value("skin_set", skin_set_), ar.value("inertia_scale", inertia_scale_);
  dt_.serialize(ar);
  ar.value_as<uint8_t>("dirty", dirty_);
  ar.value("time", time_), ar.value("steps", steps_);
  energy_.serialize(ar);
  stats_.serialize(ar);
  ar.array("broken_bonds", broken_);
  sort_.serialize(ar);
  probes_.serialize(ar);
  ar.end_section("simulation");
}

// Indices must be in range, or a damaged file that passed the checksum could crash a step.
template <int D>
void Simulation<D>::check_loaded(Archive& ar) const {
  const int np = p_.size(), nm = static_cast<int>(materials_.size()), nl = static_cast<int>(laws_.size());
  const int nw = bounds_.wall_count(), ng = static_cast<int>(bounds_.groups().size());
  for (uint16_t m : p_.material)
    if (m >= nm) ar.fail("particle material index out of range");
  for (int l : material_law_)
    if (l < 0 || l >= nl) ar.fail("material law slot out of range");
  for (const auto& row : interaction_) {
    if (static_cast<int>(row.size()) != nm) ar.fail("material tables of different sizes");
    for (int l : row)
      if (l < -1 || l >= nl) ar.fail("interaction law slot out of range");
  }
  for (const LawSlot& slot : laws_) {
    for (const Pair& pr : slot.contacts.pairs)
      if (pr.i < 0 || pr.j >= np || pr.i >= pr.j) ar.fail("contact pair index out of range");
    for (const WallPair& pr : slot.wall_contacts.pairs)
      if (pr.i < 0 || pr.i >= np || pr.wall < 0 || pr.wall >= nw) ar.fail("wall contact index out of range");
  }
  bounds_.check_indices(ar, np);
  int64_t by_mode[2] = {0, 0};
  for (const BrokenBond& b : broken_) {
    if (b.mode != 0 && b.mode != 1) ar.fail("broken bond of an unknown mode");
    if (b.step < 0 || b.step > steps_ || b.id_i < 0 || b.id_j < 0 || b.id_i >= p_.next_id || b.id_j >= p_.next_id)
      ar.fail("broken bond step or particle id out of range");
    ++by_mode[b.mode];
  }
  if (by_mode[0] != stats_.broken_tension || by_mode[1] != stats_.broken_shear)
    ar.fail("broken bond record disagrees with the broken bond counts");
  for (int g : p_.group)
    if (g < -1 || g >= ng) ar.fail("particle group index out of range");
  if ((!x_at_build_.empty() && static_cast<int>(x_at_build_.size()) != np) ||
      (!wall_at_build_.empty() && static_cast<int>(wall_at_build_.size()) != nw))
    ar.fail("Verlet reference positions of the wrong length");
}

// Writing and hashing leave the simulation as it is: serialize only reads
// its members then, so the const_casts below do not modify anything.
template <int D>
void Simulation<D>::save_state(ByteWriter& w) const {
  if (thermal_)
    input_error("checkpoint: the thermal module (sim:enable_thermal) is on; its state is not stored in a "
                "checkpoint yet, so this run cannot be checkpointed");
  size_t contacts = 0;
  for (const LawSlot& s : laws_)
    contacts += s.contacts.history.size() + s.wall_contacts.history.size() + 2 * (s.contacts.size() + s.wall_contacts.size());
  w.reserve_more(static_cast<size_t>(p_.size()) * (16 * D * sizeof(double) + 64) + contacts * sizeof(double) + 4096);
  ArchiveWriter ar(w);
  const_cast<Simulation&>(*this).serialize(ar);
}

template <int D>
void Simulation<D>::load_state(ByteReader& r) {
  Simulation<D> s;  // built aside, moved in only once complete and checked
  ArchiveReader ar(r);
  s.serialize(ar);
  s.check_loaded(ar);
  adopt_state(std::move(s));
}

template <int D>
void Simulation<D>::adopt_state(Simulation&& s) {
  // The thread count stays this simulation's; the scratch, the caches and
  // the force schedule's index start afresh (rebuilt on use).
  std::swap(s.pool_, pool_);
  std::swap(s.threads_, threads_);
  *this = std::move(s);
}

template <int D>
StateDigest Simulation<D>::digest() const {
  StateDigest d;
  const_cast<Simulation&>(*this).serialize(d);
  return d;
}

template void Simulation<2>::serialize(Archive&);
template void Simulation<3>::serialize(Archive&);
template void Simulation<2>::check_loaded(Archive&) const;
template void Simulation<3>::check_loaded(Archive&) const;
template void Simulation<2>::save_state(ByteWriter&) const;
template void Simulation<3>::save_state(ByteWriter&) const;
template void Simulation<2>::load_state(ByteReader&);
template void Simulation<3>::load_state(ByteReader&);
template void Simulation<2>::adopt_state(Simulation<2>&&);
template void Simulation<3>::adopt_state(Simulation<3>&&);
template StateDigest Simulation<2>::digest() const;
template StateDigest Simulation<3>::digest() const;

}  // namespace demlab
