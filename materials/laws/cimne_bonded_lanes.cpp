#include "materials/laws/cimne_bonded_lanes.hpp"

#include <atomic>

#include "materials/laws/cimne_bonded.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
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

// Only AVX2 itself: with "fma" the compiler would fuse a*b + c, and the lanes
// would no longer give the scalar loop's bits.
#define DEMLAB_LANES __attribute__((target("avx2"), always_inline)) inline

namespace {

using V = __m256d;

struct V3 {
  V x, y, z;
};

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

DEMLAB_LANES V3 add(const V3& a, const V3& b) { return {add(a.x, b.x), add(a.y, b.y), add(a.z, b.z)}; }
DEMLAB_LANES V3 sub(const V3& a, const V3& b) { return {sub(a.x, b.x), sub(a.y, b.y), sub(a.z, b.z)}; }
DEMLAB_LANES V3 scale(V s, const V3& a) { return {mul(s, a.x), mul(s, a.y), mul(s, a.z)}; }
DEMLAB_LANES V3 quotient(const V3& a, V s) { return {div(a.x, s), div(a.y, s), div(a.z, s)}; }
// Eigen's dot and squaredNorm of a 3-vector: (a0 b0 + a1 b1) + a2 b2.
DEMLAB_LANES V dot(const V3& a, const V3& b) { return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z)); }
// Eigen's cross (OrthoMethods.h): a1 b2 − a2 b1, a2 b0 − a0 b2, a0 b1 − a1 b0.
DEMLAB_LANES V3 cross(const V3& a, const V3& b) {
  return {sub(mul(a.y, b.z), mul(a.z, b.y)), sub(mul(a.z, b.x), mul(a.x, b.z)), sub(mul(a.x, b.y), mul(a.y, b.x))};
}

// Eigen's Quaternion::_transformVector: uv = q.vec × v; uv += uv;
// v + w uv + q.vec × uv.
DEMLAB_LANES V3 rotate(const V3& qv, V qw, const V3& v) {
  V3 uv = cross(qv, v);
  uv = add(uv, uv);
  return add(add(v, scale(qw, uv)), cross(qv, uv));
}

// Rows r0..r3 of four doubles each into their four columns.
DEMLAB_LANES void transpose(V r0, V r1, V r2, V r3, V& c0, V& c1, V& c2, V& c3) {
  const V t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const V t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  c0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  c3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Four 3-vectors at a[idx[l]] as x, y, z lanes; the masked load reads no
// double beyond each vector (the last particle's is the array's end).
DEMLAB_LANES V3 gather3(const Eigen::Vector3d* a, const int* idx) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  V3 out;
  V unused;
  transpose(_mm256_maskload_pd(a[idx[0]].data(), xyz), _mm256_maskload_pd(a[idx[1]].data(), xyz),
            _mm256_maskload_pd(a[idx[2]].data(), xyz), _mm256_maskload_pd(a[idx[3]].data(), xyz), out.x, out.y,
            out.z, unused);
  return out;
}

// Four quaternions (Eigen's storage: x, y, z, w).
DEMLAB_LANES void gather_rotation(const Eigen::Quaterniond* q, const int* idx, V3& vec, V& w) {
  transpose(_mm256_loadu_pd(q[idx[0]].coeffs().data()), _mm256_loadu_pd(q[idx[1]].coeffs().data()),
            _mm256_loadu_pd(q[idx[2]].coeffs().data()), _mm256_loadu_pd(q[idx[3]].coeffs().data()), vec.x, vec.y,
            vec.z, w);
}

DEMLAB_LANES V gather1(const double* a, const int* idx) { return _mm256_set_pd(a[idx[3]], a[idx[2]], a[idx[1]], a[idx[0]]); }

DEMLAB_LANES void store(double (&to)[3][4], const V3& v) {
  _mm256_store_pd(to[0], v.x);
  _mm256_store_pd(to[1], v.y);
  _mm256_store_pd(to[2], v.z);
}

// The particles of four contacts: indices, positions, radii.
struct Ends {
  int i[4], j[4];
  V3 xi, xj;
  V ri, rj;
};

DEMLAB_LANES Ends ends(const ParticleStore<3>& p, const Pair* pairs, const int* ks) {
  Ends e;
  for (int l = 0; l < 4; ++l) {
    e.i[l] = pairs[ks[l]].i;
    e.j[l] = pairs[ks[l]].j;
  }
  e.xi = gather3(p.x.data(), e.i);
  e.xj = gather3(p.x.data(), e.j);
  e.ri = gather1(p.r.data(), e.i);
  e.rj = gather1(p.r.data(), e.j);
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

// The scalar loop's end for a contact of normal force fn (with dashpot),
// spring ft, stiffness kn: the relative velocity's normal part, the
// dashpot, the force, the tally terms and the torques (eq. 50, 38–40).
DEMLAB_LANES void finish(const ParticleStore<3>& p, const Ends& e, const LaneConstants& c, const V3& n,
                         const V3& arm_i, const V3& arm_j, V vrn, V kn, V half_inv_kn, V fn, V central, const V3& ft,
                         LaneOutcome& out) {
  const V mi = gather1(p.m.data(), e.i), mj = gather1(p.m.data(), e.j);
  const V m_eff = div(mul(mi, mj), add(mi, mj));
  const V c_damp = mul(mul(splat(c.xi), splat(2.0)), _mm256_sqrt_pd(mul(m_eff, kn)));
  const V fnd = mul(c_damp, vrn);
  const V3 f = add(scale(add(fn, fnd), n), ft);
  _mm256_store_pd(out.damping_work, mul(mul(fnd, vrn), splat(c.dt)));
  const V fn2 = mul(fn, fn), ft2 = dot(ft, ft);
  _mm256_store_pd(out.elastic_energy, add(mul(fn2, half_inv_kn), mul(ft2, splat(c.half_inv_kt))));
  _mm256_store_pd(out.force_norm, _mm256_sqrt_pd(add(fn2, ft2)));
  const V3 f_off = sub(f, scale(central, n));
  const V3 tj = cross(arm_j, f_off);
  store(out.f, f);
  store(out.ti, cross(arm_i, f_off));
  store(out.tj, {negate(tj.x), negate(tj.y), negate(tj.z)});
}

DEMLAB_LANES V3 relative_velocity(const ParticleStore<3>& p, const Ends& e, const V3& arm_i, const V3& arm_j) {
  const V3 vi = gather3(p.v.data(), e.i), vj = gather3(p.v.data(), e.j);
  const V3 wi = gather3(p.w.data(), e.i), wj = gather3(p.w.data(), e.j);
  return sub(add(vj, cross(wj, arm_j)), add(vi, cross(wi, arm_i)));  // eq. 50
}

}  // namespace

// The bonded branch of CimneBonded::compute_batch<false, false>, lane by
// lane the same operations; the comments name the scalar lines.
__attribute__((target("avx2"))) bool bonded_lanes_3d(const ParticleStore<3>& p, const Pair* pairs,
                                                      const double* history, const int* ks, const LaneConstants& c,
                                                      LaneOutcome& out) {
  constexpr int stride = CimneBonded<3>::kHist;
  const Ends e = ends(p, pairs, ks);
  const V3 d = sub(e.xj, e.xi);
  const V dist = _mm256_sqrt_pd(dot(d, d));
  const V gap = sub(sub(dist, e.ri), e.rj);  // eq. 43
  const V3 n = quotient(d, dist);

  // History [β, r_c1, r_c2, F_T]: doubles 1–4 (r_c1, r_c2's x) and 4–7 (r_c2, F_T's x).
  V3 rc1, rc2;
  V skip;
  history_columns(history, stride, ks, 1, rc1.x, rc1.y, rc1.z, skip);
  history_columns(history, stride, ks, 4, rc2.x, rc2.y, rc2.z, skip);

  // eq. 44–47
  V3 qvi, qvj;
  V qwi, qwj;
  gather_rotation(p.q.data(), e.i, qvi, qwi);
  gather_rotation(p.q.data(), e.j, qvj, qwj);
  const V3 arm_i = rotate(qvi, qwi, rc1), arm_j = rotate(qvj, qwj, rc2);
  const V3 ur = sub(add(d, arm_j), arm_i);

  // the rolled bond's cap on the approach (see compute_batch)
  const V approach = sub(gap, mul(splat(2.0), sub(_mm256_sqrt_pd(dot(rc1, rc1)), e.ri)));
  const V urn_points = dot(ur, n);
  const V capped = add(approach, splat(c.hide));
  const V zero = _mm256_setzero_pd();
  const V urn = select(_mm256_and_pd(less(capped, zero), less(capped, urn_points)), capped, urn_points);
  const V tension = greater(urn, zero);
  const V kn = select(tension, splat(c.knt), splat(c.knc));
  const V half_inv_kn = select(tension, splat(c.half_inv_knt), splat(c.half_inv_knc));
  const V fn = mul(kn, urn);
  const V central = sub(fn, mul(select(greater(urn_points, zero), splat(c.knt), splat(c.knc)), urn_points));
  const V3 ft = scale(splat(c.kt), sub(ur, scale(urn_points, n)));
  const V neg_fn = negate(fn);
  const V rt = add(splat(c.rt), mul(splat(c.mub), select(less(zero, neg_fn), neg_fn, zero)));  // std::max(0, −f_n)
  const V fails = _mm256_or_pd(greater(fn, splat(c.rn)), greater(dot(ft, ft), mul(rt, rt)));
  if (_mm256_movemask_pd(fails) != 0) return false;

  const V vrn = dot(relative_velocity(p, e, arm_i, arm_j), n);
  finish(p, e, c, n, arm_i, arm_j, vrn, kn, half_inv_kn, fn, central, ft, out);
  return true;
}

// The unbonded branch (release = 0) and friction_update, lane by lane the
// same operations; the branches of the return mapping become selections.
__attribute__((target("avx2"))) bool touching_lanes_3d(const ParticleStore<3>& p, const Pair* pairs,
                                                        double* history, int stride, const int* ks,
                                                        const LaneConstants& c, LaneOutcome& out) {
  const Ends e = ends(p, pairs, ks);
  const V3 d = sub(e.xj, e.xi);
  const V dist = _mm256_sqrt_pd(dot(d, d));
  const V gap = sub(sub(dist, e.ri), e.rj);  // eq. 43
  const V zero = _mm256_setzero_pd();
  if (_mm256_movemask_pd(greater(gap, zero)) != 0) return false;
  const V3 n = quotient(d, dist);
  const V half = mul(splat(0.5), gap);
  const V3 arm_i = scale(add(e.ri, half), n);
  const V3 arm_j = scale(negate(add(e.rj, half)), n);
  const V kn = splat(c.knc);
  const V fn = mul(kn, gap);  // eq. 41–42
  const V3 vr = relative_velocity(p, e, arm_i, arm_j);
  const V vrn = dot(vr, n);

  // friction_update: F_T into the tangent plane at its old length, the trial
  // increment, the Coulomb limit (eq. 54–57)
  V3 ft;
  V skip;
  history_columns(history, stride, ks, CimneBonded<3>::kFt - 1, skip, ft.x, ft.y, ft.z);
  const V3 vt = sub(vr, scale(vrn, n));
  const V limit = mul(splat(c.mu), _mm256_andnot_pd(splat(-0.0), fn));
  const V old2 = dot(ft, ft);
  ft = sub(ft, scale(dot(ft, n), n));
  const V now2 = dot(ft, ft);
  const V rescale = _mm256_andnot_pd(_mm256_cmp_pd(now2, old2, _CMP_EQ_OQ), greater(now2, zero));
  const V3 kept = scale(_mm256_sqrt_pd(div(old2, now2)), ft);  // eq. 54's rigid rotation
  ft = {select(rescale, kept.x, ft.x), select(rescale, kept.y, ft.y), select(rescale, kept.z, ft.z)};
  ft = add(ft, scale(mul(splat(c.kt), splat(c.dt)), vt));
  const V trial2 = dot(ft, ft);
  const V limit2 = mul(limit, limit);
  const V slip = _mm256_cmp_pd(trial2, limit2, _CMP_NLE_UQ);  // !(trial2 <= limit²)
  const V3 mapped = scale(div(limit, _mm256_sqrt_pd(trial2)), ft);
  ft = {select(slip, mapped.x, ft.x), select(slip, mapped.y, ft.y), select(slip, mapped.z, ft.z)};
  const V work = add(mul(dot(ft, vt), splat(c.dt)), div(mul(splat(0.5), sub(old2, limit2)), splat(c.kt)));
  _mm256_store_pd(out.friction_work, select(slip, work, zero));
  alignas(32) double spring[3][4];
  store(spring, ft);
  for (int l = 0; l < 4; ++l) {
    double* h = history + static_cast<size_t>(ks[l]) * stride + CimneBonded<3>::kFt;
    for (int a = 0; a < 3; ++a) h[a] = spring[a][l];
  }
  finish(p, e, c, n, arm_i, arm_j, vrn, kn, splat(c.half_inv_knc), fn, zero, ft, out);
  return true;
}

#else

bool bonded_lanes_3d(const ParticleStore<3>&, const Pair*, const double*, const int*, const LaneConstants&,
                     LaneOutcome&) {
  return false;
}
bool touching_lanes_3d(const ParticleStore<3>&, const Pair*, double*, int, const int*, const LaneConstants&,
                       LaneOutcome&) {
  return false;
}

#endif

}  // namespace demlab
