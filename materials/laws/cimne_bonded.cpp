#include "materials/laws/cimne_bonded.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "engine/core/error.hpp"

namespace demlab {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr ParamBounds kPositive{0.0, kInf, true, false};
constexpr ParamBounds kNonNegative{0.0, kInf, false, false};
constexpr double kKeep = std::numeric_limits<double>::quiet_NaN();  // ParamSpec::soft: not softened in compaction
constexpr const char* kStiffnessUnit = "N/m^2 per unit thickness (2D), N/m (3D)";
constexpr const char* kStrengthUnit = "N/m per unit thickness (2D), N (3D)";

}  // namespace

const LawSchema& cimne_bonded_schema() {
  using K = ParamKind;
  using R = ParamRole;
  static const LawSchema schema{
      "cimne_bonded",
      "linear bonded springs with brittle bonds, Coulomb friction and a normal dashpot (monograph 3.6)",
      true,
      true,
      {
          {"knc", kStiffnessUnit, "normal stiffness in compression K_nc", K::stiffness, R::normal_stiffness, 0, 1,
           kRequired, kPositive, 1.0},
          {"knt", kStiffnessUnit, "normal stiffness in tension K_nt (bonded)", K::stiffness, R::tension_stiffness, 0, 1,
           kRequired, kPositive, 1.0},
          // K_T = 0 is a pure normal-spring network: a valid model, if a soft one.
          {"kt", kStiffnessUnit, "tangential stiffness K_T", K::stiffness, R::shear_stiffness, 0, 1, kRequired,
           kNonNegative, 0.3},
          {"rn", kStrengthUnit, "bond strength in tension R_n", K::strength, R::tensile_strength, 1, 2, kRequired,
           kNonNegative},
          {"rt", kStrengthUnit, "bond strength in shear R_T", K::strength, R::shear_strength, 1, 2, kRequired,
           kNonNegative},
          {"mu", "-", "Coulomb friction coefficient of unbonded contacts", K::ratio, R::friction, 0, 0, kRequired,
           kNonNegative},
          {"xi", "-", "contact damping, fraction of critical (eq. 38-40)", K::ratio, R::contact_damping, 0, 0, 0.0,
           ParamBounds{0.0, 0.999, false, false}},
          {"gap", "m", "bonding gap tolerance: pairs closer than this are bonded", K::length, R::bonding_gap, 1, 1, 0.0,
           kNonNegative},
          {"release", "-",
           "what the stored overlap of a pair bonded while overlapping does when its bond breaks: 0, the unbonded "
           "contact takes it at once (K_nc x overlap, the monograph's law); 1, the contact keeps the bonding "
           "reference and follows the pair apart, so the overlap is never released as a push",
           K::ratio, R::none, 0, 0, 0.0, ParamBounds{0.0, 1.0, false, false}},
          {"range", "-",
           "interaction range: pairs with d <= range (r_i + r_j) are bonded too, stress-free at their distance "
           "then; 1: touching neighbours and the bonding gap only",
           K::ratio, R::bonding_range, 0, 0, 1.0, ParamBounds{1.0, 3.0, false, false}},
          // The moment-carrying bond (docs/contact-laws.md): off at 0, and the law is then the plain one.
          // Switched on for calibration at kr = 1, mr = 10: the pair with which granite and concrete
          // met all four targets in 2D (bench/RESULTS.md); σc/σt is then steered by R_T/R_n.
          {"kr", "-",
           "moment-carrying bond: bending stiffness K_nt I/A and twisting stiffness K_T J/A (3D) of a bond section of "
           "radius min(r_i, r_j), times kr; 0: no moments",
           K::ratio, R::moment_stiffness, 0, 0, 0.0, kNonNegative, kKeep, 1.0},
          {"mr", "-",
           "moment strength: a bond breaks in tension when F_n + |M_b| A r_c/(mr I) > R_n and in shear when "
           "|F_T| + |M_t| A r_c/(mr J) > R_T (3D); 1: the beam section's",
           K::ratio, R::moment_strength, 0, 0, 1.0, kPositive, kKeep, 10.0},
          // The Mohr-Coulomb bond (docs/contact-laws.md): off at 0, and the law is then the plain one.
          {"mub", "-",
           "friction of the bond's shear strength: a bond breaks in shear when |F_T| > R_T + mub F_c, F_c the "
           "compressive normal force on it (PFC's parallel-bond friction angle, tan phi_b); 0: R_T alone",
           K::ratio, R::none, 0, 0, 0.0, kNonNegative, kKeep},
      },
      {
          {"kt_knc", "K_T/K_nc, which mostly sets nu", "kt", "knc", 0, "kt"},
          {"knc_knt", "K_nc/K_nt, the tension-compression asymmetry", "knc", "knt", 0, "knt"},
          {"knc_r_rn", "K_nc R/R_n, which sets the strengths sigma R/R_n", "knc", "rn", 1, "rn"},
          {"rt_rn", "R_T/R_n, which sets sigma_c/sigma_t", "rt", "rn", 0, "rt"},
      }};
  return schema;
}

template <int D>
CimneBonded<D>::CimneBonded(const LawParams& params, double thickness) : params_(params) {
  const LawSchema& schema = cimne_bonded_schema();
  const LawParams in = checked_params(schema, params);
  const auto get = [&](const char* key) { return param(schema, in, key); };
  knc_ = get("knc") * thickness;
  knt_ = get("knt") * thickness;
  kt_ = get("kt") * thickness;
  rn_ = get("rn") * thickness;
  rt_ = get("rt") * thickness;
  mu_ = get("mu");
  xi_ = get("xi");
  gap_ = get("gap");
  range_ = get("range");
  const double release = get("release");
  if (release != 0.0 && release != 1.0)
    input_error("contact law 'cimne_bonded': parameter 'release' = ", release, ", expected 0 or 1");
  release_ = release == 1.0;
  kr_ = get("kr");
  mr_ = get("mr");
  mub_ = get("mub");
  moment_ = kr_ > 0.0;
  stride_ = moment_ ? kHist + kMomentSize : kHist;
  hide_ = rn_ / knc_;
  half_inv_knc_ = 0.5 / knc_;
  half_inv_knt_ = 0.5 / knt_;
  // No tangential spring stores no energy (and 0 · ∞ would be NaN).
  half_inv_kt_ = kt_ > 0.0 ? 0.5 / kt_ : 0.0;
  lanes_ = !release_ && bonded_lanes_enabled();
}

namespace {

template <int D>
using VecT = typename Dim<D>::Vec;

// |d|² above (r_i + r_j)² by this factor: apart for certain (see compute).
constexpr double kSurelyApart = 1.0 + 1e-12;

// The scalar loop's test and the lane loop's, one expression: false for a
// NaN distance, which then takes the touching branch in both.
inline bool surely_apart(double d2, double reach) { return d2 > reach * reach * kSurelyApart; }

// eq. 54–57: rotate the stored friction spring into the current tangent
// plane, add the trial increment, and return-map onto the Coulomb limit.
// Returns the energy dissipated by slip, the work put in less the change of
// the spring's energy: F_T · v_T Δt + (|F_old|² − |F_T|²)/(2 K_T). Sliding
// steadily that is the Coulomb work F_T · v_T Δt; a spring far above the
// limit (a bond just broken in shear under compression) adds all it sheds.
template <int D>
inline double friction_update(VecT<D>& ft, const VecT<D>& n, const VecT<D>& vt, double kt, double dt,
                              double limit) {
  const double old2 = ft.squaredNorm();
  ft -= ft.dot(n) * n;
  const double now2 = ft.squaredNorm();
  if (now2 > 0.0 && now2 != old2) ft *= std::sqrt(old2 / now2);  // keep |F_T| through rigid rotation
  ft += kt * dt * vt;                                             // eq. 54 (force on i)
  const double trial2 = ft.squaredNorm();
  if (trial2 <= limit * limit) return 0.0;                        // eq. 55–56: stick (no root needed)
  const double trial = std::sqrt(trial2);
  ft *= limit / trial;                                            // eq. 57 (μ|F_n|, see DESIGN.md)
  return ft.dot(vt) * dt + 0.5 * (old2 - limit * limit) / kt;
}

// A moment-carrying bond's section (see the header): bending and twisting
// stiffness and the factors A r_c / I, A r_c / J turning a moment into the
// equivalent force on the section's edge.
struct BondSection {
  double kb, ktw;           // [N m/rad]
  double bend_to_force;     // A r_c / I [1/m]
  double twist_to_force;    // A r_c / J [1/m] (3D)
};

template <int D>
inline BondSection bond_section(double r_c, double kr, double knt, double kt) {
  const double r2 = r_c * r_c;
  if constexpr (D == 2) return {kr * knt * r2 / 3.0, 0.0, 3.0 / r_c, 0.0};
  else return {kr * knt * r2 / 4.0, kr * kt * r2 / 2.0, 4.0 / r_c, 2.0 / r_c};
}

// The moment on i after this step's relative rotation (ω_j − ω_i) Δt; the
// stored spring is split along the current normal first, so that bending
// and twisting stay apart as the pair turns. Returns |M_b| and |M_t|.
inline double advance_moment(double& m, double wi, double wj, double dt, const BondSection& s, double& twist) {
  m += s.kb * (wj - wi) * dt;
  twist = 0.0;
  return std::abs(m);
}

inline double advance_moment(Eigen::Vector3d& m, const Eigen::Vector3d& wi, const Eigen::Vector3d& wj, double dt,
                             const BondSection& s, double& twist, const Eigen::Vector3d& n) {
  const Eigen::Vector3d dtheta = (wj - wi) * dt;
  const double t_now = m.dot(n) + s.ktw * dtheta.dot(n);
  const Eigen::Vector3d bend = (m - m.dot(n) * n) + s.kb * (dtheta - dtheta.dot(n) * n);
  m = bend + t_now * n;
  twist = std::abs(t_now);
  return bend.norm();
}

template <int D>
inline typename Dim<D>::Ang load_moment(const double* h) {
  if constexpr (D == 2) return h[0];
  else return Eigen::Vector3d(h[0], h[1], h[2]);
}

template <int D>
inline void store_moment(double* h, const typename Dim<D>::Ang& m) {
  if constexpr (D == 2) h[0] = m;
  else for (int c = 0; c < 3; ++c) h[c] = m[c];
}

// ½ M_b²/k_b + ½ M_t²/k_t
inline double moment_energy(double bend, double twist, const BondSection& s) {
  return 0.5 * bend * bend / s.kb + (s.ktw > 0.0 ? 0.5 * twist * twist / s.ktw : 0.0);
}

// A Verlet candidate not touching (a third of a dense packing's list): the
// friction spring forgets the lost contact. A spring already zero (most
// candidates stay apart step after step) is not written again: its history
// line stays clean, with no write-back to memory.
template <int D, bool Release>
inline void forget_contact(ContactBatch<D>& b, int k, double* h) {
  using Law = CimneBonded<D>;
  for (int c = 0; c < D; ++c)
    if (h[Law::kFt + c] != 0.0) h[Law::kFt + c] = 0.0;
  if constexpr (Release)
    if (h[Law::kReference] != 0.0) h[Law::kReference] = 0.0;  // apart: the reference has come back to touching
  b.emit_none(k);
}

// Four contacts' outcome from the lanes into the tally and the particles,
// contact by contact in order, as the scalar loop adds them.
template <int D, bool Moment>
inline void add_lanes(ContactBatch<D>& b, const int* ks, const LaneOutcome& out, bool bonds, LawTally& tally) {
  using Vec = typename Dim<D>::Vec;
  using Ang = typename Dim<D>::Ang;
  for (int l = 0; l < 4; ++l) {
    if (bonds) ++tally.bonds_intact;
    else tally.friction_work += out.friction_work[l];
    tally.damping_work += out.damping_work[l];
    if (b.instant) {
      tally.elastic_energy += out.elastic_energy[l];
      tally.force_sum += out.force_norm[l];
    }
    ++tally.active;
    if (Moment && bonds && b.instant) tally.elastic_energy += out.moment_energy[l];
    const auto vec = [l](const double (&a)[3][4]) {
      if constexpr (D == 2) return Vec(a[0][l], a[1][l]);
      else return Vec(a[0][l], a[1][l], a[2][l]);
    };
    const auto ang = [&](const double (&a)[3][4]) {
      if constexpr (D == 2) return Ang(a[0][l]);
      else return vec(a);
    };
    const Pair pr = b.pairs[ks[l]];
    b.emit(ks[l], pr.i, pr.j, vec(out.f), ang(out.ti), ang(out.tj));
  }
}

// A batch four contacts at a time where the lanes take them
// (cimne_bonded_lanes.hpp): each contact joins the queue of its kind (bonds,
// or unbonded contacts within reach), and a queue of four goes through the
// lanes. A candidate apart is forgotten at once (forget_contact): it adds
// nothing to the particles. The queue holds one kind and is emptied through
// the scalar loop, in order, before a contact of the other kind, and when the
// lanes decline four, so every particle receives its forces in contact
// order, as from the scalar loop.
//
// Until the first bond, the contacts go in chunks, each sorted into the
// candidates apart and those within reach without a branch per contact:
// which of the two a candidate is cannot be predicted (a third of a dense
// packing's are apart), and the branch cost the loop much of the lanes'
// gain. A batch with bonds (a bonded specimen) goes contact by contact from
// its first chunk that holds one.
template <int D, bool Moment, class One>
inline void lane_loop(ContactBatch<D>& b, const LaneConstants& c, LawTally& tally, const One& one) {
  using Law = CimneBonded<D>;
  constexpr int stride = Moment ? Law::kHist + Law::kMomentSize : Law::kHist;
  constexpr int kChunk = 64;
  const ParticleStore<D>& p = *b.p;
  int queue[4];
  int queued = 0;
  bool queued_bonds = false;
  const auto flush = [&] {
    for (int q = 0; q < queued; ++q) one(queue[q]);
    queued = 0;
  };
  const auto enqueue = [&](int k, bool bonded) __attribute__((always_inline)) {
    if (queued > 0 && queued_bonds != bonded) flush();
    queued_bonds = bonded;
    queue[queued++] = k;
    if (queued < 4) return;
    LaneOutcome out;
    const bool taken = bonded ? bonded_lanes<D, Moment>(p, b.pairs, b.history, queue, c, out)
                              : touching_lanes<D>(p, b.pairs, b.history, stride, queue, c, out);
    if (!taken) {
      flush();
      return;
    }
    add_lanes<D, Moment>(b, queue, out, bonded, tally);
    queued = 0;
  };
  const auto within_reach = [&](int k) __attribute__((always_inline)) {
    const int i = b.pairs[k].i, j = b.pairs[k].j;
    const double reach = p.r[i] + p.r[j];
    return !surely_apart((p.x[j] - p.x[i]).squaredNorm(), reach);
  };
  int begin = b.begin;
  for (; begin < b.end; begin += kChunk) {
    const int end = std::min(b.end, begin + kChunk);
    bool bonds = false;
    for (int k = begin; k < end; ++k) bonds |= b.history[static_cast<size_t>(k) * stride + Law::kBeta] != 0.0;
    if (bonds) break;  // a bonded specimen: contact by contact from here on
    int near[kChunk], far[kChunk];
    int n_near = 0, n_far = 0;
    for (int k = begin; k < end; ++k) {
      const bool reach = within_reach(k);
      near[n_near] = k;
      far[n_far] = k;
      n_near += reach;
      n_far += !reach;
    }
    for (int q = 0; q < n_far; ++q) forget_contact<D, false>(b, far[q], b.history + static_cast<size_t>(far[q]) * stride);
    for (int q = 0; q < n_near; ++q) enqueue(near[q], false);
  }
  for (int k = begin; k < b.end; ++k) {
    const bool bonded = b.history[static_cast<size_t>(k) * stride + Law::kBeta] != 0.0;
    if (bonded || within_reach(k)) enqueue(k, bonded);
    else forget_contact<D, false>(b, k, b.history + static_cast<size_t>(k) * stride);
  }
  flush();
}

}  // namespace

// The plain law and the one with moment-carrying bonds are two instances of
// one loop: the plain one keeps its constant history stride and has no
// moment code at all, so kr = 0 costs nothing.
template <int D>
void CimneBonded<D>::compute(ContactBatch<D>& b) const {
  if (moment_) release_ ? compute_batch<true, true>(b) : compute_batch<true, false>(b);
  else release_ ? compute_batch<false, true>(b) : compute_batch<false, false>(b);
}

template <int D>
template <bool Moment, bool Release>
void CimneBonded<D>::compute_batch(ContactBatch<D>& b) const {
  constexpr int stride = Moment ? kHist + kMomentSize : kHist;
  using T = Dim<D>;
  using Vec = typename T::Vec;
  const ParticleStore<D>& p = *b.p;
  // Summed in a local so the sums stay in registers: through b.tally every
  // addition would wait on a store, the compiler unable to rule out that the
  // history writes alias it. The engine hands each block a zeroed tally, so
  // adding the local at the end gives the same bits.
  LawTally tally;
  const double dt = b.dt;
  const bool instant = b.instant;
  // One contact through the scalar loop: the reference the lanes reproduce.
  const auto one = [&](int k) __attribute__((always_inline)) {
    const int i = b.pairs[k].i, j = b.pairs[k].j;
    double* h = b.history + static_cast<size_t>(k) * stride;
    const auto apart = [&] { forget_contact<D, Release>(b, k, h); };
    const Vec d = p.x[j] - p.x[i];
    const double d2 = d.squaredNorm();
    const double reach = p.r[i] + p.r[j];
    const bool bonded = h[kBeta] != 0.0;
    // Most of those are told apart on |d|², before the root, so that the
    // branch resolves early (1.07x on the bench packing). The margin dwarfs
    // the round-off of both tests: this takes only pairs that the exact test
    // below finds apart too, and the results keep their bits.
    if (!bonded && surely_apart(d2, reach)) {
      apart();
      return;
    }
    const double dist = std::sqrt(d2);          // d.norm(), bit for bit
    const double gap = dist - p.r[i] - p.r[j];  // eq. 43
    if (!bonded && gap > 0.0) {
      apart();
      return;
    }
    const Vec n = d / dist;
    Vec arm_i, arm_j;
    double fn;    // elastic normal force, positive in tension [N]
    double kn;    // stiffness in force now, for damping and energy
    double half_inv_kn;  // 1 / (2 kn)
    Vec ft;       // tangential force on i
    double central = 0.0;  // part of fn acting through the centres (rolled bond, see below) [N]
    bool now_bonded = bonded;
    bool just_broken = false;
    // moment-carrying bonds only: the moment on i, its bending and twisting magnitudes
    typename T::Ang mom = T::ang_zero();
    double bend = 0.0, twist = 0.0;
    BondSection section{};
    if (bonded) {
      // eq. 44–47: displacement between the two bonded material points.
      arm_i = T::rotate(p.q[i], Eigen::Map<const Vec>(h + kRc1));
      arm_j = T::rotate(p.q[j], Eigen::Map<const Vec>(h + kRc2));
      const Vec ur = d + arm_j - arm_i;
      // Two discs rolling on each other carry the material points apart with
      // no tangential displacement (ur·n = approach + r_i(1 − cos α_i) +
      // r_j(1 − cos α_j)), so ur·n alone lets the centres interpenetrate
      // unresisted while the pair rolls and approaches, and the unbonded
      // contact meets the whole overlap when the bond breaks. The approach of
      // the centres since bonding (gap0 = 2(|r_c1| − r_i): the points start
      // midway across it) may therefore exceed the compression the bond
      // reads by at most R_n/K_nc, the overlap whose release is no worse than
      // a bond failing at R_n. Below that (rotations under ~√(R_n/(K_nc r)))
      // the law is eq. 44–47 unchanged. The extra compression acts along
      // the line of centres (no torque), so angular momentum stays exact.
      const double approach = gap - 2.0 * (Eigen::Map<const Vec>(h + kRc1).norm() - p.r[i]);
      const double urn_points = ur.dot(n);
      const double capped = approach + hide_;
      const double urn = capped < 0.0 && capped < urn_points ? capped : urn_points;
      kn = urn > 0.0 ? knt_ : knc_;
      half_inv_kn = urn > 0.0 ? half_inv_knt_ : half_inv_knc_;
      fn = kn * urn;
      central = fn - (urn_points > 0.0 ? knt_ : knc_) * urn_points;
      ft = kt_ * (ur - urn_points * n);
      // Compression across the bond adds to its shear strength (mub = 0: R_T, the same bits).
      const double rt = rt_ + mub_ * std::max(0.0, -fn);
      bool fail_n, fail_t;
      if constexpr (Moment) {
        section = bond_section<D>(std::min(p.r[i], p.r[j]), kr_, knt_, kt_);
        typename T::Ang m = load_moment<D>(h + kMoment);
        if constexpr (D == 2) bend = advance_moment(m, p.w[i], p.w[j], dt, section, twist);
        else bend = advance_moment(m, p.w[i], p.w[j], dt, section, twist, n);
        store_moment<D>(h + kMoment, m);
        mom = m;
        fail_n = fn + bend * section.bend_to_force / mr_ > rn_;
        fail_t = !fail_n && (twist > 0.0 ? ft.norm() + twist * section.twist_to_force / mr_ > rt
                                         : ft.squaredNorm() > rt * rt);
      } else {
        fail_n = fn > rn_;
        fail_t = !fail_n && ft.squaredNorm() > rt * rt;
      }
      if (fail_n || fail_t) {
        // Fig. 10: the bond breaks for good; its stored energy is released,
        // but for what the unbonded contact keeps (taken off below).
        tally.broken_bond_energy += fn * fn * half_inv_kn + ft.squaredNorm() * half_inv_kt_;
        just_broken = true;
        if constexpr (Moment) {
          tally.broken_bond_energy += moment_energy(bend, twist, section);
          store_moment<D>(h + kMoment, T::ang_zero());
          mom = T::ang_zero();
        }
        ++(fail_n ? tally.broke_tension : tally.broke_shear);
        if (b.breaks) b.breaks->push_back({k, fail_n ? BreakMode::tension : BreakMode::shear});
        if constexpr (Release)  // the gap at bonding, gap0 = 2(|r_c1| − r_i), as the overlap the contact starts from
          h[kReference] = std::min(0.0, 2.0 * (Eigen::Map<const Vec>(h + kRc1).norm() - p.r[i]));
        h[kBeta] = 0.0;
        now_bonded = false;
        for (int c = 0; c < D; ++c) h[kFt + c] = fail_t ? ft[c] : 0.0;
        if (gap > 0.0) {
          b.emit_none(k);
          return;
        }
      } else {
        ++tally.bonds_intact;
      }
    }
    if (!now_bonded) {
      const double half = 0.5 * gap;
      arm_i = (p.r[i] + half) * n;
      arm_j = -(p.r[j] + half) * n;
      kn = knc_;
      half_inv_kn = half_inv_knc_;
      if constexpr (Release) {
        // Overlap counted from the bonding reference; as the pair separates
        // the reference follows it, back to touching (the plain law) at gap 0.
        double ref = h[kReference];
        if (gap > ref) {
          ref = std::min(gap, 0.0);
          h[kReference] = ref;
        }
        fn = knc_ * (gap - ref);
      } else {
        fn = knc_ * gap;  // eq. 41–42: compression only
      }
      central = 0.0;
      if (just_broken)  // the contact's overlap and the friction spring kept from a shear break
        tally.broken_bond_energy -= fn * fn * half_inv_knc_ + Eigen::Map<const Vec>(h + kFt).squaredNorm() * half_inv_kt_;
    }
    const Vec vr = (p.v[j] + T::cross(p.w[j], arm_j)) - (p.v[i] + T::cross(p.w[i], arm_i));  // eq. 50
    const double vrn = vr.dot(n);
    if (!now_bonded) {
      Vec spring = Eigen::Map<const Vec>(h + kFt);
      tally.friction_work += friction_update<D>(spring, n, vr - vrn * n, kt_, dt, mu_ * std::abs(fn));
      for (int c = 0; c < D; ++c) h[kFt + c] = spring[c];
      ft = spring;
    }
    const double m_eff = p.m[i] * p.m[j] / (p.m[i] + p.m[j]);
    const double c_damp = xi_ * 2.0 * std::sqrt(m_eff * kn);  // eq. 38–40
    const double fnd = c_damp * vrn;
    const Vec f = (fn + fnd) * n + ft;
    tally.damping_work += fnd * vrn * dt;
    if (instant) {
      tally.elastic_energy += fn * fn * half_inv_kn + ft.squaredNorm() * half_inv_kt_;
      tally.force_sum += std::sqrt(fn * fn + ft.squaredNorm());
    }
    ++tally.active;
    const Vec f_off = f - central * n;  // the central part has no arm
    if (Moment && now_bonded) {
      if (instant) tally.elastic_energy += moment_energy(bend, twist, section);
      b.emit(k, i, j, f, T::cross(arm_i, f_off) + mom, -T::cross(arm_j, f_off) - mom);
    } else {
      b.emit(k, i, j, f, T::cross(arm_i, f_off), -T::cross(arm_j, f_off));
    }
  };
  if constexpr (!Release) {
    if (lanes_) {
      lane_loop<D, Moment>(b, lane_constants(dt), tally, one);
      *b.tally += tally;
      return;
    }
  }
  for (int k = b.begin; k < b.end; ++k) one(k);
  *b.tally += tally;
}

template <int D>
void CimneBonded<D>::compute_walls(WallBatch<D>& b) const {
  using T = Dim<D>;
  using Vec = typename T::Vec;
  const ParticleStore<D>& p = *b.p;
  for (int k = b.begin; k < b.end; ++k) {
    const int i = b.pairs[k].i;
    const PlaneWall<D>& wall = b.walls[b.pairs[k].wall];
    double* h = b.history + static_cast<size_t>(k) * D;
    WallContactResult<D>& out = b.out[k];
    const double gap = (p.x[i] - wall.point).dot(wall.normal) - p.r[i];
    if (gap > 0.0) {
      for (int c = 0; c < D; ++c) h[c] = 0.0;
      out.active = false;
      continue;
    }
    const Vec n = -wall.normal;  // from the particle to the wall
    const Vec arm_i = (p.r[i] + 0.5 * gap) * n;
    const Vec vr = wall.velocity - (p.v[i] + T::cross(p.w[i], arm_i));
    const double vrn = vr.dot(n);
    const double fn = knc_ * gap;
    Vec spring = Eigen::Map<const Vec>(h);
    out.friction_work = friction_update<D>(spring, n, vr - vrn * n, kt_, b.dt, wall.friction_or(mu_) * std::abs(fn));
    for (int c = 0; c < D; ++c) h[c] = spring[c];
    const double c_damp = xi_ * 2.0 * std::sqrt(p.m[i] * knc_);  // the wall has infinite mass
    const double fnd = c_damp * vrn;
    out.f = (fn + fnd) * n + spring;
    out.t = T::cross(arm_i, out.f);
    out.damping_work = fnd * vrn * b.dt;
    if (b.instant) {
      out.elastic_energy = fn * fn * half_inv_knc_ + spring.squaredNorm() * half_inv_kt_;
      out.force_norm = std::sqrt(fn * fn + spring.squaredNorm());
    }
    out.active = true;
  }
}

template <int D>
int64_t CimneBonded<D>::create_bonds(ContactBatch<D>& b, double gap_tol) const {
  using T = Dim<D>;
  using Vec = typename T::Vec;
  const double tol = gap_tol < 0.0 ? gap_ : gap_tol;
  const ParticleStore<D>& p = *b.p;
  int64_t made = 0;
  for (int k = b.begin; k < b.end; ++k) {
    if (b.bondable && !b.bondable[k]) continue;
    const int i = b.pairs[k].i, j = b.pairs[k].j;
    double* h = b.history + static_cast<size_t>(k) * stride_;
    const Vec d = p.x[j] - p.x[i];
    const double dist = d.norm();
    const double gap = dist - p.r[i] - p.r[j];
    const double reach = range_ > 1.0 ? std::max(tol, (range_ - 1.0) * (p.r[i] + p.r[j])) : tol;
    if (h[kBeta] != 0.0 || gap > reach) continue;
    // eq. 42: both contact points start at the same material point, midway
    // across the gap, so a new bond carries no force.
    const Vec n = d / dist;
    const Vec c = p.x[i] + (p.r[i] + 0.5 * gap) * n;
    const Vec rc1 = T::rotate_inverse(p.q[i], c - p.x[i]);
    const Vec rc2 = T::rotate_inverse(p.q[j], c - p.x[j]);
    h[kBeta] = 1.0;
    for (int a = 0; a < D; ++a) {
      h[kRc1 + a] = rc1[a];
      h[kRc2 + a] = rc2[a];
      h[kFt + a] = 0.0;
    }
    if (moment_) store_moment<D>(h + kMoment, T::ang_zero());
    ++made;
  }
  return made;
}

template <int D>
int64_t CimneBonded<D>::count_bonds(const double* history, int n) const {
  int64_t count = 0;
  for (int k = 0; k < n; ++k) count += history[static_cast<size_t>(k) * stride_ + kBeta] != 0.0;
  return count;
}

// i ↔ j: the two bonded points exchange owners and the friction spring,
// the force on i, changes sign.
template <int D>
void CimneBonded<D>::turn(double* h) const {
  // An unbonded contact's reference overlap (release = 1) is the pair's, not one particle's.
  const bool keep_reference = release_ && h[kBeta] == 0.0;
  for (int a = 0; a < D; ++a) {
    if (!keep_reference) std::swap(h[kRc1 + a], h[kRc2 + a]);
    h[kFt + a] = -h[kFt + a];
  }
  if (moment_)
    for (int a = 0; a < kMomentSize; ++a) h[kMoment + a] = -h[kMoment + a];  // the moment on the new i
}

template <int D>
StiffnessEstimate CimneBonded<D>::stiffness(double, double) const {
  // A bond's bending spring acts on the rotation as a tangential one of
  // stiffness k_b / r_c² would: it enters the rotational frequency the same way.
  const double bending = moment_ ? kr_ * knt_ / (D == 2 ? 3.0 : 4.0) : 0.0;
  return {std::max(knc_, knt_), std::max(kt_, bending), xi_};
}

// The slip test after the return mapping: a sliding contact's spring sits on
// the Coulomb limit (eq. 57) up to round-off, a sticking one inside it.
namespace {
inline bool on_coulomb_limit(double ft_norm, double limit) { return limit > 0.0 && ft_norm >= limit * (1.0 - 1e-9); }
}  // namespace

template <int D>
void CimneBonded<D>::sample(const SampleBatch<D>& b) const {
  using T = Dim<D>;
  using Vec = typename T::Vec;
  const ParticleStore<D>& p = *b.p;
  for (int k = 0; k < b.n; ++k) {
    const int i = b.pairs[k].i, j = b.pairs[k].j;
    const double* h = b.history + static_cast<size_t>(k) * stride_;
    ContactSample& out = b.out[k];
    const Vec d = p.x[j] - p.x[i];
    const double dist = d.norm();
    const double gap = dist - p.r[i] - p.r[j];
    out = ContactSample{false, dist, 0.0, 0.0, 0.0};
    if (h[kBeta] != 0.0) {  // eq. 44–47: an intact bond carries force and does not slip
      const Vec n = d / dist;
      const Vec ur = d + T::rotate(p.q[j], Eigen::Map<const Vec>(h + kRc2)) -
                     T::rotate(p.q[i], Eigen::Map<const Vec>(h + kRc1));
      const double capped = gap - 2.0 * (Eigen::Map<const Vec>(h + kRc1).norm() - p.r[i]) + hide_;
      const double urn = capped < 0.0 && capped < ur.dot(n) ? capped : ur.dot(n);  // as in compute()
      out.touching = true;
      out.fn = -(urn > 0.0 ? knt_ : knc_) * urn;
      continue;
    }
    if (gap > 0.0) continue;
    const Vec n = d / dist;
    const Vec arm_i = (p.r[i] + 0.5 * gap) * n, arm_j = -(p.r[j] + 0.5 * gap) * n;
    const Vec vr = (p.v[j] + T::cross(p.w[j], arm_j)) - (p.v[i] + T::cross(p.w[i], arm_i));  // eq. 50
    const Vec vt = vr - vr.dot(n) * n;
    const Eigen::Map<const Vec> ft(h + kFt);
    out.touching = true;
    out.fn = -knc_ * (release_ ? gap - h[kReference] : gap);  // as in compute()
    if (on_coulomb_limit(ft.norm(), mu_ * out.fn)) {
      out.slip_power = std::abs(ft.dot(vt));
      out.slip_speed = vt.norm();
    }
  }
}

template <int D>
void CimneBonded<D>::sample_walls(const WallSampleBatch<D>& b) const {
  using T = Dim<D>;
  using Vec = typename T::Vec;
  const ParticleStore<D>& p = *b.p;
  for (int k = 0; k < b.n; ++k) {
    const int i = b.pairs[k].i;
    const PlaneWall<D>& wall = b.walls[b.pairs[k].wall];
    const double* h = b.history + static_cast<size_t>(k) * D;
    ContactSample& out = b.out[k];
    const double dist = (p.x[i] - wall.point).dot(wall.normal);
    const double gap = dist - p.r[i];
    out = ContactSample{false, dist, 0.0, 0.0, 0.0};
    if (gap > 0.0) continue;
    const Vec n = -wall.normal;
    const Vec arm_i = (p.r[i] + 0.5 * gap) * n;
    const Vec vr = wall.velocity - (p.v[i] + T::cross(p.w[i], arm_i));
    const Vec vt = vr - vr.dot(n) * n;
    const Eigen::Map<const Vec> ft(h);
    out.touching = true;
    out.fn = -knc_ * gap;
    if (on_coulomb_limit(ft.norm(), wall.friction_or(mu_) * out.fn)) {
      out.slip_power = std::abs(ft.dot(vt));
      out.slip_speed = vt.norm();
    }
  }
}

template class CimneBonded<2>;
template class CimneBonded<3>;

}  // namespace demlab
