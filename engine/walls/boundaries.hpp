#pragma once
// The boundaries of a simulation: plane walls (with their activity),
// clamped groups of particles and forces applied to particles (a membrane's
// pressure on the boundary particles). This part checks their set-up, finds the
// particles near an active wall for the contact search, moves the walls,
// adds up their reactions and works and the groups' forces, and follows
// particle removal and re-ordering. The contact laws compute the wall
// contacts themselves (ContactLaw::compute_walls); the force schedule
// (engine/schedule) hands their results here in contact order.
#include <string>
#include <vector>

#include "engine/core/particle_store.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/walls/clamp_group.hpp"
#include "engine/walls/plane_wall.hpp"

namespace demlab {

class Archive;
struct WallPair;

template <int D>
class Boundaries {
 public:
  using Vec = typename Dim<D>::Vec;

  int add_wall(const Vec& point, const Vec& normal, const Vec& velocity, const std::string& name);
  void set_wall_active(int wall, bool active);
  void set_wall_velocity(int wall, const Vec& v);
  // The Coulomb coefficient of the wall's contacts (>= 0), or < 0 for the contact law's own μ.
  void set_wall_friction(int wall, double mu);
  // The normal force [N] the wall holds within each step (>= 0), or < 0 for none.
  void set_wall_load(int wall, double load);
  bool holds_loads() const { return holding_; }
  // imposed: bit c imposes the velocity along axis c. Every axis (the
  // default): members become fixed and non-rotating (a rigid clamp); fewer:
  // only those velocity components are imposed (a sliding clamp).
  int add_group(ParticleStore<D>& p, const std::string& name, const std::vector<int>& members, const Vec& velocity,
                unsigned imposed = ClampGroup<D>::kAllAxes);
  void set_group_velocity(ParticleStore<D>& p, int group, const Vec& v);
  // Forces on particles, held until set again (replacing the last set);
  // members must be free particles, each at most once.
  void set_applied_forces(const ParticleStore<D>& p, const std::vector<int>& members, const std::vector<Vec>& forces);
  const std::vector<int>& applied_members() const { return applied_ids_; }
  // Adds them to the particles' forces (before the integration).
  void add_applied_forces(ParticleStore<D>& p) const;
  // Their power on the particles' new velocities, Σ f·v [W]: times dt, the
  // work over the step just integrated (x_n+1 − x_n = dt v_n+1/2).
  double applied_power(const ParticleStore<D>& p) const;

  std::vector<PlaneWall<D>>& walls() { return walls_; }
  const std::vector<PlaneWall<D>>& walls() const { return walls_; }
  const std::vector<uint8_t>& active() const { return active_; }
  const std::vector<ClampGroup<D>>& groups() const { return groups_; }
  int wall_count() const { return static_cast<int>(walls_.size()); }

  // Per particle block (engine/schedule/blocks.hpp), the (particle, wall)
  // pairs with a gap below the skin, particles in order: the blocks run in
  // parallel, and joined in block order they are the list of one serial pass.
  // Empty when no wall is active.
  const std::vector<std::vector<WallPair>>& find_pairs(const ParticleStore<D>& p, double skin, ThreadPool* pool);

  // A step: the reactions and works are summed into force_sum()/work_sum()
  // (zeroed by begin_step), then end_forces() makes them the walls' own.
  void begin_step();
  Vec* force_sum() { return force_sum_.data(); }
  double* work_sum() { return work_sum_.data(); }
  // Adds each wall's work this step to `total` in wall order [J].
  void end_forces(double& total);
  // The groups' forces: the members' contact forces (members get no gravity).
  void sum_group_forces(const ParticleStore<D>& p);
  void move(double dt);

  // Particle removal (keep[i]: new index or -1) and re-ordering (rank[i]: new index).
  void remap(const std::vector<int>& keep);
  void rerank(const std::vector<int>& rank);

  // walls (point, normal, velocity, force, work, friction, name), their activity, the groups, the applied forces.
  void serialize(Archive& ar);
  // After loading: indices in range, or a damaged file could crash a step.
  void check_indices(Archive& ar, int particles) const;

 private:
  std::vector<PlaneWall<D>> walls_;
  std::vector<uint8_t> active_;
  bool holding_ = false;  // some wall holds a load
  std::vector<ClampGroup<D>> groups_;
  std::vector<int> applied_ids_;
  std::vector<double> applied_f_;  // D components per member
  std::vector<std::vector<WallPair>> block_pairs_;
  std::vector<Vec> force_sum_;
  std::vector<double> work_sum_;
};

}  // namespace demlab
