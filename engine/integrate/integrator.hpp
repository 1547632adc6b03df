#pragma once
// The explicit central-difference scheme (eq. 3–17): per particle, the force
// schedule's late additions, gravity, global damping, the half-step
// velocities, the rotation (2D: eq. 12; 3D: eq. 14–17) and the position;
// then the displacement since the last contact search (for the Verlet
// criterion) and the divergence check. One pass over the particles in fixed
// blocks (engine/schedule/blocks.hpp), run in parallel, with the sums (kinetic
// energy, works, the unbalanced force) kept per block and added in block
// order, so that they keep their bits for any thread count.
#include <vector>

#include "engine/core/particle_store.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/integrate/damping.hpp"
#include "engine/schedule/force_schedule.hpp"

namespace demlab {

class Archive;

// One step's sums over the particles.
struct StepSums {
  double ke_t = 0, ke_r = 0;  // kinetic energy at the whole step [J] (instant steps)
  double damp = 0;            // dissipated by global damping [J]
  double grav = 0;            // done by gravity [J]
  double clamp = 0;           // done by the fixed particles' constraint [J]
  double max_d2 = 0;          // largest squared displacement since the last contact search [m²]
  double resultant = 0;       // Σ |ΣF| over free particles [N] (instant steps)
  int n_free = 0;
  int first_bad = -1;  // the lowest index that diverged, -1: none
  int n_bad = 0;
};

template <int D>
class Integrator {
 public:
  using Vec = typename Dim<D>::Vec;

  void set_gravity(const Vec& g) { gravity_ = g; }
  const Vec& gravity() const { return gravity_; }
  void set_damping(const GlobalDamping& d);  // throws InputError (GlobalDamping::check)
  const GlobalDamping& damping() const { return damping_; }

  // Advances every particle by dt. x_at_build: positions at the last contact
  // search. instant: the step whose kinetic energy and unbalanced force are
  // read (the last of a step(n) call). A diverged particle is counted in the
  // sums, not thrown: the caller finishes the step's bookkeeping first.
  StepSums advance(ParticleStore<D>& p, const LateAdds<D>& late, const std::vector<Vec>& x_at_build, double dt,
                   bool instant, ThreadPool* pool);

  void serialize(Archive& ar);  // gravity, damping

 private:
  Vec gravity_ = Vec::Zero();
  GlobalDamping damping_;
  std::vector<StepSums> block_sums_;
};

}  // namespace demlab
