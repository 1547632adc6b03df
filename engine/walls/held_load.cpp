#include "engine/walls/held_load.hpp"

#include <algorithm>
#include <cmath>

namespace demlab {
namespace {

// One contact (or candidate) of a held wall.
struct HeldContact {
  int law, c;    // law slot and index in its wall contact list
  double gap;    // to the wall at the step's position (< 0: overlap) [m]
  double k;      // normal stiffness [N/m]
  double f0;     // its normal push at that position (0 for a candidate) [N]
  bool active;
};

// The wall's normal load with the wall moved by δ towards the particles.
double load_at(const std::vector<HeldContact>& cs, double delta) {
  double n = 0.0;
  for (const HeldContact& h : cs) {
    if (delta - h.gap <= 0.0) continue;
    n += h.active ? h.f0 + h.k * delta : h.k * (delta - h.gap);
  }
  return n;
}

// The root of load_at(δ) = target in [lo, hi], where load_at rises: bisection
// down to one linear piece, then the line through its ends.
double solve_travel(const std::vector<HeldContact>& cs, double target, double lo, double hi) {
  double n_lo = load_at(cs, lo), n_hi = load_at(cs, hi);
  for (int it = 0; it < 200 && hi - lo > 1e-14 * (std::abs(lo) + std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    // one linear piece when no breakpoint lies strictly inside
    bool kink = false;
    for (const HeldContact& h : cs) kink = kink || (h.gap > lo && h.gap < hi);
    if (!kink) break;
    const double n_mid = load_at(cs, mid);
    (n_mid < target ? lo : hi) = mid;
    (n_mid < target ? n_lo : n_hi) = n_mid;
  }
  if (!(n_hi > n_lo)) return lo;
  return std::clamp(lo + (target - n_lo) * (hi - lo) / (n_hi - n_lo), lo, hi);
}

}  // namespace

template <int D>
int hold_wall_loads(const std::vector<LawSlot<D>>& laws, ForceSchedule<D>& schedule, const ParticleStore<D>& p,
                    std::vector<PlaneWall<D>>& walls, const std::vector<uint8_t>& active, double max_travel,
                    double* wall_work, bool instant) {
  using T = Dim<D>;
  using Vec = typename T::Vec;
  int out_of_reach = 0;
  std::vector<HeldContact> cs;
  for (size_t w = 0; w < walls.size(); ++w) {
    PlaneWall<D>& wall = walls[w];
    if (!(wall.held_load >= 0.0) || !active[w]) continue;
    cs.clear();
    for (size_t l = 0; l < laws.size(); ++l) {
      const ContactList<WallPair>& list = laws[l].wall_contacts;
      const WallContactResult<D>* res = schedule.wall_results(static_cast<int>(l));
      const double k = laws[l].law->wall_normal_stiffness();
      for (int c = 0; c < list.size(); ++c) {
        if (list.pairs[c].wall != static_cast<int>(w)) continue;
        const int i = list.pairs[c].i;
        const double gap = (p.x[i] - wall.point).dot(wall.normal) - p.r[i];
        const bool on = res[c].active;
        cs.push_back({static_cast<int>(l), c, gap, k, on ? res[c].f.dot(wall.normal) : 0.0, on});
      }
    }
    if (cs.empty()) continue;  // nothing within reach: its velocity brings it in
    const double lo = -max_travel, hi = max_travel;
    double delta;
    if (load_at(cs, hi) <= wall.held_load) {
      delta = hi, ++out_of_reach;
    } else if (load_at(cs, lo) >= wall.held_load) {
      delta = load_at(cs, 0.0) == wall.held_load ? 0.0 : lo;
      out_of_reach += delta != 0.0;
    } else {
      delta = solve_travel(cs, wall.held_load, lo, hi);
    }
    wall.point += delta * wall.normal;
    const double reached = load_at(cs, delta), last = wall.held_reached;
    // The trapezoid between the last step's load and this one's: the
    // energy ledger's second order for a load that follows the particles
    // or changes with time (a constant-force actuator does N δ).
    wall_work[w] += 0.5 * (last + reached) * delta;
    wall.held_reached = reached;
    for (const HeldContact& h : cs) {
      WallContactResult<D>& r = schedule.wall_results(h.law)[h.c];
      const double before = std::max(0.0, -h.gap), after = std::max(0.0, delta - h.gap);
      const double energy = 0.5 * h.k * (after * after - before * before);
      if (!h.active && after <= 0.0) continue;
      if (!h.active) r = {Vec::Zero(), T::ang_zero(), 0.0, 0.0, 0.0, 0.0, true};
      if (after > 0.0) {
        r.f += (h.active ? h.k * delta : h.k * after) * wall.normal;
      } else {
        r.f.setZero();  // it opened: the friction and dashpot forces go with the normal one
        r.t = T::ang_zero();
      }
      if (instant) {
        const Vec tangential = r.f - r.f.dot(wall.normal) * wall.normal;
        r.elastic_energy = after > 0.0 ? r.elastic_energy + energy : 0.0;
        r.force_norm = std::sqrt(h.k * after * h.k * after + tangential.squaredNorm());
      }
    }
  }
  return out_of_reach;
}

template int hold_wall_loads<2>(const std::vector<LawSlot<2>>&, ForceSchedule<2>&, const ParticleStore<2>&,
                                std::vector<PlaneWall<2>>&, const std::vector<uint8_t>&, double, double*, bool);
template int hold_wall_loads<3>(const std::vector<LawSlot<3>>&, ForceSchedule<3>&, const ParticleStore<3>&,
                                std::vector<PlaneWall<3>>&, const std::vector<uint8_t>&, double, double*, bool);

}  // namespace demlab
