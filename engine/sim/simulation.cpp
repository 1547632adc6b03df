#include "engine/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "engine/laws/registry.hpp"

#if defined(__GNUC__)
#define DEMLAB_ALWAYS_INLINE __attribute__((always_inline))
#else
#define DEMLAB_ALWAYS_INLINE
#endif

namespace demlab {
namespace {

// Fixed work blocks: the cut depends on the problem only, never on the thread
// count, so partial sums kept per block and added in block order come out the
// same for any number of threads.
constexpr int kParticleBlock = 2048;

int blocks_of(int n, int block) { return (n + block - 1) / block; }

}  // namespace
namespace {

template <class V>
bool finite(const V& v) {
  return v.allFinite();
}
inline bool finite(double v) { return std::isfinite(v); }

inline double sign(double v) { return (v > 0.0) - (v < 0.0); }

// The sum of every component: finite if every component is (an overflow of
// the sum of finite values is checked component by component afterwards), so
// the divergence check costs one isfinite per particle and step.
template <class V>
double component_sum(const V& v) {
  return v.sum();
}
inline double component_sum(double v) { return v; }
inline double component_sum(const Dim<2>::Rot& q) { return q.c + q.s + q.theta; }
inline double component_sum(const Eigen::Quaterniond& q) { return q.coeffs().sum(); }
template <class V>
bool all_finite(const V& v) {
  return std::isfinite(component_sum(v));
}
template <class V>
bool all_finite_each(const V& v) {
  if constexpr (std::is_same_v<V, Dim<2>::Rot>) return std::isfinite(v.c) && std::isfinite(v.s) && std::isfinite(v.theta);
  else if constexpr (std::is_same_v<V, Eigen::Quaterniond>) return v.coeffs().allFinite();
  else return finite(v);
}

}  // namespace

// The first non-finite value of a step, found in integrate(): the particle of
// lowest index holding one, and which of its quantities (in the order they
// are computed: force and torque, then velocities, then orientation and
// position) are non-finite.
template <int D>
std::string Simulation<D>::non_finite_state(int i) const {
  std::string what;
  auto add = [&what](bool ok, const char* name) {
    if (!ok) what += (what.empty() ? "" : ", ") + std::string(name);
  };
  add(all_finite_each(p_.f[i]), "force");
  add(all_finite_each(p_.t[i]), "torque");
  add(all_finite_each(p_.v[i]), "velocity");
  add(all_finite_each(p_.w[i]), "angular velocity");
  add(all_finite_each(p_.q[i]), "orientation");
  add(all_finite_each(p_.x[i]), "position");
  return what;
}

template <int D>
Simulation<D>::Simulation(double thickness) : thickness_(D == 2 ? thickness : 1.0) {
  if (!(thickness > 0.0) || !std::isfinite(thickness))
    input_error("disc thickness = ", thickness, " m, expected a finite value > 0");
  set_threads(default_threads());
}

template <int D>
Simulation<D>::~Simulation() = default;

template <int D>
int Simulation<D>::add_law(const std::string& name, const LawParams& params) {
  LawSlot slot;
  slot.law = make_law<D>(name, params, thickness_);
  slot.contacts.stride = slot.law->history_size();
  slot.contacts.persistent = slot.law->persistent_slot();
  slot.wall_contacts.stride = slot.law->wall_history_size();
  laws_.push_back(std::move(slot));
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
  if (!finite(x)) input_error("particle ", p_.size(), ": non-finite position (", x.transpose(), ")");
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
int Simulation<D>::add_wall(const Vec& point, const Vec& normal, const Vec& velocity, const std::string& name) {
  const double len = normal.norm();
  if (!finite(point) || !finite(velocity) || !(len > 0.0) || !std::isfinite(len))
    input_error("wall '", name, "': point, normal and velocity must be finite and the normal non-zero");
  PlaneWall<D> w;
  w.point = point;
  w.normal = normal / len;
  w.velocity = velocity;
  w.name = name.empty() ? cat("wall", walls_.size()) : name;
  walls_.push_back(w);
  wall_active_.push_back(1);
  dirty_ = true;
  return static_cast<int>(walls_.size()) - 1;
}

template <int D>
void Simulation<D>::set_wall_active(int wall, bool active) {
  if (wall < 0 || wall >= static_cast<int>(walls_.size())) input_error("wall index ", wall, " out of range");
  wall_active_[wall] = active;
  walls_[wall].force.setZero();
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_wall_velocity(int wall, const Vec& v) {
  if (wall < 0 || wall >= static_cast<int>(walls_.size())) input_error("wall index ", wall, " out of range");
  if (!finite(v)) input_error("wall '", walls_[wall].name, "': non-finite velocity");
  walls_[wall].velocity = v;
}

template <int D>
int Simulation<D>::add_group(const std::string& name, const std::vector<int>& members, const Vec& velocity) {
  if (!finite(velocity)) input_error("group '", name, "': non-finite velocity");
  const int g = static_cast<int>(groups_.size());
  for (int i : members) {
    if (i < 0 || i >= p_.size()) input_error("group '", name, "': particle index ", i, " out of range");
    if (p_.group[i] >= 0) input_error("group '", name, "': particle ", i, " already in group '", groups_[p_.group[i]].name, "'");
  }
  for (int i : members) {
    p_.group[i] = g;
    p_.flags[i] |= kFixed | kNoRotate;
    p_.v[i] = velocity;
    p_.w[i] = T::ang_zero();
  }
  groups_.push_back(ClampGroup<D>{name, members, velocity, Vec::Zero()});
  dirty_ = true;
  return g;
}

template <int D>
void Simulation<D>::set_group_velocity(int group, const Vec& v) {
  if (group < 0 || group >= static_cast<int>(groups_.size())) input_error("group index ", group, " out of range");
  if (!finite(v)) input_error("group '", groups_[group].name, "': non-finite velocity");
  groups_[group].velocity = v;
  for (int i : groups_[group].members) p_.v[i] = v;
}

template <int D>
void Simulation<D>::set_damping(const GlobalDamping& d) {
  if (!(d.alpha_t >= 0.0) || !(d.alpha_r >= 0.0) || !std::isfinite(d.alpha_t) || !std::isfinite(d.alpha_r))
    input_error("global damping: alpha = (", d.alpha_t, ", ", d.alpha_r, "), expected finite values >= 0");
  if (d.kind == GlobalDamping::kLocal && (d.alpha_t >= 1.0 || d.alpha_r >= 1.0))
    input_error("local (non-viscous) damping: alpha = (", d.alpha_t, ", ", d.alpha_r, "), expected < 1");
  damping_ = d;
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
  if (!(dt > 0.0) || !std::isfinite(dt)) input_error("time step = ", dt, " s, expected a finite value > 0");
  dt_ = dt;
  dt_forced_ = force;
  dt_auto_ = false;
  dirty_ = true;
}

template <int D>
void Simulation<D>::set_time_step_fraction(double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    input_error("time-step fraction = ", fraction, ", expected in (0, 1]");
  dt_fraction_ = fraction;
  dirty_ = true;
}

template <int D>
double Simulation<D>::critical_time_step() {
  ensure_valid();
  return critical_time_step_unchecked();
}

template <int D>
double Simulation<D>::critical_time_step_unchecked() const {
  double dt_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p_.size(); ++i) {
    if (p_.is_fixed(i)) continue;
    const ContactLaw<D>& law = *laws_[material_law_[p_.material[i]]].law;
    const StiffnessEstimate k = law.stiffness(p_.r[i], p_.m[i]);
    const double w_n = std::sqrt(k.kn / p_.m[i]);                         // eq. 29
    const double w_t = std::sqrt(k.kt * p_.r[i] * p_.r[i] / p_.inertia[i]);  // eq. 28, 30
    const double w_max = std::max(w_n, w_t);
    dt_min = std::min(dt_min, 2.0 / w_max * (std::sqrt(1.0 + k.xi * k.xi) - k.xi));  // eq. 20
  }
  return dt_min;
}

template <int D>
double Simulation<D>::time_step() {
  ensure_valid();
  return dt_;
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
    const double mass = materials_[p_.material[i]].density * T::volume(p_.r[i]) * volume_scale;  // §3.3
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
    const double dt_crit = critical_time_step_unchecked();
    if (dt_ <= 0.0 || dt_auto_) {
      dt_ = dt_fraction_ * dt_crit;
      dt_auto_ = true;
    } else if (dt_ > dt_crit && !dt_forced_) {
      dirty_ = true;
      input_error("time step ", dt_, " s exceeds the critical time step ", dt_crit,
                  " s (eq. 20, from the stiffest contact law and the lightest particle); "
                  "choose a smaller one or force it explicitly");
    }
  }
  max_disp2_ = std::numeric_limits<double>::infinity();  // force a rebuild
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
  if (sort_interval_ > 0 && (rebuilds_since_sort_ < 0 || rebuilds_since_sort_ >= sort_interval_)) sort_particles();
  if (rebuilds_since_sort_ >= 0) ++rebuilds_since_sort_;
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
  gather_stale_ = true;
  x_at_build_.resize(p_.x.size());
  for_each_block(pool_.get(), blocks_of(p_.size(), kParticleBlock), [&](int blk) {
    const int begin = blk * kParticleBlock, end = std::min(p_.size(), begin + kParticleBlock);
    std::copy(p_.x.begin() + begin, p_.x.begin() + end, x_at_build_.begin() + begin);
  });
  wall_at_build_.resize(walls_.size());
  for (size_t w = 0; w < walls_.size(); ++w) wall_at_build_[w] = walls_[w].point;
  max_disp2_ = 0.0;
  ++stats_.rebuilds;
}

// Each law's wall candidates (gap below the skin), sorted by particle: the
// particle blocks test their particles against every active wall in
// parallel, then their lists are joined in block order.
template <int D>
void Simulation<D>::find_wall_pairs() {
  for (LawSlot& s : laws_) s.fresh_walls.clear();
  const int nw = static_cast<int>(walls_.size());
  if (std::none_of(wall_active_.begin(), wall_active_.end(), [](uint8_t a) { return a != 0; })) return;
  const int blocks = blocks_of(p_.size(), kParticleBlock);
  if (static_cast<int>(block_walls_.size()) < blocks) block_walls_.resize(blocks);
  for_each_block(pool_.get(), blocks, [&](int blk) {
    std::vector<WallPair>& out = block_walls_[blk];
    out.clear();
    const int end = std::min(p_.size(), (blk + 1) * kParticleBlock);
    for (int i = blk * kParticleBlock; i < end; ++i) {
      for (int w = 0; w < nw; ++w) {
        if (!wall_active_[w]) continue;
        const double gap = (p_.x[i] - walls_[w].point).dot(walls_[w].normal) - p_.r[i];
        if (gap < skin_) out.push_back(WallPair{i, w});
      }
    }
  });
  for (int blk = 0; blk < blocks; ++blk)
    for (const WallPair& w : block_walls_[blk]) laws_[material_law_[p_.material[w.i]]].fresh_walls.push_back(w);
}

template <int D>
bool Simulation<D>::needs_rebuild() const {
  // §3.7.3.6.2: rebuild once anything moved half the tolerance; until then no
  // pair outside the list can have closed the gap c_tol.
  const double limit = 0.25 * skin_ * skin_;
  if (max_disp2_ >= limit) return true;
  for (size_t w = 0; w < walls_.size(); ++w)
    if ((walls_[w].point - wall_at_build_[w]).squaredNorm() >= limit) return true;
  return false;
}

template <int D>
template <class F>
void Simulation<D>::particle_pass(F&& body) {
  const int n = p_.size();
  const int nb = blocks_of(n, kParticleBlock);
  block_sums_.assign(nb, BlockSums{});
  for_each_block(pool_.get(), nb, [&](int blk) {
    BlockSums sum;  // a local, so that the sums can stay in registers
    const int end = std::min(n, (blk + 1) * kParticleBlock);
    for (int i = blk * kParticleBlock; i < end; ++i) body(i, sum);
    block_sums_[blk] = sum;
  });
}

template <int D>
void Simulation<D>::set_threads(int threads) {
  if (threads < 1) input_error("threads = ", threads, ", expected >= 1");
  if (threads == threads_ && (threads == 1) == !pool_) return;
  threads_ = threads;
  pool_ = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
  gather_stale_ = true;
}

// What each particle adds to its force after the contact pass, in the order
// of one serial pass, so that the sums keep their bits for any thread count:
// first its contributions through slots (see ContactSlots), when the contact
// blocks are shared (`gather`): those from any block after the first block
// touching the particle, blocks numbered across the laws in contact order as
// contact_forces runs them; then the results of its wall contacts, in
// contact order. The integration adds them particle by particle, just before
// it uses the force: no pass and no barrier of their own.
template <int D>
void Simulation<D>::build_force_index(bool gather, int contacts, int wall_contacts) {
  const int n = p_.size();
  late_start_.assign(n + 1, 0);
  slot_late_.assign(gather ? contacts : 0, 0);
  int slots = 0;
  if (gather) {
    first_block_.assign(n, -1);
    const int particle_blocks = blocks_of(n, kParticleBlock);
    for (size_t k = 0; k < laws_.size(); ++k) {
      const std::vector<Pair>& pairs = laws_[k].contacts.pairs;
      for (size_t c = 0; c < pairs.size(); ++c) {
        const int block = contact_block(static_cast<int>(k), pairs[c].i, particle_blocks);
        int which = 0;
        for (int role = 0; role < 2; ++role) {
          const int q = role == 0 ? pairs[c].i : pairs[c].j;
          if (first_block_[q] < 0) first_block_[q] = block;
          if (first_block_[q] != block) {
            which |= 1 << role;
            ++late_start_[q + 1];
          }
        }
        if (which) slot_late_[slot_offset_[k] + c] = 4 * (++slots) + which;
      }
    }
  }
  for (const LawSlot& s : laws_)
    for (const WallPair& w : s.wall_contacts.pairs) ++late_start_[w.i + 1];
  for (int i = 0; i < n; ++i) late_start_[i + 1] += late_start_[i];
  late_entry_.resize(late_start_[n]);
  std::vector<int> next(late_start_.begin(), late_start_.end() - 1);  // at rebuilds only
  // The slots, then the walls, each in contact order: so are each particle's entries.
  if (gather) {
    for (size_t k = 0; k < laws_.size(); ++k) {
      const std::vector<Pair>& pairs = laws_[k].contacts.pairs;
      for (size_t c = 0; c < pairs.size(); ++c) {
        const int late = slot_late_[slot_offset_[k] + c];
        const int slot = (late >> 2) - 1;
        if (late & 1) late_entry_[next[pairs[c].i]++] = 2 * slot;
        if (late & 2) late_entry_[next[pairs[c].j]++] = 2 * slot + 1;
      }
    }
  }
  for (size_t k = 0; k < laws_.size(); ++k) {
    const std::vector<WallPair>& pairs = laws_[k].wall_contacts.pairs;
    for (size_t c = 0; c < pairs.size(); ++c) late_entry_[next[pairs[c].i]++] = ~(wall_offset_[k] + static_cast<int>(c));
  }
  slot_f_.resize(slots);
  slot_t_.resize(2 * static_cast<size_t>(slots));
  // The lists change only where this index goes stale: their blocks too.
  plan_contact_jobs(blocks_of(n, kParticleBlock));
  index_gather_ = gather;
  index_contacts_ = contacts;
  index_walls_ = wall_contacts;
  gather_stale_ = false;
}

// The contact pass's blocks follow the particle blocks: block (k, b) holds
// law k's contacts whose first particle (i) lies in particle block b, and
// law k's wall contacts of those particles. So the thread that integrates a
// particle block also computes, in the next pass, the contacts that start
// from it, and the particles' data stays in that core's cache. (With blocks
// of a fixed number of contacts, a settling bed whose few contacts made one
// block had that block computed by the first thread while the second
// integrated half the particles: their data went between the cores twice a
// step, and the integration on 2 threads took as long as on one.) Blocks are
// numbered law by law, then by particle block: in contact order.
template <int D>
int Simulation<D>::contact_block(int law, int i, int particle_blocks) {
  return law * particle_blocks + i / kParticleBlock;
}

template <int D>
void Simulation<D>::plan_contact_jobs(int particle_blocks) {
  jobs_.clear();
  // In contact order: the one-thread scatter runs them in this order. With
  // one law (the usual case) the pool's shares of the jobs are then the
  // shares of the particle passes.
  for (size_t k = 0; k < laws_.size(); ++k) {
    for (int b = 0; b < particle_blocks; ++b) {
      const int first = b * kParticleBlock, last = first + kParticleBlock;
      const std::vector<Pair>& pairs = laws_[k].contacts.pairs;
      const std::vector<WallPair>& walls = laws_[k].wall_contacts.pairs;
      const ContactJob job{static_cast<int>(k),
                           contact_block(static_cast<int>(k), first, particle_blocks),
                           static_cast<int>(first_row(pairs, first)),
                           static_cast<int>(first_row(pairs, last)),
                           static_cast<int>(first_row(walls, first)),
                           static_cast<int>(first_row(walls, last))};
      if (job.begin < job.end || job.wall_begin < job.wall_end) jobs_.push_back(job);
    }
  }
}

template <int D>
void Simulation<D>::contact_forces(LawTally& tally, bool instant) {
  int contacts = 0, wall_contacts = 0;
  slot_offset_.resize(laws_.size());
  wall_offset_.resize(laws_.size());
  for (size_t k = 0; k < laws_.size(); ++k) {
    slot_offset_[k] = contacts;
    contacts += laws_[k].contacts.size();
    wall_offset_[k] = wall_contacts;
    wall_contacts += laws_[k].wall_contacts.size();
  }
  const int particle_blocks = blocks_of(p_.size(), kParticleBlock);
  // A specimen of one particle block runs every pass inline (see
  // particle_pass), and its contacts make one block: the plain scatter,
  // which gives the same bits.
  const bool gather = pool_ != nullptr && particle_blocks > 1;
  if (gather_stale_ || gather != index_gather_ || static_cast<int>(late_start_.size()) != p_.size() + 1 ||
      index_contacts_ != contacts || index_walls_ != wall_contacts)
    build_force_index(gather, contacts, wall_contacts);
  for_each_block(pool_.get(), particle_blocks, [&](int blk) {
    const int begin = blk * kParticleBlock, end = std::min(p_.size(), begin + kParticleBlock);
    std::fill(p_.f.begin() + begin, p_.f.begin() + end, Vec::Zero());
    std::fill(p_.t.begin() + begin, p_.t.begin() + end, T::ang_zero());
  });
  block_tally_.assign(laws_.size() * particle_blocks, LawTally{});
  wall_out_.resize(wall_contacts);
  // The wall contacts only read the state; their results are added after
  // the particle contacts' (build_force_index).
  const ForceSink<D> sink{p_.f.data(), p_.t.data()};
  auto run_job = [&](int job) {
    const ContactJob& c = jobs_[job];
    LawSlot& s = laws_[c.law];
    if (c.begin < c.end) {
      ContactSlots<D> out;
      if (gather) {
        out.late = slot_late_.data() + slot_offset_[c.law];
        out.f = slot_f_.data();
        out.t = slot_t_.data();
      }
      ContactBatch<D> b{&p_, s.contacts.pairs.data(), s.contacts.history.data(), c.begin, c.end, dt_, sink,
                        &block_tally_[c.tally], out, instant};
      s.law->compute(b);
    }
    if (c.wall_begin < c.wall_end) {
      WallBatch<D> b{&p_, walls_.data(), s.wall_contacts.pairs.data(), s.wall_contacts.history.data(),
                     c.wall_begin, c.wall_end, dt_, wall_out_.data() + wall_offset_[c.law], instant};
      s.law->compute_walls(b);
    }
  };
  if (gather) {
    for_each_block(pool_.get(), static_cast<int>(jobs_.size()), run_job);
  } else {  // the plain scatter, on one thread, in contact order
    for (int job = 0; job < static_cast<int>(jobs_.size()); ++job) run_job(job);
  }
  for (const LawTally& t : block_tally_) tally += t;
}

// The wall contacts' reactions, works and tallies, summed in contact order:
// the additions of one serial pass, whatever the threads. (Their forces on
// the particles are added by the integration, see build_force_index.)
template <int D>
void Simulation<D>::sum_wall_results(LawTally& tally, bool instant) {
  for (size_t k = 0; k < laws_.size(); ++k) {
    const ContactList<WallPair>& list = laws_[k].wall_contacts;
    const WallContactResult<D>* out = wall_out_.data() + wall_offset_[k];
    for (int c = 0; c < list.size(); ++c) {
      const WallContactResult<D>& o = out[c];
      if (!o.active) continue;
      const int w = list.pairs[c].wall;
      wall_force_[w] -= o.f;
      wall_work_[w] += o.f.dot(walls_[w].velocity) * dt_;
      tally.friction_work += o.friction_work;
      tally.damping_work += o.damping_work;
      if (instant) {
        tally.elastic_energy += o.elastic_energy;
        tally.force_sum += o.force_norm;
      }
      ++tally.active;
    }
  }
}

template <int D>
void Simulation<D>::compute_forces(LawTally& tally, bool instant) {
  for (PlaneWall<D>& w : walls_) w.force.setZero();
  wall_force_.assign(walls_.size(), Vec::Zero());
  wall_work_.assign(walls_.size(), 0.0);
  contact_forces(tally, instant);
  const int64_t pp_active = tally.active;
  sum_wall_results(tally, instant);
  stats_.contacts = pp_active;
  stats_.wall_contacts = tally.active - pp_active;
  for (size_t w = 0; w < walls_.size(); ++w) {
    walls_[w].force = wall_force_[w];
    walls_[w].work += wall_work_[w];
    energy_.wall_work += wall_work_[w];
  }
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
  const double dt = dt_;
  const GlobalDamping dmp = damping_;
  const Vec* slot_f = slot_f_.data();
  const Ang* slot_t = slot_t_.data();
  const WallContactResult<D>* wall_out = wall_out_.data();
  // Inlined into the block loop: as a call per particle (GCC's choice for a
  // body this long) the pass cost 0.32 of the contact pass in the 2D bench
  // profile, against 0.19 inlined.
  particle_pass([&](int i, BlockSums& sum) DEMLAB_ALWAYS_INLINE {
    if (int e = late_start_[i], end = late_start_[i + 1]; e < end) {
      // The contact pass's late additions, in order (see build_force_index).
      Vec f = p_.f[i];
      Ang t = p_.t[i];
      for (; e < end; ++e) {
        const int entry = late_entry_[e];
        if (entry >= 0) {
          // −1·F is exact, and a + (−b) is a − b: the scatter's own arithmetic.
          f += (1.0 - 2.0 * (entry & 1)) * slot_f[entry >> 1];
          t += slot_t[entry];
        } else if (const WallContactResult<D>& o = wall_out[~entry]; o.active) {
          f += o.f;
          t += o.t;
        }
      }
      p_.f[i] = f;
      p_.t[i] = t;
    }
    if (!p_.is_fixed(i)) {
      p_.f[i] += p_.m[i] * gravity_;
      if (instant) sum.resultant += p_.f[i].norm();
      ++sum.n_free;
    }
    Vec& v = p_.v[i];
    Ang& w = p_.w[i];
    if (p_.is_fixed(i)) {
      sum.clamp -= p_.f[i].dot(v) * dt;  // the constraint cancels the contact force
      if (instant) {
        sum.ke_t += 0.5 * p_.m[i] * v.squaredNorm();
        sum.ke_r += 0.5 * p_.inertia[i] * T::ang_norm2(w);
      }
    } else {
      // eq. 3, 5–8: central differences; velocities live at half steps.
      Vec fd = Vec::Zero();
      if (dmp.kind == GlobalDamping::kViscous) {
        fd = -dmp.alpha_t * p_.m[i] * v;
      } else if (dmp.kind == GlobalDamping::kLocal) {
        for (int c = 0; c < D; ++c) fd[c] = -dmp.alpha_t * std::abs(p_.f[i][c]) * sign(v[c]);
      }
      const Vec v_new = v + dt * p_.inv_m[i] * (p_.f[i] + fd);
      const Vec v_mid = 0.5 * (v + v_new);
      sum.damp -= fd.dot(v_mid) * dt;
      if (instant) sum.ke_t += 0.5 * p_.m[i] * v_mid.squaredNorm();
      sum.grav += p_.m[i] * gravity_.dot(v_new) * dt;
      v = v_new;
    }
    if (!(p_.flags[i] & kNoRotate)) {
      // eq. 4, 9–11 (2D: eq. 12; 3D: eq. 14–17).
      Ang td = T::ang_zero();
      if (dmp.kind == GlobalDamping::kViscous) {
        td = -dmp.alpha_r * p_.inertia[i] * w;
      } else if (dmp.kind == GlobalDamping::kLocal) {
        if constexpr (D == 2) {
          td = -dmp.alpha_r * std::abs(p_.t[i]) * sign(w);
        } else {
          for (int c = 0; c < 3; ++c) td[c] = -dmp.alpha_r * std::abs(p_.t[i][c]) * sign(w[c]);
        }
      }
      if (!p_.is_fixed(i)) {
        const Ang w_new = w + dt * p_.inv_inertia[i] * (p_.t[i] + td);
        const Ang w_mid = 0.5 * (w + w_new);
        sum.damp -= T::ang_dot(td, w_mid) * dt;
        if (instant) sum.ke_r += 0.5 * p_.inertia[i] * T::ang_norm2(w_mid);
        w = w_new;
      }
      T::advance(p_.q[i], w, dt);
    }
    p_.x[i] += dt * v;
    const double d2 = (p_.x[i] - x_at_build_[i]).squaredNorm();
    if (d2 > sum.max_d2) sum.max_d2 = d2;
    // Divergence: everything this step computed for the particle. A force or
    // torque goes non-finite first and reaches the velocities in this same
    // update; a torque reaches the positions only through the contacts of the
    // next step, so checking positions alone would be a step late.
    // Also a displacement whose square overflows (|Δx| > 1e154 m since the
    // last contact search): a diverging bonded pair can saturate there, the
    // contact law's arithmetic keeping every value finite but meaningless.
    if (!std::isfinite(d2) ||
        (!std::isfinite(component_sum(p_.f[i]) + component_sum(p_.t[i]) + component_sum(v) + component_sum(w) +
                        component_sum(p_.q[i]) + component_sum(p_.x[i])) &&
         !non_finite_state(i).empty())) {
      if (sum.bad < 0) sum.bad = i;
      ++sum.n_bad;
    }
  });
  // Members are fixed: the pass added gravity to none of their forces.
  for (ClampGroup<D>& g : groups_) {
    g.force.setZero();
    for (int i : g.members) g.force += p_.f[i];
  }
  double ke_t = 0.0, ke_r = 0.0, damp = 0.0, grav = 0.0, clamp = 0.0, max_d2 = 0.0, resultant = 0.0;
  int first_bad = -1, n_bad = 0, n_free = 0;
  for (const BlockSums& sum : block_sums_) {
    resultant += sum.resultant;
    n_free += sum.n_free;
    if (first_bad < 0) first_bad = sum.bad;
    n_bad += sum.n_bad;
    ke_t += sum.ke_t;
    ke_r += sum.ke_r;
    damp += sum.damp;
    grav += sum.grav;
    clamp += sum.clamp;
    max_d2 = std::max(max_d2, sum.max_d2);
  }
  // Stop within the step: every particle has been updated, so the state left
  // behind shows every non-finite value of the step, not half a step.
  if (first_bad >= 0)
    simulation_error("step ", steps_, ": particle ", p_.id[first_bad], " (index ", first_bad, ") ",
                     non_finite_state(first_bad).empty()
                         ? std::string("has moved more than 1e154 m since the last contact search")
                         : "has a non-finite " + non_finite_state(first_bad),
                     n_bad > 1 ? cat(" (", n_bad, " particles in this step)") : std::string(),
                     "; the run diverged (time step ", dt, " s against a critical ", critical_time_step_unchecked(),
                     " s; check the stiffnesses and Δt)");
  for (size_t w = 0; w < walls_.size(); ++w) walls_[w].point += dt * walls_[w].velocity;
  max_disp2_ = max_d2;
  if (instant) {
    set_unbalanced_ratio(n_free > 0 ? resultant / n_free : 0.0);
    energy_.kinetic_translation = ke_t;
    energy_.kinetic_rotation = ke_r;
    energy_.elastic = tally.elastic_energy;
  }
  energy_.damping_global += damp;
  energy_.damping_contact += tally.damping_work;
  energy_.friction += tally.friction_work;
  energy_.bond_breakage += tally.broken_bond_energy;
  energy_.gravity_work += grav;
  energy_.clamp_work += clamp;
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
    if (thermal_ && steps_ % thermal_->settings().every == 0) thermal_->update(thermal_view());
    integrate(tally, instant);
    ++steps_;
    time_ += dt_;
    if (thermal_ && !thermal_->worn_out().empty()) remove_worn_out();
  }
}

template <int D>
int64_t Simulation<D>::create_bonds(double gap_tol) {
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
  for (LawSlot& s : laws_) {
    ContactBatch<D> b{&p_, s.contacts.pairs.data(), s.contacts.history.data(), 0, s.contacts.size(), dt_, sink, &tally};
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
  ThermalView<D> v{&p_, walls_.data(), static_cast<int>(walls_.size()), wall_active_.data(), {},
                   thermal_->settings().every * dt_, steps_, D == 2 ? thickness_ : 1.0};
  v.laws.reserve(laws_.size());
  for (const LawSlot& s : laws_) v.laws.push_back({s.law.get(), &s.contacts, &s.wall_contacts});
  return v;
}

template <int D>
void Simulation<D>::thermal_prepare() {
  if (!thermal_->needs_check(thermal_->settings().every * dt_)) return;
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
  const int n = p_.size();
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  if (indices.empty()) return;
  if (indices.front() < 0 || indices.back() >= n)
    input_error("remove_particles: index ", indices.front() < 0 ? indices.front() : indices.back(),
                " out of range [0, ", n, ")");
  // keep[i]: the new index of particle i, -1 if removed; increasing, so every
  // sorted (i, j) list stays sorted after remapping.
  std::vector<int> keep(n, 0);
  for (int i : indices) keep[i] = -1;
  for (int i = 0, next = 0; i < n; ++i)
    if (keep[i] >= 0) keep[i] = next++;
  p_.compact(keep);
  for (LawSlot& s : laws_) {
    s.contacts.remap(keep);
    s.wall_contacts.remap(keep);
  }
  for (ClampGroup<D>& g : groups_) {
    std::vector<int> members;
    for (int i : g.members)
      if (keep[i] >= 0) members.push_back(keep[i]);
    g.members.swap(members);
  }
  if (static_cast<int>(x_at_build_.size()) == n) {
    int o = 0;
    for (int i = 0; i < n; ++i)
      if (keep[i] >= 0) x_at_build_[o++] = x_at_build_[i];
    x_at_build_.resize(o);
  }
  if (thermal_) thermal_->compact(keep);
  gather_stale_ = true;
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
  rebuilds_since_sort_ = 0;
  const int n = p_.size();
  if (n < 2 || !sort_allowed()) return;
  grid_.cell_order(p_.x, p_.r, skin_, order_);
  rank_.resize(n);
  for (int k = 0; k < n; ++k) rank_[order_[k]] = k;
  p_.permute(order_);
  for (LawSlot& s : laws_) {
    const ContactLaw<D>* law = s.law.get();
    s.contacts.reorder(rank_, [law](double* h) { law->turn(h); });
    s.wall_contacts.reorder(rank_, [](double*) {});
  }
  for (ClampGroup<D>& g : groups_)
    for (int& i : g.members) i = rank_[i];
  gather_stale_ = true;
  auto permute = [&](auto& a) {
    if (static_cast<int>(a.size()) != n) return;
    std::remove_reference_t<decltype(a)> out(n);
    for (int k = 0; k < n; ++k) out[k] = a[order_[k]];
    a.swap(out);
  };
  permute(x_at_build_);
  if (thermal_) {
    permute(thermal_->temperature);
    permute(thermal_->wear);
    permute(thermal_->tool);
  }
}

template <int D>
void Simulation<D>::set_sort_interval(int rebuilds) {
  if (rebuilds < 0) input_error("sort interval = ", rebuilds, " rebuilds, expected >= 0 (0: never re-order)");
  sort_interval_ = rebuilds;
  rebuilds_since_sort_ = -1;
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
