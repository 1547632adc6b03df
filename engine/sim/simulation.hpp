#pragma once
// Simulation<D> owns the particle store, the materials and their contact
// laws, the walls and clamped groups, and the contact lists; step() advances
// the explicit central-difference scheme (eq. 5–12) by one time step.
//
// Set-up changes (particles, materials, walls) mark the simulation dirty; the
// next step() validates once (masses, inertia, the critical time step,
// interactions) before it moves anything, so bad input is refused before a
// single step is taken.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/contact/cell_grid.hpp"
#include "engine/contact/contact_list.hpp"
#include "engine/core/error.hpp"
#include "engine/core/particle_store.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/laws/contact_law.hpp"
#include "engine/sim/energy.hpp"
#include "engine/thermal/thermal.hpp"

namespace demlab {

class ByteWriter;
class ByteReader;

struct Material {
  std::string name;
  double density;  // particle density [kg/m³]
  std::string law;
  LawParams params;
};

template <int D>
struct ClampGroup {
  using Vec = typename Dim<D>::Vec;
  std::string name;
  std::vector<int> members;
  Vec velocity = Vec::Zero();  // imposed on every member [m/s]
  Vec force = Vec::Zero();     // contact force the specimen exerts on the group this step [N]
};

// §3.2: global damping. Viscous: F = −α m u̇. Non-viscous (Cundall's local
// damping): F = −α |F| sign(u̇), applied per component as in PFC, with
// sign(0) = 0 so a particle at rest gets no damping force.
struct GlobalDamping {
  enum Kind { kNone, kViscous, kLocal };
  Kind kind = kNone;
  double alpha_t = 0.0;  // translation: [1/s] viscous, [-] local
  double alpha_r = 0.0;  // rotation, likewise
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

  int add_material(const Material& m);
  int material_index(const std::string& name) const;  // -1 if unknown
  const std::vector<Material>& materials() const { return materials_; }
  // A law for contacts between two different materials (same-material pairs use the material's own).
  void set_interaction(int mat_a, int mat_b, const std::string& law, const LawParams& params);

  int add_particle(const Vec& x, double radius, int material);
  // Moves a particle to another material (e.g. from a frictionless compaction
  // material to the test material); mass, time step and contact laws follow
  // at the next step.
  void set_particle_material(int i, int material);
  int add_wall(const Vec& point, const Vec& normal, const Vec& velocity = Vec::Zero(), const std::string& name = "");
  void set_wall_active(int wall, bool active);
  int add_group(const std::string& name, const std::vector<int>& members, const Vec& velocity = Vec::Zero());
  void set_group_velocity(int group, const Vec& v);
  void set_wall_velocity(int wall, const Vec& v);

  void set_gravity(const Vec& g) { gravity_ = g; }
  void set_damping(const GlobalDamping& d);
  void set_skin(double c_tol);                 // Verlet tolerance c_tol [m]; <= 0: 0.3 mean radius
  void set_inertia_scale(double s);            // §3.5 rotational-inertia scaling, >= 1
  // Δt above the critical one is refused unless force is set.
  void set_time_step(double dt, bool force = false);
  // Δt = fraction · Δt_crit when no explicit Δt was set (default 0.2).
  void set_time_step_fraction(double fraction);

  double critical_time_step();  // eq. 19–20, 28–34
  double time_step();
  void validate();
  void step(int64_t n = 1);
  // Bonds all particle–particle contacts with a gap of at most gap_tol [m]
  // (negative: each law's own "gap"); returns how many bonds were made.
  int64_t create_bonds(double gap_tol = -1.0);

  ParticleStore<D>& particles() { return p_; }
  const ParticleStore<D>& particles() const { return p_; }
  std::vector<PlaneWall<D>>& walls() { return walls_; }
  const std::vector<ClampGroup<D>>& groups() const { return groups_; }
  const Energy& energy() const { return energy_; }
  const StepStats& stats() const { return stats_; }
  double time() const { return time_; }
  int64_t steps() const { return steps_; }
  double thickness() const { return thickness_; }
  double skin() const { return skin_; }
  const Vec& gravity() const { return gravity_; }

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

  // Checkpoint and restart (engine/io/checkpoint.cpp): everything that
  // decides later steps, bit for bit; a simulation loaded from a saved one
  // steps exactly as the saved one would have. load_state replaces the whole
  // state (materials and laws included); save_state refuses a simulation
  // with the thermal module on (not stored yet).
  void save_state(ByteWriter& w) const;
  void load_state(ByteReader& r);

 private:
  struct LawSlot {
    std::unique_ptr<ContactLaw<D>> law;
    ContactList<Pair> contacts;
    ContactList<WallPair> wall_contacts;
    std::vector<Pair> fresh;
    std::vector<WallPair> fresh_walls;
  };

  void ensure_valid();
  bool needs_rebuild() const;
  void find_wall_pairs();
  void compute_forces(LawTally& tally, bool instant);
  void contact_forces(LawTally& tally, bool instant);
  void sum_wall_results(LawTally& tally, bool instant);
  void build_force_index(bool gather, int contacts, int wall_contacts);
  void set_unbalanced_ratio(double mean_resultant);
  void integrate(const LawTally& tally, bool instant);  // throws SimulationError at the first non-finite value
  std::string non_finite_state(int i) const;  // "force, velocity, ..." of particle i; "" if all finite
  // body(i, sums) for every particle, in fixed blocks of particles run in
  // parallel; sums is the block's entry of block_sums_ (zeroed first).
  template <class F>
  void particle_pass(F&& body);
  int pair_law(int i, int j) const;
  int add_law(const std::string& name, const LawParams& params);
  double critical_time_step_unchecked() const;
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
  std::vector<PlaneWall<D>> walls_;
  std::vector<uint8_t> wall_active_;
  std::vector<ClampGroup<D>> groups_;
  CellGrid<D> grid_;
  std::vector<Pair> all_pairs_;
  std::vector<std::vector<WallPair>> block_walls_;  // per particle block: its wall candidates
  std::vector<Vec> x_at_build_;
  std::vector<Vec> wall_at_build_;
  double max_disp2_ = std::numeric_limits<double>::infinity();

  Vec gravity_ = Vec::Zero();
  GlobalDamping damping_;
  double skin_ = -1.0, skin_set_ = -1.0;
  double inertia_scale_ = 1.0;
  double dt_ = -1.0, dt_fraction_ = 0.2;
  bool dt_forced_ = false;
  bool dt_auto_ = true;  // Δt follows the critical one until set explicitly
  std::vector<Vec> wall_force_;
  std::vector<double> wall_work_;
  bool dirty_ = true;
  double time_ = 0.0;
  int64_t steps_ = 0;
  Energy energy_;
  StepStats stats_;
  std::unique_ptr<ThermalModel<D>> thermal_;
  int sort_interval_ = 0;        // re-order every k-th rebuild, 0: never
  int rebuilds_since_sort_ = -1; // -1: due at the next rebuild
  std::vector<int> order_, rank_;
  mutable std::vector<int> index_by_id_;  // rebuilt by index_of when stale

  // Parallel passes (threads_ > 1; see ContactSlots): every law's contacts
  // back to back (law k's start at slot_offset_[k]), each one's slot code
  // (slot_late_), the slots, the first contact block touching each particle,
  // and per particle the slots to add, in order (entry 2·slot + role, role 1
  // for j), then its wall contacts (entry ~k for wall_out_[k]), both in
  // contact order. See build_force_index.
  int threads_ = 1;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<Vec> slot_f_;
  std::vector<Ang> slot_t_;
  std::vector<int> slot_offset_, slot_late_, first_block_;
  std::vector<int> late_start_, late_entry_;
  bool gather_stale_ = true;
  bool index_gather_ = false;  // whether the index has the slots (see build_force_index)
  int index_contacts_ = -1, index_walls_ = -1;  // the contacts it was built for
  std::vector<LawTally> block_tally_;
  // The contact pass's blocks (see plan_contact_jobs): law `law`'s contacts
  // [begin, end), tallied in block_tally_[tally], and its wall contacts
  // [wall_begin, wall_end), whose results go to wall_out_ (law k's from
  // wall_offset_[k]).
  struct ContactJob {
    int law, tally, begin, end, wall_begin, wall_end;
  };
  static int contact_block(int law, int i, int particle_blocks);
  void plan_contact_jobs(int particle_blocks);
  std::vector<ContactJob> jobs_;
  std::vector<WallContactResult<D>> wall_out_;
  std::vector<int> wall_offset_;
  struct BlockSums {
    double ke_t = 0, ke_r = 0, damp = 0, grav = 0, clamp = 0, max_d2 = 0, resultant = 0;
    int n_free = 0;
    int bad = -1;   // first particle of the block with a non-finite value
    int n_bad = 0;  // particles of the block with one
  };
  std::vector<BlockSums> block_sums_;
};

}  // namespace demlab
