// Theory checks for every contact law (STYLE.md "Tests"; MercuryDPM's
// HertzContactRestitution compares with theory, not with a saved file). One
// driver, one data row per law and configuration:
//   - action = reaction: in an oblique collision with spin and friction (or a
//     vibrating bond), F_i = −F_j at every step, linear momentum and angular
//     momentum Σ (m x × v + I ω) are conserved to round-off — the torques are
//     consistent with the forces acting at one contact point;
//   - zero force apart: a pair in the Verlet range with a positive gap (and a
//     particle near a wall) gets exactly nothing;
//   - restitution in = restitution out, against a wall and between particles;
//   - Hertz contact duration against the closed form;
//   - each bad parameter's message names the parameter.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/laws/registry.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

struct LawRow {
  std::string label;
  std::string law;
  LawParams params;
  std::vector<int> dims;  // dimensions the law runs in
  bool bond = false;      // bond the pair first (action = reaction of a vibrating bond)
};

const double kDensity = 2600;

std::vector<LawRow> rows() {
  return {
      {"cimne_unbonded", "cimne_bonded",
       {{"knc", 2e7}, {"knt", 1e7}, {"kt", 6e6}, {"rn", 0}, {"rt", 0}, {"mu", 0.35}, {"xi", 0.1}}, {2, 3}},
      // A bond applies its force at two points, each body's own bonded material point (eq. 45), which
      // drift apart by u_r as the bond deforms: the pair's net torque is (c_i − c_j) × F = −u_r × F, zero only
      // when F ∥ u_r, i.e. K_n = K_T and no dashpot (ξ = 0), as here. Otherwise an isolated bonded pair
      // gains or loses angular momentum at second order in the deformation (relative 1e-5 over this run with
      // ξ = 0.05): a property of the total formulation, which also keeps it conservative for K_n = K_T.
      {"cimne_bond", "cimne_bonded",
       {{"knc", 2e7}, {"knt", 2e7}, {"kt", 2e7}, {"rn", 1e9}, {"rt", 1e9}, {"mu", 0.35}, {"xi", 0.0}}, {2, 3}, true},
      {"hertz_mindlin", "hertz_mindlin", {{"E", 7e9}, {"nu", 0.25}, {"mu", 0.3}, {"e", 0.7}}, {3}},
  };
}

template <int D>
double angular_momentum_norm(const typename Dim<D>::Ang& l) {
  if constexpr (D == 2) return std::abs(l);
  else return l.norm();
}

template <int D>
typename Dim<D>::Ang angular_momentum(const ParticleStore<D>& p) {
  typename Dim<D>::Ang l = Dim<D>::ang_zero();
  for (int i = 0; i < p.size(); ++i) l += p.m[i] * Dim<D>::cross(p.x[i], p.v[i]) + p.inertia[i] * p.w[i];
  return l;
}

// An oblique, spinning collision (or, for a bond, a vibration) of two particles of different sizes.
template <int D>
void action_reaction(const LawRow& row) {
  using Vec = typename Dim<D>::Vec;
  using Ang = typename Dim<D>::Ang;
  const double r1 = 0.01, r2 = 0.016;
  Simulation<D> sim;
  const int mat = sim.add_material({"m", kDensity, row.law, row.params});
  Vec n = Vec::Zero();
  n[0] = 0.8;
  n[1] = -0.45;
  if constexpr (D == 3) n[2] = 0.4;
  n.normalize();
  const Vec t = test::perpendicular(n);
  const Vec x0 = Vec::Constant(0.05);
  const double gap0 = row.bond ? 0.0 : 1e-5;
  sim.add_particle(x0, r1, mat);
  sim.add_particle(x0 + (r1 + r2 + gap0) * n, r2, mat);
  if (row.bond) {
    ASSERT_EQ(sim.create_bonds(1e-9), 1);
  }
  auto& p = sim.particles();
  // Approach along n, slide along t, spin both.
  p.v[0] = 0.3 * n + 0.2 * t;
  p.v[1] = -0.2 * n - 0.25 * t;
  Ang w0, w1;
  if constexpr (D == 2) {
    w0 = 40;
    w1 = -25;
  } else {
    w0 = Ang(10, -30, 20);
    w1 = Ang(-15, 5, 35);
  }
  p.w[0] = w0;
  p.w[1] = w1;
  sim.set_time_step_fraction(0.02);
  sim.validate();
  const Vec p_start = p.m[0] * p.v[0] + p.m[1] * p.v[1];
  const Ang l_start = angular_momentum<D>(p);
  const double l_scale = p.m[1] * 0.5 * (r1 + r2 + 0.1) + p.inertia[1] * std::sqrt(Dim<D>::ang_norm2(w1));
  int touching_steps = 0;
  double worst_l = 0, worst_p = 0;
  for (int s = 0; s < 20000; ++s) {
    sim.step();
    ASSERT_EQ(p.f[0] + p.f[1], Vec::Zero()) << "step " << s;  // F_i = −F_j exactly
    touching_steps += sim.stats().contacts;
    worst_p = std::max(worst_p, (p.m[0] * p.v[0] + p.m[1] * p.v[1] - p_start).norm() / p_start.norm());
    worst_l = std::max(worst_l, angular_momentum_norm<D>(Ang(angular_momentum<D>(p) - l_start)) / l_scale);
    if (!row.bond && touching_steps > 0 && sim.stats().contacts == 0) break;  // the collision is over
  }
  std::printf("%s D=%d: %d steps in contact; |dP|/|P| <= %.1e, |dL|/L_scale <= %.1e\n", row.label.c_str(), D,
              touching_steps, worst_p, worst_l);
  EXPECT_GT(touching_steps, 50);
  EXPECT_LT(worst_p, 1e-13);
  EXPECT_LT(worst_l, 1e-13);
}

// A pair inside the Verlet range but apart, approaching and spinning, and a particle near a wall: nothing.
template <int D>
void zero_apart(const LawRow& row) {
  using Vec = typename Dim<D>::Vec;
  Simulation<D> sim;
  const int mat = sim.add_material({"m", kDensity, row.law, row.params});
  const double r = 0.01, gap = 1e-4;
  sim.add_particle(Vec::Zero(), r, mat);
  Vec d = Vec::Ones().normalized();
  sim.add_particle((2 * r + gap) * d, r, mat);
  Vec wall_point = Vec::Zero();
  wall_point[0] = -r - gap;  // particle 0 is gap away from the wall x = −r − gap
  const int wall = sim.add_wall(wall_point, Vec::UnitX());
  sim.set_skin(5 * gap);
  auto& p = sim.particles();
  p.v[0] = -0.01 * d;
  p.v[1] = -0.02 * d;
  if constexpr (D == 2) p.w[0] = 3;
  else p.w[0] = Eigen::Vector3d(1, 2, 3);
  sim.step(5);  // closes about 5e-6 m of the 1e-4 m gaps
  EXPECT_EQ(sim.contacts(0).size(), 1);  // the pair is a candidate...
  EXPECT_EQ(sim.wall_contacts(0).size(), 1);
  EXPECT_EQ(sim.stats().contacts, 0);    // ...but carries nothing
  EXPECT_EQ(sim.stats().wall_contacts, 0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(p.f[i], Vec::Zero());
    EXPECT_EQ(p.t[i], Dim<D>::ang_zero());
  }
  EXPECT_EQ(sim.walls()[wall].force, Vec::Zero());
  EXPECT_EQ(sim.energy().elastic, 0.0);
}

TEST(LawTheory, ActionReactionAndAngularMomentum) {
  for (const LawRow& row : rows()) {
    SCOPED_TRACE(row.label);
    for (int d : row.dims) d == 2 ? action_reaction<2>(row) : action_reaction<3>(row);
  }
}

TEST(LawTheory, ZeroForceApart) {
  for (const LawRow& row : rows()) {
    if (row.bond) continue;  // a bond acts apart by design
    SCOPED_TRACE(row.label);
    for (int d : row.dims) d == 2 ? zero_apart<2>(row) : zero_apart<3>(row);
  }
}

// --- restitution and contact duration: head-on impacts ---

struct Impact {
  double duration;     // time in contact [s]
  double restitution;  // −(relative normal velocity out)/(in)
};

// Particle of radius r hits a wall (wall = true) or an equal particle coming the other way at v0 each.
template <int D>
Impact impact(const std::string& law, const LawParams& params, double r, double v0, bool wall, double dt) {
  using Vec = typename Dim<D>::Vec;
  Simulation<D> sim;
  const int mat = sim.add_material({"m", kDensity, law, params});
  Vec e = Vec::Zero();
  e[0] = 0.6;
  e[1] = 0.8;
  const double gap0 = 2 * v0 * dt;  // contact starts within a few steps
  sim.add_particle(Vec::Zero(), r, mat);
  if (wall) {
    sim.add_wall(-(r + gap0) * e, e);
  } else {
    sim.add_particle((2 * r + gap0) * e, r, mat);
    sim.particles().v[1] = -v0 * e;
  }
  sim.particles().v[0] = (wall ? -v0 : v0) * e;
  sim.set_time_step(dt);
  auto closing = [&] {
    return wall ? -sim.particles().v[0].dot(e) : (sim.particles().v[0] - sim.particles().v[1]).dot(e);
  };
  const double v_in = closing();
  double t_start = -1, t_end = -1;
  for (int s = 0; s < 10000000 && t_end < 0; ++s) {
    const int64_t before = sim.stats().contacts + sim.stats().wall_contacts;
    sim.step();
    const int64_t now = sim.stats().contacts + sim.stats().wall_contacts;
    // The forces of step s are those of time s·dt; contact spans the steps that carried force.
    if (now > 0 && before == 0 && t_start < 0) t_start = (sim.steps() - 1) * dt;
    if (now == 0 && t_start >= 0) t_end = (sim.steps() - 1) * dt;
  }
  return {t_end - t_start, -closing() / v_in};
}

// Hertz: F = K δ^{3/2}, K = 4/3 E* √R*. Energy: ½ m* v² = 2/5 K δ_max^{5/2}, so
// δ_max = (5 m* v²/(4 K))^{2/5} = (15 m* v²/(16 E* √R*))^{2/5}, and
// t_c = 2 ∫₀^{δmax} dδ / √(v² − 4K δ^{5/2}/(5 m*)) = 2 (δ_max / v) ∫₀¹ dx/√(1 − x^{5/2})
//     = 2 (δ_max/v) Γ(2/5) Γ(1/2) / (5/2 Γ(9/10)) ≈ 2.9432 δ_max/v
//     ≈ 2.868 (m*²/(R* E*² v))^{1/5}.
// (Written with E* √R* in place of K, "2.94 (5 m*/(4 E* √R*))^{2/5} v^{−1/5}"
// is 12% too long: it drops the 4/3 of K.)
double hertz_duration(double m_eff, double r_eff, double e_star, double v) {
  const double K = 4.0 / 3.0 * e_star * std::sqrt(r_eff);
  const double delta_max = std::pow(5 * m_eff * v * v / (4 * K), 0.4);
  const double integral = std::tgamma(0.4) * std::sqrt(M_PI) / (2.5 * std::tgamma(0.9));
  return 2 * integral * delta_max / v;
}

TEST(LawTheory, HertzDurationClosedForm) {
  const double E = 7e9, nu = 0.25, r = 0.005, v0 = 0.5;
  const double m = test::mass<3>(kDensity, r);
  // The number in the usual textbook form, for the record: 2.8683.
  const double c = 2 * std::tgamma(0.4) * std::sqrt(M_PI) / (2.5 * std::tgamma(0.9)) * std::pow(15.0 / 16.0, 0.4);
  EXPECT_NEAR(c, 2.868, 5e-4);
  struct {
    bool wall;
    double m_eff, r_eff, e_star, v;
  } cases[] = {
      {false, m / 2, r / 2, E / (2 * (1 - nu * nu)), 2 * v0},  // two like spheres, each at v0
      {true, m, r, E / (1 - nu * nu), v0},                     // a rigid wall
  };
  for (const auto& k : cases) {
    const double tc = hertz_duration(k.m_eff, k.r_eff, k.e_star, k.v);
    EXPECT_NEAR(tc / (c * std::pow(k.m_eff * k.m_eff / (k.r_eff * k.e_star * k.e_star * k.v), 0.2)), 1.0, 1e-12);
    const Impact got = impact<3>("hertz_mindlin", {{"E", E}, {"nu", nu}, {"mu", 0.3}}, r, v0, k.wall, tc / 2000);
    std::printf("hertz %s: t_c = %.6e s (closed form %.6e s), ratio %.5f; restitution %.6f\n",
                k.wall ? "wall" : "pair", got.duration, tc, got.duration / tc, got.restitution);
    EXPECT_NEAR(got.duration / tc, 1.0, 0.01) << (k.wall ? "wall" : "pair");
    EXPECT_NEAR(got.restitution, 1.0, 1e-4) << "undamped: all energy comes back";
  }
}

// The restitution coefficient asked for is the one obtained, whatever the
// impact speed (the δ^{1/4} dashpot makes it speed independent).
TEST(LawTheory, HertzRestitutionInEqualsOut) {
  const double E = 7e9, nu = 0.25, r = 0.005;
  const double m = test::mass<3>(kDensity, r);
  for (double e : {0.9, 0.6, 0.3}) {
    for (bool wall : {false, true}) {
      for (double v0 : {0.05, 2.0}) {
        const double tc = wall ? hertz_duration(m, r, E / (1 - nu * nu), v0)
                               : hertz_duration(m / 2, r / 2, E / (2 * (1 - nu * nu)), 2 * v0);
        const Impact got = impact<3>("hertz_mindlin", {{"E", E}, {"nu", nu}, {"mu", 0.3}, {"e", e}}, r, v0, wall, tc / 2000);
        std::printf("hertz e_in = %.2f %s v0 = %.2f: e_out = %.6f\n", e, wall ? "wall" : "pair", v0, got.restitution);
        EXPECT_NEAR(got.restitution / e, 1.0, 1e-3) << "e = " << e << (wall ? " wall" : " pair") << " v0 = " << v0;
      }
    }
  }
}

// CIMNE against a wall (the pair case is in collision_test.cpp): linear
// spring K_nc with the dashpot ξ 2 √(m K_nc) (the wall's mass is infinite),
// so e = exp(−π ξ/√(1 − ξ²)) and t_c = π/(ω √(1 − ξ²)), ω = √(K_nc/m).
template <int D>
void cimne_wall(double xi) {
  const double knc = 1e7, r = 0.01, v0 = 0.1;
  const double t = 1.0;  // default thickness
  const double m = test::mass<D>(kDensity, r, t);
  const double w = std::sqrt(knc * t / m);
  const double tc = M_PI / (w * std::sqrt(1 - xi * xi));
  const double e = std::exp(-M_PI * xi / std::sqrt(1 - xi * xi));
  const Impact got = impact<D>(
      "cimne_bonded", {{"knc", knc}, {"knt", knc}, {"kt", 5e6}, {"rn", 0}, {"rt", 0}, {"mu", 0.3}, {"xi", xi}}, r, v0,
      true, tc / 2000);
  std::printf("cimne wall D=%d xi=%.1f: t_c/closed form = %.5f, e_out/e = %.5f\n", D, xi, got.duration / tc,
              got.restitution / e);
  EXPECT_NEAR(got.duration / tc, 1.0, 2e-3) << "D = " << D << " xi = " << xi;
  EXPECT_NEAR(got.restitution / e, 1.0, 2e-3) << "D = " << D << " xi = " << xi;
}

TEST(LawTheory, CimneWallRestitution) {
  for (double xi : {0.0, 0.1, 0.4}) {
    cimne_wall<2>(xi);
    cimne_wall<3>(xi);
  }
}

// --- each bad parameter's message ---

struct BadParam {
  std::string law;
  LawParams params;
  std::vector<std::string> expect;  // substrings of the message
  int dim = 3;
};

std::vector<BadParam> bad_params() {
  const LawParams cimne = {{"knc", 1e7}, {"knt", 1e7}, {"kt", 5e6}, {"rn", 1}, {"rt", 1}, {"mu", 0.5}};
  const LawParams hertz = {{"E", 7e9}, {"nu", 0.25}, {"mu", 0.3}};
  std::vector<BadParam> out;
  auto with = [](LawParams p, const std::string& k, double v) {
    p[k] = v;
    return p;
  };
  auto without = [](LawParams p, const std::string& k) {
    p.erase(k);
    return p;
  };
  for (const char* k : {"knc", "knt"}) {
    out.push_back({"cimne_bonded", with(cimne, k, -1), {cat("'", k, "' = -1"), "expected > 0"}});
    out.push_back({"cimne_bonded", with(cimne, k, 0), {cat("'", k, "' = 0"), "expected > 0"}});
  }
  // K_T = 0 is a pure normal-spring network, admitted (tests/laws/schema_test.cpp)
  out.push_back({"cimne_bonded", with(cimne, "kt", -1), {"'kt' = -1", "expected >= 0"}});
  for (const char* k : {"knc", "knt", "kt", "rn", "rt", "mu"})
    out.push_back({"cimne_bonded", without(cimne, k), {cat("missing parameter '", k, "'")}});
  for (const char* k : {"rn", "rt", "mu", "gap"})
    out.push_back({"cimne_bonded", with(cimne, k, -0.5), {cat("'", k, "' = -0.5"), "expected >= 0"}});
  out.push_back({"cimne_bonded", with(cimne, "xi", 1.0), {"'xi' = 1", "expected in [0, 0.999]"}});
  out.push_back({"cimne_bonded", with(cimne, "knt2", 1e7), {"unknown parameter 'knt2'", "known: knc, knt, kt, rn, rt, mu, xi, gap"}});
  out.push_back({"hertz_mindlin", with(hertz, "E", -1), {"'E' = -1", "expected > 0"}});
  out.push_back({"hertz_mindlin", with(hertz, "nu", 0.5), {"'nu' = 0.5", "expected in [-0.99, 0.499]"}});
  out.push_back({"hertz_mindlin", with(hertz, "e", 1.5), {"'e' = 1.5", "expected in [1e-06, 1]"}});
  out.push_back({"hertz_mindlin", with(hertz, "e", 0), {"'e' = 0", "expected in [1e-06, 1]"}});
  out.push_back({"hertz_mindlin", with(hertz, "mu", -0.1), {"'mu' = -0.1", "expected >= 0"}});
  for (const char* k : {"E", "nu", "mu"})
    out.push_back({"hertz_mindlin", without(hertz, k), {cat("missing parameter '", k, "'")}});
  out.push_back({"hertz_mindlin", with(hertz, "G", 1e9), {"unknown parameter 'G'", "known: E, nu, mu, e"}});
  out.push_back({"hertz_mindlin", hertz, {"(3D) only", "use cimne_bonded in 2D"}, 2});
  return out;
}

TEST(LawTheory, EachBadParameterIsNamed) {
  for (const BadParam& b : bad_params()) {
    std::string msg;
    try {
      if (b.dim == 2) make_law<2>(b.law, b.params, 1.0);
      else make_law<3>(b.law, b.params, 1.0);
    } catch (const InputError& e) {
      msg = e.what();
    }
    EXPECT_THAT(msg, HasSubstr("'" + b.law + "'")) << "no error or no law name for " << b.expect[0];
    for (const std::string& s : b.expect) EXPECT_THAT(msg, HasSubstr(s));
  }
}

// --- contact onset: the exact gap decides ---

// Two CIMNE particles at rest at centre distance 2r + g along x: the pair
// carries force exactly when the gap of eq. 43, (d − r) − r, is not
// positive, and then F = K_nc·gap along the line of centres. Gaps from far
// apart to barely apart, touching and barely overlapping: the engine tells
// most non-touching candidates apart on |d|² with a margin, and this checks
// that the margin never decides a pair the gap would decide otherwise.
template <int D>
void onset_at_exact_gap() {
  using Vec = typename Dim<D>::Vec;
  const double r = 0.01, knc = 1e7;
  for (double g : {1e-5, 1e-9, 1e-13, 1e-15, 3.5e-18, 0.0, -3.5e-18, -1e-15, -1e-13, -1e-9, -1e-5}) {
    SCOPED_TRACE(testing::Message() << "D = " << D << ", g = " << g);
    Simulation<D> sim;
    const int mat = sim.add_material(test::cimne("m", kDensity, knc, knc / 2, knc / 3, 0.0, 0.0, 0.5, 0.1));
    Vec x1 = Vec::Zero();
    x1[0] = 2 * r + g;
    sim.add_particle(Vec::Zero(), r, mat);
    sim.add_particle(x1, r, mat);
    sim.set_skin(1e-3);
    sim.step(1);
    const double gap = (x1[0] - r) - r;  // eq. 43 with |d| = x1 exactly
    ASSERT_EQ(sim.contacts(0).size(), 1);
    EXPECT_EQ(sim.stats().contacts, gap <= 0.0 ? 1 : 0);
    EXPECT_EQ(sim.particles().f[0][0], gap <= 0.0 ? knc * gap : 0.0);  // force on i: negative pushes it away
    EXPECT_EQ(sim.particles().f[1][0], gap <= 0.0 ? -knc * gap : 0.0);
  }
}

TEST(LawTheory, CimneContactOnsetAtTheExactGap) {
  onset_at_exact_gap<2>();
  onset_at_exact_gap<3>();
}

}  // namespace
}  // namespace demlab
