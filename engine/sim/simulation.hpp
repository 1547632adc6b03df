#pragma once
// Simulation<D> owns the particle store, the materials and their contact
// laws with their contact lists, and its parts, and sequences them; step()
// advances the explicit central-difference scheme (eq. 5–12) by one step:
//   contact search (engine/contact)  when anything moved half the skin;
//   force schedule (engine/schedule) every law's contacts, in parallel
//                                    blocks that keep the serial bits;
//   heat and wear (engine/thermal)   when enabled;
//   integrator (engine/integrate)    velocities, rotations, positions,
//                                    damping, the divergence check;
//   boundaries (engine/walls)        wall reactions and motion, group forces;
//   removal and re-ordering (engine/sim/reorder.hpp) follow every part.
//
// Set-up changes (particles, materials, walls) mark the simulation dirty; the
// next step() validates once (masses, inertia, the critical time step, a law
// for every pair of materials in use) before it moves anything, so bad input
// is refused before a single step is taken.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/contact/broken_bonds.hpp"
#include "engine/contact/cell_grid.hpp"
#include "engine/contact/contact_list.hpp"
#include "engine/contact/law_slot.hpp"
#include "engine/core/error.hpp"
#include "engine/core/particle_store.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/integrate/damping.hpp"
#include "engine/integrate/integrator.hpp"
#include "engine/integrate/time_step.hpp"
#include "engine/laws/contact_law.hpp"
#include "engine/probes/probe_set.hpp"
#include "engine/schedule/force_schedule.hpp"
#include "engine/sim/energy.hpp"
#include "engine/sim/reorder.hpp"
#include "engine/thermal/thermal.hpp"
#include "engine/walls/boundaries.hpp"

namespace demlab {

class Archive;
class ByteWriter;
class ByteReader;
class StateDigest;

struct Material {
  std::string name;
  double density;  // particle density [kg/m³], before any per-particle density factor
  std::string law;
  LawParams params;
};

struct StepStats {
  int64_t contacts = 0;       // particle–particle contacts carrying force
  int64_t wall_contacts = 0;
  int64_t bonds_intact = 0;
  int64_t broken_tension = 0; // bonds failed since the start, by mode
  int64_t broken_shear = 0;
  // These two, like Energy's kinetic and elastic parts, are those of the last
  // step of the last step(n) call (the only step whose values can be read,
  // so the only one that computes them).
  double mean_contact_force = 0.0;  // [N]
  double unbalanced_ratio = 0.0;    // mean |ΣF| on free particles / mean contact force
  int64_t rebuilds = 0;             // Verlet list rebuilds since the start
  int64_t held_out_of_reach = 0;    // steps × walls whose held load was beyond a step's travel

  void serialize(Archive& ar);
};

template <int D>
class Simulation {
 public:
  using T = Dim<D>;
  using Vec = typename T::Vec;
  using Ang = typename T::Ang;

  // thickness: disc thickness in 2D [m] (masses and stiffnesses per unit
  // thickness scale with it); ignored in 3D.
  explicit Simulation(double thickness = 1.0);
  ~Simulation();
  Simulation(Simulation&&);
  Simulation& operator=(Simulation&&);

  int add_material(const Material& m);
  int material_index(const std::string& name) const;  // -1 if unknown
  const std::vector<Material>& materials() const { return materials_; }
  // Gives material k, which no particle uses yet, the density and parameters
  // of m (same name and law): its law is made again, so the simulation steps
  // as if k had been added with them (a packing prepared once and loaded for
  // another parameter set, lua/bind_packing.cpp). InputError otherwise.
  void replace_unused_material(int k, const Material& m);
  // A law for contacts between two different materials (same-material pairs use the material's own).
  void set_interaction(int mat_a, int mat_b, const std::string& law, const LawParams& params);

  int add_particle(const Vec& x, double radius, int material);
  // Moves a particle to another material (e.g. from a frictionless compaction
  // material to the test material); mass, time step and contact laws follow
  // at the next step.
  void set_particle_material(int i, int material);
  // The particle's density becomes factor × its material's (§3.3: a bulk or
  // micro density instead of the material's); mass, inertia and time step
  // follow at the next step.
  void set_density_factor(int i, double factor);
  int add_wall(const Vec& point, const Vec& normal, const Vec& velocity = Vec::Zero(), const std::string& name = "");
  void set_wall_active(int wall, bool active);
  // imposed: the axes whose velocity the group imposes (bit c: axis c); all
  // of them, a rigid clamp; fewer, a sliding clamp (engine/walls/clamp_group.hpp).
  int add_group(const std::string& name, const std::vector<int>& members, const Vec& velocity = Vec::Zero(),
                unsigned imposed = ClampGroup<D>::kAllAxes);
  void set_group_velocity(int group, const Vec& v);
  void set_wall_velocity(int wall, const Vec& v);
  void set_wall_friction(int wall, double mu);  // < 0: the contact law's own μ
  // >= 0: the normal force [N] the wall's contacts push it with, held within
  // every step (engine/walls/held_load.hpp); < 0: released.
  void set_wall_load(int wall, double load);
  // Forces on free particles, held every step until set again (engine/walls/boundaries.hpp).
  void set_applied_forces(const std::vector<int>& members, const std::vector<Vec>& forces);

  void set_gravity(const Vec& g) { integrator_.set_gravity(g); }
  void set_damping(const GlobalDamping& d);
  void set_skin(double c_tol);                 // Verlet tolerance c_tol [m]; <= 0: 0.3 mean radius
  void set_inertia_scale(double s);            // §3.5 rotational-inertia scaling, >= 1
  // Δt above the critical one is refused unless force is set.
  void set_time_step(double dt, bool force = false);
  // Δt = fraction · Δt_crit when no explicit Δt was set (default 0.2).
  void set_time_step_fraction(double fraction);

  double critical_time_step();  // eq. 19–20, 28–34
  double time_step();
  // Masses and inertia from the materials, the skin, Δt against the critical
  // one, and a contact law for every pair of materials that particles use
  // (InputError naming both materials otherwise).
  void validate();
  void step(int64_t n = 1);
  // Bonds all particle–particle contacts with a gap of at most gap_tol [m]
  // (negative: each law's own "gap"); returns how many bonds were made.
  // fraction < 1 bonds only the pairs a hash of their particle ids and
  // `seed` draws with that probability (in (0, 1]; InputError otherwise):
  // the same pairs for any contact order or thread count, and the pairs of
  // a smaller fraction a subset of a larger one's.
  int64_t create_bonds(double gap_tol = -1.0, double fraction = 1.0, uint64_t seed = 0);

  ParticleStore<D>& particles() { return p_; }
  const ParticleStore<D>& particles() const { return p_; }
  std::vector<PlaneWall<D>>& walls() { return bounds_.walls(); }
  const std::vector<ClampGroup<D>>& groups() const { return bounds_.groups(); }
  const Energy& energy() const { return energy_; }
  const StepStats& stats() const { return stats_; }
  // Every bond that failed since the simulation was made, in the order they
  // failed (within a step, in contact order): one entry per failure counted
  // in stats().broken_tension and broken_shear.
  const std::vector<BrokenBond>& broken_bonds() const { return broken_; }
  double time() const { return time_; }
  int64_t steps() const { return steps_; }
  double thickness() const { return thickness_; }
  double skin() const { return skin_; }
  const Vec& gravity() const { return integrator_.gravity(); }

  // The contact lists, for measurement and tests (valid after a step or rebuild_contacts()).
  int law_count() const { return static_cast<int>(laws_.size()); }
  const ContactLaw<D>& law(int k) const { return *laws_[k].law; }
  const ContactList<Pair>& contacts(int law) const { return laws_[law].contacts; }
  const ContactList<WallPair>& wall_contacts(int law) const { return laws_[law].wall_contacts; }
  void rebuild_contacts();

  // §3.8 heat and wear (engine/thermal): off until enabled; a run without it
  // does no thermal work. Enabling again replaces the settings and keeps the
  // temperatures. The thermal update runs between the force pass and the
  // integration; tool particles worn through are removed at the end of the step.
  ThermalModel<D>& enable_thermal(const ThermalSettings& settings = {});
  ThermalModel<D>* thermal() { return thermal_.get(); }  // nullptr when off
  const ThermalModel<D>* thermal() const { return thermal_.get(); }
  // Stable limit of the explicit heat update for the contacts now [s].
  double thermal_critical_time_step();

  // Removes particles by index: their contacts are closed (dropped with their
  // history, bonds included), clamp groups lose them, later particles move
  // down (the order is kept) and keep their ids. Per-particle arrays held
  // outside the store (the thermal module's) are compacted with it.
  void remove_particles(std::vector<int> indices);

  // Cache locality: re-orders the particles cell by cell of the contact grid,
  // so that the particles of neighbouring contacts sit close in memory.
  // Particle indices change (contact lists, clamp groups, wall contacts and
  // the thermal arrays follow); ids do not, and index_of(id) finds a particle
  // again. sort_particles() does it now; with set_sort_interval(k) > 0 it
  // happens at the next Verlet rebuild and every k-th rebuild after (off by
  // default, so indices stay those add_particle returned unless asked).
  void sort_particles();
  void set_sort_interval(int rebuilds);
  int index_of(int64_t id) const;  // -1 if no such particle (removed)

  // Threads of the force and integration passes (default: default_threads()).
  // Every result (positions, forces, energies, the run file) is bitwise the
  // same for any thread count: the work is cut into fixed blocks, forces are
  // gathered per particle in contact order and partial sums added in block
  // order.
  void set_threads(int threads);
  int threads() const { return threads_; }

  // Probes (engine/probes/probe_set.hpp): what a protocol reads every record
  // row, declared once and read in one call; their ids stay valid across
  // re-sorting, particle removal and checkpoint restart, and an id that is
  // stale or another simulation's is refused (InputError).
  ProbeId add_probe(const ProbeSpec& spec) { return probes_.add(*this, spec); }
  void remove_probe(ProbeId id) { probes_.remove(id); }
  double read_probe(ProbeId id) const { return probes_.read(*this, id); }
  const ProbeSet<D>& probes() const { return probes_; }

  // Checkpoint and restart (engine/io/checkpoint.cpp): everything that
  // decides later steps, bit for bit; a simulation loaded from a saved one
  // steps exactly as the saved one would have. load_state replaces the whole
  // state (materials and laws included); save_state refuses a simulation
  // with the thermal module on (not stored yet).
  void save_state(ByteWriter& w) const;
  void load_state(ByteReader& r);
  // Takes other's whole state, keeping this simulation's threads.
  void adopt_state(Simulation&& other);
  // The one member list behind both: each part's serialize in order
  // (engine/core/archive.hpp). digest() compares two states member by member.
  void serialize(Archive& ar);
  StateDigest digest() const;

 private:
  using LawSlot = demlab::LawSlot<D>;

  void ensure_valid();
  void check_interactions() const;
  bool needs_rebuild() const;
  void find_wall_pairs();
  void compute_forces(LawTally& tally, bool instant);
  void record_breaks();  // the last contact pass's failures into broken_
  void integrate(const LawTally& tally, bool instant);  // throws SimulationError at the first non-finite value
  void set_unbalanced_ratio(double mean_resultant);
  int pair_law(int i, int j) const;
  LawSlot make_slot(const std::string& name, const LawParams& params) const;
  int add_law(const std::string& name, const LawParams& params);
  double critical_time_step_unchecked() const;
  void check_loaded(Archive& ar) const;  // indices in range after loading
  ThermalView<D> thermal_view() const;
  void thermal_prepare();
  void remove_worn_out();
  bool sort_allowed() const;

  double thickness_;
  ParticleStore<D> p_;
  std::vector<Material> materials_;
  std::vector<int> material_law_;              // law slot of each material
  std::vector<std::vector<int>> interaction_;  // law slot per material pair, -1: none
  std::vector<LawSlot> laws_;
  Boundaries<D> bounds_;
  // Contact search: the Verlet list is rebuilt once anything moved half the
  // skin since the positions at the last build.
  CellGrid<D> grid_;
  std::vector<Pair> all_pairs_;
  std::vector<Vec> x_at_build_;
  std::vector<Vec> wall_at_build_;
  double max_disp2_ = std::numeric_limits<double>::infinity();
  double skin_ = -1.0, skin_set_ = -1.0;

  ForceSchedule<D> schedule_;
  Integrator<D> integrator_;
  double inertia_scale_ = 1.0;
  TimeStep dt_;
  bool dirty_ = true;
  double time_ = 0.0;
  int64_t steps_ = 0;
  Energy energy_;
  StepStats stats_;
  std::vector<BrokenBond> broken_;
  std::unique_ptr<ThermalModel<D>> thermal_;
  SortSchedule sort_;
  std::vector<int> order_, rank_;
  mutable std::vector<int> index_by_id_;  // rebuilt by index_of when stale
  ProbeSet<D> probes_;

  int threads_ = 1;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace demlab
