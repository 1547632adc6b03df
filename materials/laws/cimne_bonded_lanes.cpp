#include "materials/laws/cimne_bonded_lanes.hpp"

#include <atomic>

#include "materials/laws/cimne_bonded.hpp"

// The lanes write out Eigen's vectorised reductions ((a0 b0 + a1 b1) + a2 b2);
// Eigen without vectorisation (EIGEN_DONT_VECTORIZE) sums a 3-vector's dot in
// another order, and the scalar loop is then the only one.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && defined(EIGEN_VECTORIZE_SSE2)
#define DEMLAB_BONDED_LANES 1
#include <immintrin.h>
#else
#define DEMLAB_BONDED_LANES 0
#endif

namespace demlab {

namespace {

std::atomic<bool>& lanes_switch() {
  static std::atomic<bool> on{bonded_lanes_supported()};
  return on;
}

}  // namespace

bool bonded_lanes_supported() {
#if DEMLAB_BONDED_LANES
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
#else
  return false;
#endif
}

bool bonded_lanes_enabled() { return lanes_switch().load(std::memory_order_relaxed); }

void set_bonded_lanes_enabled(bool on) { lanes_switch().store(on && bonded_lanes_supported()); }

#if DEMLAB_BONDED_LANES

// Everything up to pop_options is compiled for AVX2 alone: with "fma" the
// compiler would fuse a*b + c, and the lanes would no longer give the scalar
// loop's bits.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
#define DEMLAB_LANES __attribute__((always_inline)) inline

namespace {

using V = __m256d;

// The lanes of a D-vector (and of an angular quantity: a scalar about z in
// 2D, a 3-vector in 3D).
template <int D>
struct L;
template <>
struct L<2> {
  V x, y;
};
template <>
struct L<3> {
  V x, y, z;
};
template <int D>
struct AngOf {
  using type = L<3>;
};
template <>
struct AngOf<2> {
  using type = V;
};
template <int D>
using LAng = typename AngOf<D>::type;

DEMLAB_LANES V add(V a, V b) { return _mm256_add_pd(a, b); }
DEMLAB_LANES V sub(V a, V b) { return _mm256_sub_pd(a, b); }
DEMLAB_LANES V mul(V a, V b) { return _mm256_mul_pd(a, b); }
DEMLAB_LANES V div(V a, V b) { return _mm256_div_pd(a, b); }
DEMLAB_LANES V splat(double a) { return _mm256_set1_pd(a); }
// mask ? a : b
DEMLAB_LANES V select(V mask, V a, V b) { return _mm256_blendv_pd(b, a, mask); }
DEMLAB_LANES V greater(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
DEMLAB_LANES V less(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
DEMLAB_LANES V negate(V a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }

// Component by component, as Eigen's expressions evaluate.
template <int D>
DEMLAB_LANES L<D> add(const L<D>& a, const L<D>& b) {
  if constexpr (D == 2) return {add(a.x, b.x), add(a.y, b.y)};
  else return {add(a.x, b.x), add(a.y, b.y), add(a.z, b.z)};
}
template <int D>
DEMLAB_LANES L<D> sub(const L<D>& a, const L<D>& b) {
  if constexpr (D == 2) return {sub(a.x, b.x), sub(a.y, b.y)};
  else return {sub(a.x, b.x), sub(a.y, b.y), sub(a.z, b.z)};
}
template <int D>
DEMLAB_LANES L<D> scale(V s, const L<D>& a) {
  if constexpr (D == 2) return {mul(s, a.x), mul(s, a.y)};
  else return {mul(s, a.x), mul(s, a.y), mul(s, a.z)};
}
template <int D>
DEMLAB_LANES L<D> quotient(const L<D>& a, V s) {
  if constexpr (D == 2) return {div(a.x, s), div(a.y, s)};
  else return {div(a.x, s), div(a.y, s), div(a.z, s)};
}
template <int D>
DEMLAB_LANES L<D> choose(V mask, const L<D>& a, const L<D>& b) {
  if constexpr (D == 2) return {select(mask, a.x, b.x), select(mask, a.y, b.y)};
  else return {select(mask, a.x, b.x), select(mask, a.y, b.y), select(mask, a.z, b.z)};
}
// Eigen's dot and squaredNorm: a0 b0 + a1 b1 (2D), (a0 b0 + a1 b1) + a2 b2 (3D).
template <int D>
DEMLAB_LANES V dot(const L<D>& a, const L<D>& b) {
  const V xy = add(mul(a.x, b.x), mul(a.y, b.y));
  if constexpr (D == 2) return xy;
  else return add(xy, mul(a.z, b.z));
}
// −t for a torque: a scalar about z (2D) or a 3-vector.
DEMLAB_LANES V opposite(V a) { return negate(a); }
DEMLAB_LANES L<3> opposite(const L<3>& a) { return {negate(a.x), negate(a.y), negate(a.z)}; }

// Dim<D>::cross. 3D: Eigen's (OrthoMethods.h) a1 b2 − a2 b1, a2 b0 − a0 b2,
// a0 b1 − a1 b0. 2D: ω × r = (−ω r_y, ω r_x) and r × f = r_x f_y − r_y f_x.
DEMLAB_LANES L<3> cross(const L<3>& a, const L<3>& b) {
  return {sub(mul(a.y, b.z), mul(a.z, b.y)), sub(mul(a.z, b.x), mul(a.x, b.z)), sub(mul(a.x, b.y), mul(a.y, b.x))};
}
DEMLAB_LANES L<2> cross(V w, const L<2>& r) { return {mul(negate(w), r.y), mul(w, r.x)}; }
DEMLAB_LANES V cross(const L<2>& r, const L<2>& f) { return sub(mul(r.x, f.y), mul(r.y, f.x)); }

// Rows r0..r3 of four doubles each into their four columns.
DEMLAB_LANES void transpose(V r0, V r1, V r2, V r3, V& c0, V& c1, V& c2, V& c3) {
  const V t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const V t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  c0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  c3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Pairs of doubles at a0..a3 as two columns.
DEMLAB_LANES void pairs_as_columns(const double* a0, const double* a1, const double* a2, const double* a3, V& c0, V& c1) {
  const V r02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(a0)), _mm_loadu_pd(a2), 1);
  const V r13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(a1)), _mm_loadu_pd(a3), 1);
  c0 = _mm256_unpacklo_pd(r02, r13);
  c1 = _mm256_unpackhi_pd(r02, r13);
}

// Four vectors a[idx[l]] as lanes; in 3D the masked load reads no double
// beyond each vector (the last particle's is the array's end).
DEMLAB_LANES L<2> gather(const Eigen::Vector2d* a, const int* idx) {
  L<2> out;
  pairs_as_columns(a[idx[0]].data(), a[idx[1]].data(), a[idx[2]].data(), a[idx[3]].data(), out.x, out.y);
  return out;
}
DEMLAB_LANES L<3> gather(const Eigen::Vector3d* a, const int* idx) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  L<3> out;
  V unused;
  transpose(_mm256_maskload_pd(a[idx[0]].data(), xyz), _mm256_maskload_pd(a[idx[1]].data(), xyz),
            _mm256_maskload_pd(a[idx[2]].data(), xyz), _mm256_maskload_pd(a[idx[3]].data(), xyz), out.x, out.y,
            out.z, unused);
  return out;
}
DEMLAB_LANES V gather(const double* a, const int* idx) { return _mm256_set_pd(a[idx[3]], a[idx[2]], a[idx[1]], a[idx[0]]); }

// Four orientations, and Dim<D>::rotate in lanes.
template <int D>
struct LRot;
template <>
struct LRot<2> {
  V c, s;
};
template <>
struct LRot<3> {
  L<3> vec;
  V w;
};

DEMLAB_LANES LRot<2> gather(const Dim<2>::Rot* q, const int* idx) {
  LRot<2> out;
  pairs_as_columns(&q[idx[0]].c, &q[idx[1]].c, &q[idx[2]].c, &q[idx[3]].c, out.c, out.s);
  return out;
}
DEMLAB_LANES LRot<3> gather(const Eigen::Quaterniond* q, const int* idx) {  // Eigen's storage: x, y, z, w
  LRot<3> out;
  transpose(_mm256_loadu_pd(q[idx[0]].coeffs().data()), _mm256_loadu_pd(q[idx[1]].coeffs().data()),
            _mm256_loadu_pd(q[idx[2]].coeffs().data()), _mm256_loadu_pd(q[idx[3]].coeffs().data()), out.vec.x,
            out.vec.y, out.vec.z, out.w);
  return out;
}

// (c v_x − s v_y, s v_x + c v_y)
DEMLAB_LANES L<2> rotate(const LRot<2>& q, const L<2>& v) {
  return {sub(mul(q.c, v.x), mul(q.s, v.y)), add(mul(q.s, v.x), mul(q.c, v.y))};
}
// Eigen's Quaternion::_transformVector: uv = q.vec × v; uv += uv; v + w uv + q.vec × uv.
DEMLAB_LANES L<3> rotate(const LRot<3>& q, const L<3>& v) {
  L<3> uv = cross(q.vec, v);
  uv = add<3>(uv, uv);
  return add<3>(add<3>(v, scale<3>(q.w, uv)), cross(q.vec, uv));
}

template <int D>
DEMLAB_LANES void store(double (&to)[3][4], const L<D>& v) {
  _mm256_store_pd(to[0], v.x);
  _mm256_store_pd(to[1], v.y);
  if constexpr (D == 3) _mm256_store_pd(to[2], v.z);
}
DEMLAB_LANES void store_ang(double (&to)[3][4], V a) { _mm256_store_pd(to[0], a); }
DEMLAB_LANES void store_ang(double (&to)[3][4], const L<3>& a) { store<3>(to, a); }

// The particles of four contacts: indices, positions, radii, angular
// velocities (read by the relative velocity and by the moment springs).
template <int D>
struct Ends {
  int i[4], j[4];
  L<D> xi, xj;
  V ri, rj;
  LAng<D> wi, wj;
};

template <int D>
DEMLAB_LANES Ends<D> ends(const ParticleStore<D>& p, const Pair* pairs, const int* ks) {
  Ends<D> e;
  for (int l = 0; l < 4; ++l) {
    e.i[l] = pairs[ks[l]].i;
    e.j[l] = pairs[ks[l]].j;
  }
  e.xi = gather(p.x.data(), e.i);
  e.xj = gather(p.x.data(), e.j);
  e.ri = gather(p.r.data(), e.i);
  e.rj = gather(p.r.data(), e.j);
  e.wi = gather(p.w.data(), e.i);
  e.wj = gather(p.w.data(), e.j);
  return e;
}

// Four history rows' doubles from..from+3 as four columns.
DEMLAB_LANES V history_row(const double* history, int stride, int k, int from) {
  return _mm256_loadu_pd(history + static_cast<size_t>(k) * stride + from);
}

DEMLAB_LANES void history_columns(const double* history, int stride, const int* ks, int from, V& c0, V& c1, V& c2,
                                  V& c3) {
  transpose(history_row(history, stride, ks[0], from), history_row(history, stride, ks[1], from),
            history_row(history, stride, ks[2], from), history_row(history, stride, ks[3], from), c0, c1, c2, c3);
}

// The bonded points r_c1, r_c2 (history doubles 1 .. 2D) of four contacts.
template <int D>
DEMLAB_LANES void bond_points(const double* history, int stride, const int* ks, L<D>& rc1, L<D>& rc2) {
  V skip;
  if constexpr (D == 2) {
    history_columns(history, stride, ks, 1, rc1.x, rc1.y, rc2.x, rc2.y);
  } else {
    history_columns(history, stride, ks, 1, rc1.x, rc1.y, rc1.z, skip);
    history_columns(history, stride, ks, 4, rc2.x, rc2.y, rc2.z, skip);
  }
}

// The friction spring F_T (history doubles 1 + 2D ..) of four contacts: the
// four doubles ending with it.
template <int D>
DEMLAB_LANES L<D> friction_spring(const double* history, int stride, const int* ks) {
  constexpr int end = CimneBonded<D>::kFt + D;
  L<D> ft;
  V skip0, skip1;
  if constexpr (D == 2) history_columns(history, stride, ks, end - 4, skip0, skip1, ft.x, ft.y);
  else history_columns(history, stride, ks, end - 4, skip0, ft.x, ft.y, ft.z);
  return ft;
}

template <int D>
DEMLAB_LANES L<D> relative_velocity(const ParticleStore<D>& p, const Ends<D>& e, const L<D>& arm_i,
                                    const L<D>& arm_j) {
  const L<D> vi = gather(p.v.data(), e.i), vj = gather(p.v.data(), e.j);
  return sub<D>(add<D>(vj, cross(e.wj, arm_j)), add<D>(vi, cross(e.wi, arm_i)));  // eq. 50
}

// The scalar loop's end for a contact of elastic normal force fn, spring ft,
// stiffness kn: the dashpot, the force, the tally terms and the torques
// (eq. 38–40).
template <int D>
DEMLAB_LANES void finish(const ParticleStore<D>& p, const Ends<D>& e, const LaneConstants& c, const L<D>& n,
                         const L<D>& arm_i, const L<D>& arm_j, V vrn, V kn, V half_inv_kn, V fn, V central,
                         const L<D>& ft, LaneOutcome& out) {
  const V mi = gather(p.m.data(), e.i), mj = gather(p.m.data(), e.j);
  const V m_eff = div(mul(mi, mj), add(mi, mj));
  const V c_damp = mul(mul(splat(c.xi), splat(2.0)), _mm256_sqrt_pd(mul(m_eff, kn)));
  const V fnd = mul(c_damp, vrn);
  const L<D> f = add<D>(scale<D>(add(fn, fnd), n), ft);
  _mm256_store_pd(out.damping_work, mul(mul(fnd, vrn), splat(c.dt)));
  const V fn2 = mul(fn, fn), ft2 = dot<D>(ft, ft);
  _mm256_store_pd(out.elastic_energy, add(mul(fn2, half_inv_kn), mul(ft2, splat(c.half_inv_kt))));
  _mm256_store_pd(out.force_norm, _mm256_sqrt_pd(add(fn2, ft2)));
  const L<D> f_off = sub<D>(f, scale<D>(central, n));
  store<D>(out.f, f);
  store_ang(out.ti, cross(arm_i, f_off));
  store_ang(out.tj, opposite(cross(arm_j, f_off)));
}

// A bond's moment on i (and −M on j) added to the torques finish stored:
// (r_i × F) + M and (−r_j × F) − M, as the scalar loop adds them.
template <int D>
DEMLAB_LANES void add_to_torques(LaneOutcome& out, const LAng<D>& m) {
  for (int a = 0; a < (D == 2 ? 1 : 3); ++a) {
    V ma;
    if constexpr (D == 2) ma = m;
    else ma = a == 0 ? m.x : a == 1 ? m.y : m.z;
    _mm256_store_pd(out.ti[a], add(_mm256_load_pd(out.ti[a]), ma));
    _mm256_store_pd(out.tj[a], sub(_mm256_load_pd(out.tj[a]), ma));
  }
}

// The moment-carrying bond (see cimne_bonded.hpp) of four contacts: its
// section and its spring after this step's relative rotation, as
// bond_section and advance_moment compute them.
template <int D>
struct LMoment {
  LAng<D> m;          // the moment on i after this step
  V bend, twist;      // |M_b|, |M_t|
  V kb, ktw;          // the section's bending and twisting stiffness
  V bend_to_force, twist_to_force;
};

template <int D>
DEMLAB_LANES LMoment<D> advance_moments(const Ends<D>& e, const double* history, int stride, const int* ks,
                                        const LaneConstants& c, const L<D>& n) {
  LMoment<D> s;
  const V r_c = select(less(e.rj, e.ri), e.rj, e.ri);  // std::min(r_i, r_j)
  const V r2 = mul(r_c, r_c);
  const LAng<D>& wi = e.wi;
  const LAng<D>& wj = e.wj;
  V skip0, skip1, skip2;
  if constexpr (D == 2) {
    s.kb = div(mul(mul(splat(c.kr), splat(c.knt)), r2), splat(3.0));
    s.ktw = _mm256_setzero_pd();
    s.bend_to_force = div(splat(3.0), r_c);
    s.twist_to_force = _mm256_setzero_pd();
    V m;  // history double kMoment: the four doubles ending with it
    history_columns(history, stride, ks, CimneBonded<2>::kMoment - 3, skip0, skip1, skip2, m);
    s.m = add(m, mul(mul(s.kb, sub(wj, wi)), splat(c.dt)));
    s.bend = _mm256_andnot_pd(splat(-0.0), s.m);
    s.twist = _mm256_setzero_pd();
  } else {
    s.kb = div(mul(mul(splat(c.kr), splat(c.knt)), r2), splat(4.0));
    s.ktw = div(mul(mul(splat(c.kr), splat(c.kt)), r2), splat(2.0));
    s.bend_to_force = div(splat(4.0), r_c);
    s.twist_to_force = div(splat(2.0), r_c);
    L<3> m;
    history_columns(history, stride, ks, CimneBonded<3>::kMoment - 1, skip0, m.x, m.y, m.z);
    const L<3> dtheta = scale<3>(splat(c.dt), sub<3>(wj, wi));
    const V mn = dot<3>(m, n), dn = dot<3>(dtheta, n);
    const V t_now = add(mn, mul(s.ktw, dn));
    const L<3> bend = add<3>(sub<3>(m, scale<3>(mn, n)), scale<3>(s.kb, sub<3>(dtheta, scale<3>(dn, n))));
    s.m = add<3>(bend, scale<3>(t_now, n));
    s.twist = _mm256_andnot_pd(splat(-0.0), t_now);
    s.bend = _mm256_sqrt_pd(dot<3>(bend, bend));
  }
  return s;
}

// The bonded branch of CimneBonded::compute_batch<Moment, false>, lane by
// lane the same operations; the comments name the scalar lines.
template <int D, bool Moment>
bool bonded_avx2(const ParticleStore<D>& p, const Pair* pairs, double* history, const int* ks, const LaneConstants& c,
                 LaneOutcome& out) {
  constexpr int stride = Moment ? CimneBonded<D>::kHist + CimneBonded<D>::kMomentSize : CimneBonded<D>::kHist;
  const Ends<D> e = ends<D>(p, pairs, ks);
  const L<D> d = sub<D>(e.xj, e.xi);
  const V dist = _mm256_sqrt_pd(dot<D>(d, d));
  const V gap = sub(sub(dist, e.ri), e.rj);  // eq. 43
  const L<D> n = quotient<D>(d, dist);

  // eq. 44–47
  L<D> rc1, rc2;
  bond_points<D>(history, stride, ks, rc1, rc2);
  const L<D> arm_i = rotate(gather(p.q.data(), e.i), rc1), arm_j = rotate(gather(p.q.data(), e.j), rc2);
  const L<D> ur = sub<D>(add<D>(d, arm_j), arm_i);

  // the rolled bond's cap on the approach (see compute_batch)
  const V approach = sub(gap, mul(splat(2.0), sub(_mm256_sqrt_pd(dot<D>(rc1, rc1)), e.ri)));
  const V urn_points = dot<D>(ur, n);
  const V capped = add(approach, splat(c.hide));
  const V zero = _mm256_setzero_pd();
  const V urn = select(_mm256_and_pd(less(capped, zero), less(capped, urn_points)), capped, urn_points);
  const V tension = greater(urn, zero);
  const V kn = select(tension, splat(c.knt), splat(c.knc));
  const V half_inv_kn = select(tension, splat(c.half_inv_knt), splat(c.half_inv_knc));
  const V fn = mul(kn, urn);
  const V central = sub(fn, mul(select(greater(urn_points, zero), splat(c.knt), splat(c.knc)), urn_points));
  const L<D> ft = scale<D>(splat(c.kt), sub<D>(ur, scale<D>(urn_points, n)));
  const V neg_fn = negate(fn);
  const V rt = add(splat(c.rt), mul(splat(c.mub), select(less(zero, neg_fn), neg_fn, zero)));  // std::max(0, −f_n)
  const V ft2 = dot<D>(ft, ft);
  V fails;
  [[maybe_unused]] LMoment<D> mom;
  if constexpr (Moment) {
    mom = advance_moments<D>(e, history, stride, ks, c, n);
    const V mr = splat(c.mr);
    const V fail_n = greater(add(fn, div(mul(mom.bend, mom.bend_to_force), mr)), splat(c.rn));
    const V twisted = greater(add(_mm256_sqrt_pd(ft2), div(mul(mom.twist, mom.twist_to_force), mr)), rt);
    const V fail_t = select(greater(mom.twist, zero), twisted, greater(ft2, mul(rt, rt)));
    fails = _mm256_or_pd(fail_n, fail_t);
  } else {
    fails = _mm256_or_pd(greater(fn, splat(c.rn)), greater(ft2, mul(rt, rt)));
  }
  if (_mm256_movemask_pd(fails) != 0) return false;

  const V vrn = dot<D>(relative_velocity<D>(p, e, arm_i, arm_j), n);
  finish<D>(p, e, c, n, arm_i, arm_j, vrn, kn, half_inv_kn, fn, central, ft, out);
  if constexpr (Moment) {
    // ½ M_b²/k_b + ½ M_t²/k_t; the torques take the moment
    const V twist_energy = select(greater(mom.ktw, zero), div(mul(mul(splat(0.5), mom.twist), mom.twist), mom.ktw), zero);
    _mm256_store_pd(out.moment_energy, add(div(mul(mul(splat(0.5), mom.bend), mom.bend), mom.kb), twist_energy));
    add_to_torques<D>(out, mom.m);
    alignas(32) double m[3][4];
    store_ang(m, mom.m);
    for (int l = 0; l < 4; ++l) {
      double* h = history + static_cast<size_t>(ks[l]) * stride + CimneBonded<D>::kMoment;
      for (int a = 0; a < CimneBonded<D>::kMomentSize; ++a) h[a] = m[a][l];
    }
  }
  return true;
}

// The unbonded branch (release = 0) and friction_update, lane by lane the
// same operations; the branches of the return mapping become selections.
template <int D>
bool touching_avx2(const ParticleStore<D>& p, const Pair* pairs, double* history, int stride, const int* ks,
                   const LaneConstants& c, LaneOutcome& out) {
  const Ends<D> e = ends<D>(p, pairs, ks);
  const L<D> d = sub<D>(e.xj, e.xi);
  const V dist = _mm256_sqrt_pd(dot<D>(d, d));
  const V gap = sub(sub(dist, e.ri), e.rj);  // eq. 43
  const V zero = _mm256_setzero_pd();
  if (_mm256_movemask_pd(greater(gap, zero)) != 0) return false;
  const L<D> n = quotient<D>(d, dist);
  const V half = mul(splat(0.5), gap);
  const L<D> arm_i = scale<D>(add(e.ri, half), n);
  const L<D> arm_j = scale<D>(negate(add(e.rj, half)), n);
  const V kn = splat(c.knc);
  const V fn = mul(kn, gap);  // eq. 41–42
  const L<D> vr = relative_velocity<D>(p, e, arm_i, arm_j);
  const V vrn = dot<D>(vr, n);

  // friction_update: F_T into the tangent plane at its old length, the trial
  // increment, the Coulomb limit (eq. 54–57)
  L<D> ft = friction_spring<D>(history, stride, ks);
  const L<D> vt = sub<D>(vr, scale<D>(vrn, n));
  const V limit = mul(splat(c.mu), _mm256_andnot_pd(splat(-0.0), fn));
  const V old2 = dot<D>(ft, ft);
  ft = sub<D>(ft, scale<D>(dot<D>(ft, n), n));
  const V now2 = dot<D>(ft, ft);
  const V rescale = _mm256_andnot_pd(_mm256_cmp_pd(now2, old2, _CMP_EQ_OQ), greater(now2, zero));
  ft = choose<D>(rescale, scale<D>(_mm256_sqrt_pd(div(old2, now2)), ft), ft);  // rigid rotation keeps |F_T|
  ft = add<D>(ft, scale<D>(mul(splat(c.kt), splat(c.dt)), vt));
  const V trial2 = dot<D>(ft, ft);
  const V limit2 = mul(limit, limit);
  const V slip = _mm256_cmp_pd(trial2, limit2, _CMP_NLE_UQ);  // !(trial2 <= limit²)
  ft = choose<D>(slip, scale<D>(div(limit, _mm256_sqrt_pd(trial2)), ft), ft);
  const V work = add(mul(dot<D>(ft, vt), splat(c.dt)), div(mul(splat(0.5), sub(old2, limit2)), splat(c.kt)));
  _mm256_store_pd(out.friction_work, select(slip, work, zero));
  alignas(32) double spring[3][4];
  store<D>(spring, ft);
  for (int l = 0; l < 4; ++l) {
    double* h = history + static_cast<size_t>(ks[l]) * stride + CimneBonded<D>::kFt;
    for (int a = 0; a < D; ++a) h[a] = spring[a][l];
  }
  finish<D>(p, e, c, n, arm_i, arm_j, vrn, kn, splat(c.half_inv_knc), fn, zero, ft, out);
  return true;
}

}  // namespace

#undef DEMLAB_LANES
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#endif  // DEMLAB_BONDED_LANES

template <int D, bool Moment>
bool bonded_lanes(const ParticleStore<D>& p, const Pair* pairs, double* history, const int* ks,
                  const LaneConstants& c, LaneOutcome& out) {
#if DEMLAB_BONDED_LANES
  return bonded_avx2<D, Moment>(p, pairs, history, ks, c, out);
#else
  return false;
#endif
}

template <int D>
bool touching_lanes(const ParticleStore<D>& p, const Pair* pairs, double* history, int stride, const int* ks,
                    const LaneConstants& c, LaneOutcome& out) {
#if DEMLAB_BONDED_LANES
  return touching_avx2<D>(p, pairs, history, stride, ks, c, out);
#else
  return false;
#endif
}

template bool bonded_lanes<2, false>(const ParticleStore<2>&, const Pair*, double*, const int*, const LaneConstants&,
                                     LaneOutcome&);
template bool bonded_lanes<2, true>(const ParticleStore<2>&, const Pair*, double*, const int*, const LaneConstants&,
                                    LaneOutcome&);
template bool bonded_lanes<3, false>(const ParticleStore<3>&, const Pair*, double*, const int*, const LaneConstants&,
                                     LaneOutcome&);
template bool bonded_lanes<3, true>(const ParticleStore<3>&, const Pair*, double*, const int*, const LaneConstants&,
                                    LaneOutcome&);
template bool touching_lanes<2>(const ParticleStore<2>&, const Pair*, double*, int, const int*, const LaneConstants&,
                                LaneOutcome&);
template bool touching_lanes<3>(const ParticleStore<3>&, const Pair*, double*, int, const int*, const LaneConstants&,
                                LaneOutcome&);


}  // namespace demlab
