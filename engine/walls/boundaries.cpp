#include "engine/walls/boundaries.hpp"

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/core/archive.hpp"
#include "engine/laws/contact_law.hpp"
#include "engine/schedule/blocks.hpp"

namespace demlab {

template <int D>
int Boundaries<D>::add_wall(const Vec& point, const Vec& normal, const Vec& velocity, const std::string& name) {
  const double len = normal.norm();
  if (!point.allFinite() || !velocity.allFinite() || !(len > 0.0) || !std::isfinite(len))
    input_error("wall '", name, "': point, normal and velocity must be finite and the normal non-zero");
  PlaneWall<D> w;
  w.point = point;
  w.normal = normal / len;
  w.velocity = velocity;
  w.name = name.empty() ? cat("wall", walls_.size()) : name;
  walls_.push_back(w);
  active_.push_back(1);
  return static_cast<int>(walls_.size()) - 1;
}

template <int D>
void Boundaries<D>::set_wall_active(int wall, bool active) {
  if (wall < 0 || wall >= wall_count()) input_error("wall index ", wall, " out of range");
  active_[wall] = active;
  walls_[wall].force.setZero();
}

template <int D>
void Boundaries<D>::set_wall_velocity(int wall, const Vec& v) {
  if (wall < 0 || wall >= wall_count()) input_error("wall index ", wall, " out of range");
  if (!v.allFinite()) input_error("wall '", walls_[wall].name, "': non-finite velocity");
  walls_[wall].velocity = v;
}

template <int D>
void Boundaries<D>::set_wall_friction(int wall, double mu) {
  if (wall < 0 || wall >= wall_count()) input_error("wall index ", wall, " out of range");
  if (!std::isfinite(mu)) input_error("wall '", walls_[wall].name, "': non-finite friction");
  walls_[wall].friction = mu < 0.0 ? -1.0 : mu;
}

template <int D>
void Boundaries<D>::set_wall_load(int wall, double load) {
  if (wall < 0 || wall >= wall_count()) input_error("wall index ", wall, " out of range");
  if (!std::isfinite(load)) input_error("wall '", walls_[wall].name, "': non-finite load");
  if (walls_[wall].held_load < 0.0) walls_[wall].held_reached = 0.0;  // a wall taking a load starts from none
  walls_[wall].held_load = load < 0.0 ? -1.0 : load;
  holding_ = false;
  for (const PlaneWall<D>& w : walls_) holding_ = holding_ || w.held_load >= 0.0;
}

// The velocity components a group imposes, set on one member.
template <int D>
void impose_velocity(typename Dim<D>::Vec& v, const typename Dim<D>::Vec& imposed_v, unsigned axes) {
  for (int c = 0; c < D; ++c)
    if (axes & (1u << c)) v[c] = imposed_v[c];
}

template <int D>
int Boundaries<D>::add_group(ParticleStore<D>& p, const std::string& name, const std::vector<int>& members,
                             const Vec& velocity, unsigned imposed) {
  if (!velocity.allFinite()) input_error("group '", name, "': non-finite velocity");
  if (imposed == 0 || imposed > ClampGroup<D>::kAllAxes)
    input_error("group '", name, "': imposed axes ", imposed, ", expected a non-empty subset of the ", D, " axes");
  const int g = static_cast<int>(groups_.size());
  for (int i : members) {
    if (i < 0 || i >= p.size()) input_error("group '", name, "': particle index ", i, " out of range");
    if (p.group[i] >= 0) input_error("group '", name, "': particle ", i, " already in group '", groups_[p.group[i]].name, "'");
  }
  const bool rigid = imposed == ClampGroup<D>::kAllAxes;
  for (int i : members) {
    p.group[i] = g;
    if (rigid) {
      p.flags[i] |= kFixed | kNoRotate;
      p.v[i] = velocity;
      p.w[i] = Dim<D>::ang_zero();
    } else {
      p.flags[i] |= imposed_axis_flags(imposed);
      impose_velocity<D>(p.v[i], velocity, imposed);
    }
  }
  groups_.push_back(ClampGroup<D>{name, members, velocity, Vec::Zero(), imposed});
  return g;
}

template <int D>
void Boundaries<D>::set_group_velocity(ParticleStore<D>& p, int group, const Vec& v) {
  if (group < 0 || group >= static_cast<int>(groups_.size())) input_error("group index ", group, " out of range");
  if (!v.allFinite()) input_error("group '", groups_[group].name, "': non-finite velocity");
  ClampGroup<D>& g = groups_[group];
  g.velocity = v;
  if (g.rigid()) {
    for (int i : g.members) p.v[i] = v;
  } else {
    for (int i : g.members) impose_velocity<D>(p.v[i], v, g.imposed);
  }
}

template <int D>
void Boundaries<D>::set_applied_forces(const ParticleStore<D>& p, const std::vector<int>& members,
                                       const std::vector<Vec>& forces) {
  if (members.size() != forces.size())
    input_error("applied forces: ", members.size(), " particles and ", forces.size(), " forces");
  std::vector<uint8_t> seen(p.size(), 0);
  for (size_t k = 0; k < members.size(); ++k) {
    const int i = members[k];
    if (i < 0 || i >= p.size()) input_error("applied forces: particle index ", i, " out of range");
    if (seen[i]++) input_error("applied forces: particle ", i, " given twice");
    if (p.is_fixed(i)) input_error("applied forces: particle ", i, " is clamped (its velocity is imposed)");
    if (!forces[k].allFinite()) input_error("applied forces: non-finite force on particle ", i);
  }
  applied_ids_ = members;
  applied_f_.resize(D * forces.size());
  for (size_t k = 0; k < forces.size(); ++k)
    for (int c = 0; c < D; ++c) applied_f_[D * k + c] = forces[k][c];
}

template <int D>
void Boundaries<D>::add_applied_forces(ParticleStore<D>& p) const {
  for (size_t k = 0; k < applied_ids_.size(); ++k) p.f[applied_ids_[k]] += Eigen::Map<const Vec>(&applied_f_[D * k]);
}

template <int D>
double Boundaries<D>::applied_power(const ParticleStore<D>& p) const {
  double power = 0.0;
  for (size_t k = 0; k < applied_ids_.size(); ++k)
    power += Eigen::Map<const Vec>(&applied_f_[D * k]).dot(p.v[applied_ids_[k]]);
  return power;
}

template <int D>
const std::vector<std::vector<WallPair>>& Boundaries<D>::find_pairs(const ParticleStore<D>& p, double skin,
                                                                     ThreadPool* pool) {
  const int nw = wall_count();
  if (std::none_of(active_.begin(), active_.end(), [](uint8_t a) { return a != 0; })) {
    block_pairs_.clear();
    return block_pairs_;
  }
  const int blocks = blocks_of(p.size());
  block_pairs_.resize(blocks);
  for_each_block(pool, blocks, [&](int blk) {
    std::vector<WallPair>& out = block_pairs_[blk];
    out.clear();
    const int end = std::min(p.size(), (blk + 1) * kParticleBlock);
    for (int i = blk * kParticleBlock; i < end; ++i) {
      for (int w = 0; w < nw; ++w) {
        if (!active_[w]) continue;
        const double gap = (p.x[i] - walls_[w].point).dot(walls_[w].normal) - p.r[i];
        if (gap < skin) out.push_back(WallPair{i, w});
      }
    }
  });
  return block_pairs_;
}

template <int D>
void Boundaries<D>::begin_step() {
  for (PlaneWall<D>& w : walls_) w.force.setZero();
  force_sum_.assign(walls_.size(), Vec::Zero());
  work_sum_.assign(walls_.size(), 0.0);
}

template <int D>
void Boundaries<D>::end_forces(double& total) {
  for (size_t w = 0; w < walls_.size(); ++w) {
    walls_[w].force = force_sum_[w];
    walls_[w].work += work_sum_[w];
    total += work_sum_[w];
  }
}

template <int D>
void Boundaries<D>::sum_group_forces(const ParticleStore<D>& p) {
  for (ClampGroup<D>& g : groups_) {
    g.force.setZero();
    for (int i : g.members) g.force += p.f[i];
  }
}

template <int D>
void Boundaries<D>::move(double dt) {
  for (PlaneWall<D>& w : walls_) w.point += dt * w.velocity;
}

template <int D>
void Boundaries<D>::remap(const std::vector<int>& keep) {
  for (ClampGroup<D>& g : groups_) {
    std::vector<int> members;
    for (int i : g.members)
      if (keep[i] >= 0) members.push_back(keep[i]);
    g.members.swap(members);
  }
  std::vector<int> ids;
  std::vector<double> f;
  for (size_t k = 0; k < applied_ids_.size(); ++k) {
    if (keep[applied_ids_[k]] < 0) continue;
    ids.push_back(keep[applied_ids_[k]]);
    f.insert(f.end(), applied_f_.begin() + D * k, applied_f_.begin() + D * (k + 1));
  }
  applied_ids_.swap(ids);
  applied_f_.swap(f);
}

template <int D>
void Boundaries<D>::rerank(const std::vector<int>& rank) {
  for (ClampGroup<D>& g : groups_)
    for (int& i : g.members) i = rank[i];
  for (int& i : applied_ids_) i = rank[i];
}

template <int D>
void Boundaries<D>::serialize(Archive& ar) {
  {
    Archive::Name n(ar, "walls");
    const uint64_t nw = ar.count(walls_.size(), 4 * D * sizeof(double) + 4 * sizeof(double) + 2 * sizeof(uint64_t));
    if (ar.loading()) walls_.assign(nw, PlaneWall<D>{});
    for (uint64_t k = 0; k < nw; ++k) {
      Archive::Name item(ar, "wall", static_cast<int>(k));
      PlaneWall<D>& w = walls_[k];
      fixed(ar, "point", w.point), fixed(ar, "normal", w.normal), fixed(ar, "velocity", w.velocity);
      fixed(ar, "force", w.force);
      ar.value("work", w.work);
      ar.value("friction", w.friction);
      ar.value("held_load", w.held_load), ar.value("held_reached", w.held_reached);
      ar.string("name", w.name);
    }
  }
  holding_ = false;
  for (const PlaneWall<D>& w : walls_) holding_ = holding_ || w.held_load >= 0.0;
  ar.array("wall_active", active_);
  if (ar.loading() && active_.size() != walls_.size()) ar.fail("wall tables of different sizes");
  Archive::Name n(ar, "groups");
  const uint64_t ng = ar.count(groups_.size(), 2 * sizeof(uint64_t) + 2 * D * sizeof(double) + sizeof(int32_t));
  if (ar.loading()) groups_.assign(ng, ClampGroup<D>{});
  for (uint64_t k = 0; k < ng; ++k) {
    Archive::Name item(ar, "group", static_cast<int>(k));
    ClampGroup<D>& g = groups_[k];
    ar.string("name", g.name);
    ar.array("members", g.members);
    fixed(ar, "velocity", g.velocity), fixed(ar, "force", g.force);
    ar.value_as<int32_t>("imposed", g.imposed);
    if (ar.loading() && (g.imposed == 0 || g.imposed > ClampGroup<D>::kAllAxes)) ar.fail("damaged clamp group axes");
  }
  ar.array("applied_members", applied_ids_);
  ar.array("applied_forces", applied_f_);
  if (ar.loading() && applied_f_.size() != D * applied_ids_.size()) ar.fail("applied force tables of different sizes");
}

template <int D>
void Boundaries<D>::check_indices(Archive& ar, int particles) const {
  for (const ClampGroup<D>& g : groups_)
    for (int i : g.members)
      if (i < 0 || i >= particles) ar.fail("clamp group member out of range");
  for (int i : applied_ids_)
    if (i < 0 || i >= particles) ar.fail("applied force member out of range");
}

template class Boundaries<2>;
template class Boundaries<3>;

}  // namespace demlab
