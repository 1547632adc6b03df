#pragma once
// Measurements a lab protocol takes on a Simulation: porosity of a region,
// coordination number, the deepest overlap, particle extents and centroids,
// and the list of particle pairs (with their gaps) for the gap checks of
// §4.4. They read only the public state of Simulation<D> and its contact
// lists (valid after a step or rebuild_contacts()), so they cost nothing
// unless called.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/sim/simulation.hpp"

namespace demlab {

// A pair is "bonded" when its law's persistent history slot is set (an intact bond).
template <int D>
bool pair_bonded(const Simulation<D>& sim, int law, int k) {
  const ContactList<Pair>& c = sim.contacts(law);
  return c.persistent >= 0 && c.history[static_cast<size_t>(k) * c.stride + c.persistent] != 0.0;
}

// 1 − (volume of the particles whose centre lies in [lo, hi]) / (volume of the box).
// In 2D both are areas (the disc thickness cancels).
template <int D>
double porosity(const Simulation<D>& sim, const typename Dim<D>::Vec& lo, const typename Dim<D>::Vec& hi) {
  const auto& p = sim.particles();
  double solid = 0.0;
  for (int i = 0; i < p.size(); ++i) {
    if ((p.x[i].array() < lo.array()).any() || (p.x[i].array() > hi.array()).any()) continue;
    solid += Dim<D>::volume(p.r[i]);
  }
  const double box = (hi - lo).prod();
  return box > 0.0 ? 1.0 - solid / box : std::numeric_limits<double>::quiet_NaN();
}

struct Coordination {
  double mean = 0.0;        // contacts per particle, all particles
  double mechanical = 0.0;  // contacts per particle, rattlers (fewer than 2 contacts) excluded
  int rattlers = 0;
  int64_t contacts = 0;     // particle–particle contacts: touching (gap <= 0) or bonded
};

template <int D>
Coordination coordination(const Simulation<D>& sim) {
  const auto& p = sim.particles();
  std::vector<int> z(p.size(), 0);
  Coordination out;
  for (int law = 0; law < sim.law_count(); ++law) {
    const ContactList<Pair>& c = sim.contacts(law);
    for (int k = 0; k < c.size(); ++k) {
      const int i = c.pairs[k].i, j = c.pairs[k].j;
      const double gap = (p.x[j] - p.x[i]).norm() - p.r[i] - p.r[j];
      if (gap <= 0.0 || pair_bonded(sim, law, k)) {
        ++z[i];
        ++z[j];
        ++out.contacts;
      }
    }
  }
  int64_t sum = 0, sum_mech = 0;
  int n_mech = 0;
  for (int zi : z) {
    sum += zi;
    if (zi >= 2) {
      sum_mech += zi;
      ++n_mech;
    } else {
      ++out.rattlers;
    }
  }
  out.mean = p.size() > 0 ? static_cast<double>(sum) / p.size() : 0.0;
  out.mechanical = n_mech > 0 ? static_cast<double>(sum_mech) / n_mech : 0.0;
  return out;
}

struct Overlap {
  double depth = 0.0;  // deepest overlap r_i + r_j − d [m], 0 if none
  double ratio = 0.0;  // depth / (r_i + r_j) of the same pair
  int i = -1, j = -1;
};

template <int D>
Overlap max_overlap(const Simulation<D>& sim) {
  const auto& p = sim.particles();
  Overlap out;
  for (int law = 0; law < sim.law_count(); ++law) {
    const ContactList<Pair>& c = sim.contacts(law);
    for (int k = 0; k < c.size(); ++k) {
      const int i = c.pairs[k].i, j = c.pairs[k].j;
      const double depth = p.r[i] + p.r[j] - (p.x[j] - p.x[i]).norm();
      if (depth > out.depth) out = Overlap{depth, depth / (p.r[i] + p.r[j]), i, j};
    }
  }
  return out;
}

struct PairGap {
  int i, j;
  double gap;    // d − r_i − r_j [m], negative: overlap
  double sum_r;  // r_i + r_j [m]
  bool bonded;
};

// Pairs of the contact lists with their current gap; only those with gap <=
// max_gap, and only bonded ones when bonded_only.
template <int D>
std::vector<PairGap> pair_gaps(const Simulation<D>& sim, bool bonded_only, double max_gap) {
  const auto& p = sim.particles();
  std::vector<PairGap> out;
  for (int law = 0; law < sim.law_count(); ++law) {
    const ContactList<Pair>& c = sim.contacts(law);
    for (int k = 0; k < c.size(); ++k) {
      const int i = c.pairs[k].i, j = c.pairs[k].j;
      const bool bonded = pair_bonded(sim, law, k);
      if (bonded_only && !bonded) continue;
      const double gap = (p.x[j] - p.x[i]).norm() - p.r[i] - p.r[j];
      if (gap > max_gap) continue;
      out.push_back(PairGap{i, j, gap, p.r[i] + p.r[j], bonded});
    }
  }
  return out;
}

// Calls fn(i) for each particle touching wall w now (gap <= 0), over all laws.
template <int D, class Fn>
void for_each_touching(Simulation<D>& sim, int w, Fn fn) {  // walls() has no const overload
  const auto& p = sim.particles();
  const PlaneWall<D>& wall = sim.walls()[w];
  for (int law = 0; law < sim.law_count(); ++law) {
    const ContactList<WallPair>& c = sim.wall_contacts(law);
    for (int k = 0; k < c.size(); ++k) {
      if (c.pairs[k].wall != w) continue;
      const int i = c.pairs[k].i;
      if ((p.x[i] - wall.point).dot(wall.normal) - p.r[i] <= 0.0) fn(i);
    }
  }
}

// Particles touching wall w now.
template <int D>
int wall_contact_count(Simulation<D>& sim, int w) {
  int n = 0;
  for_each_touching(sim, w, [&](int) { ++n; });
  return n;
}

// Mean velocity along the wall's normal (away from the wall: positive) of the
// particles touching wall w now; 0 when none does. A wall moving at this
// speed keeps its contacts' overlaps as they are: the feed-forward of a
// servo that must follow particles pushed out by breaking bonds.
template <int D>
double wall_contact_speed(Simulation<D>& sim, int w) {
  const auto& p = sim.particles();
  const auto& normal = sim.walls()[w].normal;
  int n = 0;
  double sum = 0.0;
  for_each_touching(sim, w, [&](int i) { sum += p.v[i].dot(normal), ++n; });
  return n ? sum / n : 0.0;
}

// Extent of the given particles (all when members is empty), radii included.
template <int D>
void bounds(const Simulation<D>& sim, const std::vector<int>& members, typename Dim<D>::Vec& lo,
            typename Dim<D>::Vec& hi) {
  const auto& p = sim.particles();
  using Vec = typename Dim<D>::Vec;
  lo = Vec::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  auto add = [&](int i) {
    lo = lo.cwiseMin(p.x[i] - Vec::Constant(p.r[i]));
    hi = hi.cwiseMax(p.x[i] + Vec::Constant(p.r[i]));
  };
  if (members.empty()) {
    for (int i = 0; i < p.size(); ++i) add(i);
  } else {
    for (int i : members) add(i);
  }
}

template <int D>
typename Dim<D>::Vec mean_position(const Simulation<D>& sim, const std::vector<int>& members) {
  const auto& p = sim.particles();
  typename Dim<D>::Vec s = Dim<D>::Vec::Zero();
  for (int i : members) s += p.x[i];
  return members.empty() ? s : typename Dim<D>::Vec(s / static_cast<double>(members.size()));
}

}  // namespace demlab
