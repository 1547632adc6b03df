#include "engine/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/integrate/divergence.hpp"
#include "engine/laws/registry.hpp"
#include "engine/schedule/blocks.hpp"
#include "engine/walls/held_load.hpp"

namespace demlab {

template <int D>
Simulation<D>::Simulation(double thickness) : thickness_(D == 2 ? thickness : 1.0) {
  if (!(thickness > 0.0) || !std::isfinite(thickness))
    input_error("disc thickness = ", thickness, " m, expected a finite value > 0");
  set_threads(default_threads());
}

template <int D>
Simulation<D>::~Simulation() = default;
template <int D>
Simulation<D>::Simulation(Simulation&&) = default;
template <int D>
Simulation<D>& Simulation<D>::operator=(Simulation&&) = default;

template <int D>
LawSlot<D> Simulation<D>::make_slot(const std::string& name, const LawParams& params) const {
  LawSlot slot;
  slot.law = make_law<D>(name, params, thickness_);
  slot.contacts.stride = slot.law->history_size();
  slot.contacts.persistent = slot.law->persistent_slot();
  slot.wall_contacts.stride = slot.law->wall_history_size();
  return slot;
}

template <int D>
int Simulation<D>::add_law(const std::string& name, const LawParams& params) {
  laws_.push_back(make_slot(name, params));
  return static_cast<int>(laws_.size()) - 1;
}

template <int D>
int Simulation<D>::add_material(const Material& m) {
  if (m.name.empty()) input_error("material: empty name");
  if (material_index(m.name) >= 0) input_error("material '", m.name, "' defined twice");
  if (!(m.density > 0.0) || !std::isfinite(m.density))
    input_error("material '", m.name, "': density = ", m.density, " kg/m³, expected a finite value > 0");
  if (materials_.size() >= 65535) input_error("too many materials");
  int law;
  try {
    law = add_law(m.law, m.params);
  } catch (const InputError& e) {
    input_error("material '", m.name, "': ", e.what());
  }
  materials_.push_back(m);
  material_law_.push_back(law);
  for (auto& row : interaction_) row.push_back(-1);
  interaction_.push_back(std::vector<int>(materials_.size(), -1));
  const int k = static_cast<int>(materials_.size()) - 1;
  interaction_[k][k] = law;
  dirty_ = true;
  return k;
}

template <int D>
void Simulation<D>::replace_unused_material(int k, const Material& m) {
  const int n = static_cast<int>(materials_.size());
  if (k < 0 || k >= n) input_error("replace_unused_material: material index ", k, " out of range (", n, " materials)");
  Material& old = materials_[k];
  if (m.name != old.name || m.law != old.law)
    input_error("replace_unused_material: material ", k, " is '", old.name, "' (law ", old.law, "), not '", m.name,
                "' (law ", m.law, ")");
  if (!(m.density > 0.0) || !std::isfinite(m.density))
    input_error("material '", m.name, "': density = ", m.density, " kg/m³, expected a finite value > 0");
  for (int i = 0; i < p_.size(); ++i)
    if (p_.material[i] == k) input_error("replace_unused_material: particle ", i, " uses material '", m.name, "'");
  // The law slot must be this material's alone (add_material gives each its own).
  const int slot = material_law_[k];
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if ((a != k || b != k) && interaction_[a][b] == slot)
        input_error("replace_unused_material: the law of material '", m.name, "' is shared with another pair");
  try {
    laws_[slot] = make_slot(m.law, m.params);
  } catch (const InputError& e) {
    input_error("material '", m.name, "': ", e.what());
  }
  old = m;
  dirty_ = true;
}

template <int D>
int Simulation<D>::material_index(const std::string& name) const {
  for (size_t k = 0; k < materials_.size(); ++k)
    if (materials_[k].name == name) return static_cast<int>(k);
  return -1;
}

template <int D>
void Simulation<D>::set_interaction(int a, int b, const std::string& law, const LawParams& params) {
  const int n = static_cast<int>(materials_.size());
  if (a < 0 || a >= n || b < 0 || b >= n) input_error("set_interaction: material index out of range");
  const int slot = add_law(law, params);
  interaction_[a][b] = interaction_[b][a] = slot;
  dirty_ = true;
}

template <int D>
int Simulation<D>::add_particle(const Vec& x, double radius, int material) {
  if (!x.allFinite()) input_error("particle ", p_.size(), ": non-finite position (", x.transpose(), ")");
  if (!(radius > 0.0) || !std::isfinite(radius))
    input_error("particle ", p_.size(), ": radius = ", radius, " m, expected a finite value > 0");
  if (material < 0 || material >= static_cast<int>(materials_.size()))
    input_error("particle ", p_.size(), ": material index ", material, " unknown (", materials_.size(),
                " materials defined)");
  dirty_ = true;
  const int i = p_.add(x, radius, static_cast<uint16_t>(material));
  if (thermal_) thermal_->resize(p_.size());
  return i;
}

template <int D>
void Simulation<D>::set_particle_material(int i, int material) {
  if (i < 0 || i >= p_.size()) input_error("particle index ", i, " out of range [0, ", p_.size(), ")");
  if (material < 0 || material >= static_cast<int>(materials_.size()))
    input_error("particle ", p_.id[i], ": material index ", material, " unknown (", materials_.size(),
                " materials defined)");
  if (p_.material[i] == material) return;
  p_.material[i] = static_cast<uint16_t>(material);
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_density_factor(int i, double factor) {
  if (i < 0 || i >= p_.size()) input_error("particle index ", i, " out of range [0, ", p_.size(), ")");
  if (!(factor > 0.0) || !std::isfinite(factor))
    input_error("particle ", p_.id[i], ": density factor = ", factor, ", expected a finite value > 0");
  if (p_.density_factor[i] == factor) return;
  p_.density_factor[i] = factor;
  dirty_ = true;
}

template <int D>
int Simulation<D>::add_wall(const Vec& point, const Vec& normal, const Vec& velocity, const std::string& name) {
  const int w = bounds_.add_wall(point, normal, velocity, name);
  dirty_ = true;
  return w;
}

template <int D>
void Simulation<D>::set_wall_active(int wall, bool active) {
  bounds_.set_wall_active(wall, active);
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_wall_velocity(int wall, const Vec& v) {
  bounds_.set_wall_velocity(wall, v);
}

template <int D>
void Simulation<D>::set_wall_friction(int wall, double mu) {
  bounds_.set_wall_friction(wall, mu);
}

template <int D>
void Simulation<D>::set_wall_load(int wall, double load) {
  bounds_.set_wall_load(wall, load);
}

template <int D>
void Simulation<D>::set_applied_forces(const std::vector<int>& members, const std::vector<Vec>& forces) {
  bounds_.set_applied_forces(p_, members, forces);
}

template <int D>
int Simulation<D>::add_group(const std::string& name, const std::vector<int>& members, const Vec& velocity,
                             unsigned imposed) {
  const int g = bounds_.add_group(p_, name, members, velocity, imposed);
  dirty_ = true;
  return g;
}

template <int D>
void Simulation<D>::set_group_velocity(int group, const Vec& v) {
  bounds_.set_group_velocity(p_, group, v);
}

template <int D>
void Simulation<D>::set_damping(const GlobalDamping& d) {
  integrator_.set_damping(d);
}

template <int D>
void Simulation<D>::set_skin(double c_tol) {
  if (!std::isfinite(c_tol)) input_error("Verlet tolerance c_tol = ", c_tol, ", expected a finite value");
  skin_set_ = c_tol;
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_inertia_scale(double s) {
  if (!(s >= 1.0) || !std::isfinite(s)) input_error("rotational inertia scale = ", s, ", expected a finite value >= 1");
  inertia_scale_ = s;
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_time_step(double dt, bool force) {
  dt_.set(dt, force);
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_time_step_fraction(double fraction) {
  dt_.set_fraction(fraction);
  dirty_ = true;
}

template <int D>
double Simulation<D>::critical_time_step() {
  ensure_valid();
  return critical_time_step_unchecked();
}

template <int D>
double Simulation<D>::critical_time_step_unchecked() const {
  std::vector<const ContactLaw<D>*> law_of(materials_.size());
  for (size_t m = 0; m < materials_.size(); ++m) law_of[m] = laws_[material_law_[m]].law.get();
  return demlab::critical_time_step(p_, law_of);
}

template <int D>
double Simulation<D>::time_step() {
  ensure_valid();
  return dt_.dt;
}

template <int D>
void Simulation<D>::ensure_valid() {
  if (dirty_) validate();
}

template <int D>
void Simulation<D>::validate() {
  dirty_ = false;
  const double volume_scale = D == 2 ? thickness_ : 1.0;
  double r_sum = 0.0;
  for (int i = 0; i < p_.size(); ++i) {
    // §3.3, m = γ V; a factor of 1 leaves γ the material's, bit for bit
    const double density = materials_[p_.material[i]].density * p_.density_factor[i];
    const double mass = density * T::volume(p_.r[i]) * volume_scale;
    p_.m[i] = mass;
    p_.inv_m[i] = 1.0 / mass;
    p_.inertia[i] = T::kInertiaFactor * mass * p_.r[i] * p_.r[i] * inertia_scale_;  // eq. 31–32
    p_.inv_inertia[i] = 1.0 / p_.inertia[i];
    r_sum += p_.r[i];
  }
  if (skin_set_ > 0.0) {
    skin_ = skin_set_;
  } else if (p_.size() > 0) {
    skin_ = 0.3 * r_sum / p_.size();  // §3.7: c_tol between 0.1 r and 0.5 r
  } else {
    skin_ = 0.0;
  }
  if (p_.size() > 0) {
    try {
      check_interactions();
      dt_.resolve(critical_time_step_unchecked());
    } catch (const InputError&) {
      dirty_ = true;
      throw;
    }
  }
  max_disp2_ = std::numeric_limits<double>::infinity();  // force a rebuild
}

// Every pair of materials that particles use needs a law, checked before
// the first step instead of when two such particles first come close.
template <int D>
void Simulation<D>::check_interactions() const {
  const int nm = static_cast<int>(materials_.size());
  std::vector<uint8_t> used(nm, 0);
  for (uint16_t m : p_.material) used[m] = 1;
  for (int a = 0; a < nm; ++a)
    for (int b = a; b < nm; ++b)
      if (used[a] && used[b] && interaction_[a][b] < 0)
        input_error("materials '", materials_[a].name, "' and '", materials_[b].name,
                    "' are both in use but no interaction law is set for that pair of materials "
                    "(set_interaction gives one)");
}

template <int D>
int Simulation<D>::pair_law(int i, int j) const {
  const int law = interaction_[p_.material[i]][p_.material[j]];
  if (law < 0)
    input_error("particles ", p_.id[i], " and ", p_.id[j], " of materials '", materials_[p_.material[i]].name,
                "' and '", materials_[p_.material[j]].name,
                "' are in contact range but no interaction law is set for that pair of materials");
  return law;
}

template <int D>
void Simulation<D>::rebuild_contacts() {
  ensure_valid();
  if (sort_.due()) sort_particles();
  sort_.rebuilt();
  grid_.find_pairs(p_.x, p_.r, skin_, all_pairs_, pool_.get());
  find_wall_pairs();
  // One law for every pair of materials (the usual case): the global list
  // is that law's, and no pair needs its law looked up.
  const bool one_law = laws_.size() == 1 && std::all_of(interaction_.begin(), interaction_.end(), [](const auto& row) {
                         return std::all_of(row.begin(), row.end(), [](int law) { return law == 0; });
                       });
  if (!one_law) {
    for (LawSlot& s : laws_) s.fresh.clear();
    // The global list is sorted, so each law's share stays sorted too.
    for (const Pair& pr : all_pairs_) laws_[pair_law(pr.i, pr.j)].fresh.push_back(pr);
  }
  for (LawSlot& s : laws_) {
    s.contacts.merge(one_law ? all_pairs_ : s.fresh, pool_.get());
    s.wall_contacts.merge(s.fresh_walls, pool_.get());
  }
  schedule_.invalidate();
  x_at_build_.resize(p_.x.size());
  for_each_block(pool_.get(), blocks_of(p_.size(), kParticleBlock), [&](int blk) {
    const int begin = blk * kParticleBlock, end = std::min(p_.size(), begin + kParticleBlock);
    std::copy(p_.x.begin() + begin, p_.x.begin() + end, x_at_build_.begin() + begin);
  });
  const std::vector<PlaneWall<D>>& walls = bounds_.walls();
  wall_at_build_.resize(walls.size());
  for (size_t w = 0; w < walls.size(); ++w) wall_at_build_[w] = walls[w].point;
  max_disp2_ = 0.0;
  ++stats_.rebuilds;
}

// Each law's wall candidates, sorted by particle.
template <int D>
void Simulation<D>::find_wall_pairs() {
  for (LawSlot& s : laws_) s.fresh_walls.clear();
  for (const std::vector<WallPair>& block : bounds_.find_pairs(p_, skin_, pool_.get()))
    for (const WallPair& w : block) laws_[material_law_[p_.material[w.i]]].fresh_walls.push_back(w);
}

template <int D>
bool Simulation<D>::needs_rebuild() const {
  // §3.7.3.6.2: rebuild once anything moved half the tolerance; until then no
  // pair outside the list can have closed the gap c_tol.
  const double limit = 0.25 * skin_ * skin_;
  if (max_disp2_ >= limit) return true;
  const std::vector<PlaneWall<D>>& walls = bounds_.walls();
  for (size_t w = 0; w < walls.size(); ++w)
    if ((walls[w].point - wall_at_build_[w]).squaredNorm() >= limit) return true;
  return false;
}

template <int D>
void Simulation<D>::set_threads(int threads) {
  if (threads < 1) input_error("threads = ", threads, ", expected >= 1");
  if (threads == threads_ && (threads == 1) == !pool_) return;
  threads_ = threads;
  pool_ = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
  schedule_.invalidate();
}

template <int D>
void Simulation<D>::compute_forces(LawTally& tally, bool instant) {
  bounds_.begin_step();
  schedule_.contact_pass(laws_, p_, bounds_.walls().data(), dt_.dt, pool_.get(), tally, instant);
  // A tenth of the skin a step: the wall stays well inside the pairs the list holds.
  if (bounds_.holds_loads())
    stats_.held_out_of_reach += hold_wall_loads(laws_, schedule_, p_, bounds_.walls(), bounds_.active(), 0.1 * skin_,
                                                bounds_.work_sum(), instant);
  const int64_t pp_active = tally.active;
  schedule_.sum_wall_results(laws_, bounds_.walls(), dt_.dt, bounds_.force_sum(), bounds_.work_sum(), tally, instant);
  stats_.contacts = pp_active;
  stats_.wall_contacts = tally.active - pp_active;
  bounds_.end_forces(energy_.wall_work);
  if (instant) stats_.mean_contact_force = tally.active > 0 ? tally.force_sum / tally.active : 0.0;
  // The late additions (slots, walls) and gravity are added, the unbalanced
  // force measured and the clamp groups' forces summed in integrate(): fewer
  // passes over the particles per step.
}

// §4: the unbalanced force certifies equilibrium and quasi-static loading.
template <int D>
void Simulation<D>::set_unbalanced_ratio(double mean_resultant) {
  if (stats_.mean_contact_force > 0.0)
    stats_.unbalanced_ratio = mean_resultant / stats_.mean_contact_force;
  else
    stats_.unbalanced_ratio = mean_resultant > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

template <int D>
void Simulation<D>::integrate(const LawTally& tally, bool instant) {
  const double dt = dt_.dt;
  bounds_.add_applied_forces(p_);
  const StepSums sum = integrator_.advance(p_, schedule_.late_adds(), x_at_build_, dt, instant, pool_.get());
  bounds_.sum_group_forces(p_);
  energy_.applied_work += bounds_.applied_power(p_) * dt;
  // Stop within the step: every particle has been updated, so the state left
  // behind shows every non-finite value of the step, not half a step.
  if (sum.first_bad >= 0)
    divergence_error(p_, steps_, sum.first_bad, sum.n_bad, dt, critical_time_step_unchecked());
  bounds_.move(dt);
  max_disp2_ = sum.max_d2;
  if (instant) {
    set_unbalanced_ratio(sum.n_free > 0 ? sum.resultant / sum.n_free : 0.0);
    energy_.kinetic_translation = sum.ke_t;
    energy_.kinetic_rotation = sum.ke_r;
    energy_.elastic = tally.elastic_energy;
  }
  energy_.damping_global += sum.damp;
  energy_.damping_contact += tally.damping_work;
  energy_.friction += tally.friction_work;
  energy_.bond_breakage += tally.broken_bond_energy;
  energy_.gravity_work += sum.grav;
  energy_.clamp_work += sum.clamp;
}

template <int D>
void Simulation<D>::step(int64_t n) {
  ensure_valid();
  if (thermal_) thermal_prepare();
  for (int64_t s = 0; s < n; ++s) {
    // The instantaneous values (kinetic and elastic energy, mean contact
    // force, unbalanced ratio) can only be read after the call's last step,
    // so only that step computes them; works are summed on every step.
    const bool instant = s + 1 == n;
    if (needs_rebuild()) rebuild_contacts();
    LawTally tally;
    compute_forces(tally, instant);
    stats_.bonds_intact = tally.bonds_intact;
    stats_.broken_tension += tally.broke_tension;
    stats_.broken_shear += tally.broke_shear;
    if (tally.broke_tension + tally.broke_shear > 0) record_breaks();
    if (thermal_ && steps_ % thermal_->settings().every == 0) thermal_->update(thermal_view());
    integrate(tally, instant);
    ++steps_;
    time_ += dt_.dt;
    if (thermal_ && !thermal_->worn_out().empty()) remove_worn_out();
  }
}

template <int D>
void Simulation<D>::record_breaks() {
  for (const auto& [law, brk] : schedule_.breaks()) {
    const Pair& pr = laws_[law].contacts.pairs[brk.k];
    broken_.push_back({p_.id[pr.i], p_.id[pr.j], static_cast<int64_t>(brk.mode), steps_ + 1});
  }
}

namespace {

// A uniform number in [0, 1) from the unordered pair of particle ids and a
// seed (splitmix64's finaliser over both), so a pair's draw is the pair's own.
double pair_draw(int64_t a, int64_t b, uint64_t seed) {
  if (a > b) std::swap(a, b);
  uint64_t x = seed ^ (static_cast<uint64_t>(a) * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(b) * 0xC2B2AE3D27D4EB4Full);
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

}  // namespace

template <int D>
int64_t Simulation<D>::create_bonds(double gap_tol, double fraction, uint64_t seed) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    input_error("create_bonds: fraction = ", fraction, ", expected in (0, 1] (the share of the pairs to bond)");
  ensure_valid();
  // The candidate list only holds pairs closer than c_tol: widen it first if
  // the bonding tolerance reaches beyond.
  double widest = gap_tol;
  if (gap_tol < 0.0)
    for (const LawSlot& s : laws_) widest = std::max(widest, s.law->bonding_gap());
  double r_max = 0.0;
  for (int i = 0; i < p_.size(); ++i) r_max = std::max(r_max, p_.r[i]);
  for (const LawSlot& s : laws_) widest = std::max(widest, s.law->bonding_reach(2.0 * r_max));
  if (widest >= skin_) {
    skin_set_ = 1.5 * widest;
    skin_ = skin_set_;
  }
  rebuild_contacts();
  int64_t made = 0;
  LawTally tally;
  const ForceSink<D> sink{p_.f.data(), p_.t.data()};
  std::vector<uint8_t> bondable;
  for (LawSlot& s : laws_) {
    ContactBatch<D> b{&p_, s.contacts.pairs.data(), s.contacts.history.data(), 0, s.contacts.size(), dt_.dt, sink, &tally};
    if (fraction < 1.0) {
      bondable.resize(s.contacts.size());
      for (int k = 0; k < s.contacts.size(); ++k) {
        const Pair& pr = s.contacts.pairs[k];
        bondable[k] = pair_draw(p_.id[pr.i], p_.id[pr.j], seed) < fraction;
      }
      b.bondable = bondable.data();
    }
    made += s.law->create_bonds(b, gap_tol);
  }
  int64_t intact = 0;
  for (const LawSlot& s : laws_) intact += s.law->count_bonds(s.contacts.history.data(), s.contacts.size());
  stats_.bonds_intact = intact;
  return made;
}

template <int D>
ThermalModel<D>& Simulation<D>::enable_thermal(const ThermalSettings& settings) {
  if (thermal_) {
    thermal_->set_settings(settings);
  } else {
    thermal_ = std::make_unique<ThermalModel<D>>(settings);
  }
  thermal_->resize(p_.size());
  return *thermal_;
}

template <int D>
ThermalView<D> Simulation<D>::thermal_view() const {
  ThermalView<D> v{&p_, bounds_.walls().data(), bounds_.wall_count(), bounds_.active().data(), {},
                   thermal_->settings().every * dt_.dt, steps_, D == 2 ? thickness_ : 1.0};
  v.laws.reserve(laws_.size());
  for (const LawSlot& s : laws_) v.laws.push_back({s.law.get(), &s.contacts, &s.wall_contacts});
  return v;
}

template <int D>
void Simulation<D>::thermal_prepare() {
  if (!thermal_->needs_check(thermal_->settings().every * dt_.dt)) return;
  if (needs_rebuild()) rebuild_contacts();
  std::vector<std::string> names;
  for (const Material& m : materials_) names.push_back(m.name);
  thermal_->check(thermal_view(), names);
}

template <int D>
double Simulation<D>::thermal_critical_time_step() {
  if (!thermal_) input_error("thermal_critical_time_step: the thermal module is off (enable_thermal first)");
  ensure_valid();
  if (needs_rebuild()) rebuild_contacts();
  return thermal_->critical_time_step(thermal_view());
}

template <int D>
void Simulation<D>::remove_worn_out() {
  const std::vector<int> worn = thermal_->worn_out();
  for (int i : worn) thermal_->record_removal({steps_, time_, p_.id[i], thermal_->wear[i], p_.r[i], thermal_->temperature[i]});
  remove_particles(worn);
}

template <int D>
void Simulation<D>::remove_particles(std::vector<int> indices) {
  const std::vector<int> keep = removal_map(std::move(indices), p_.size());
  if (keep.empty()) return;
  p_.compact(keep);
  for (LawSlot& s : laws_) {
    s.contacts.remap(keep);
    s.wall_contacts.remap(keep);
  }
  bounds_.remap(keep);
  compact_array(x_at_build_, keep);
  if (thermal_) thermal_->compact(keep);
  schedule_.invalidate();
}

template <int D>
bool Simulation<D>::sort_allowed() const {
  for (const LawSlot& s : laws_)
    if (!s.law->can_turn()) return false;
  return true;
}

template <int D>
void Simulation<D>::sort_particles() {
  ensure_valid();
  sort_.sorted();
  const int n = p_.size();
  if (n < 2 || !sort_allowed()) return;
  grid_.cell_order(p_.x, p_.r, skin_, order_);
  rank_of(order_, rank_);
  p_.permute(order_);
  for (LawSlot& s : laws_) {
    const ContactLaw<D>* law = s.law.get();
    s.contacts.reorder(rank_, [law](double* h) { law->turn(h); });
    s.wall_contacts.reorder(rank_, [](double*) {});
  }
  bounds_.rerank(rank_);
  schedule_.invalidate();
  permute_array(x_at_build_, order_);
  if (thermal_) {
    permute_array(thermal_->temperature, order_);
    permute_array(thermal_->wear, order_);
    permute_array(thermal_->tool, order_);
  }
}

template <int D>
void Simulation<D>::set_sort_interval(int rebuilds) {
  sort_.set_interval(rebuilds);
}

template <int D>
int Simulation<D>::index_of(int64_t id) const {
  auto found = [&] {
    return id >= 0 && id < static_cast<int64_t>(index_by_id_.size()) && index_by_id_[id] >= 0 &&
           index_by_id_[id] < p_.size() && p_.id[index_by_id_[id]] == id;
  };
  if (found()) return index_by_id_[id];
  index_by_id_.assign(p_.next_id, -1);
  for (int i = 0; i < p_.size(); ++i) index_by_id_[p_.id[i]] = i;
  return found() ? index_by_id_[id] : -1;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace demlab
