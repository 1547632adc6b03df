// The law schema (engine/laws/law_schema.hpp) against the physics it
// encodes, for every registered law:
//   - dimensional consistency: a group a R^p / b must be dimensionless, so
//     at fixed groups the radius exponents obey e(a) + p = e(b) in 2D and
//     3D, and the 2D per-thickness values times a length give the 3D units;
//   - the scaling and the 2D → 3D slice against hand calculations;
//   - the checks: defaults inside their bounds, one parameter per role;
//   - K_T = 0 (a pure normal-spring network) is admitted and is exactly that.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "engine/sim/simulation.hpp"
#include "materials/material_file.hpp"
#include "study/calibration_names.hpp"
#include "study/micro_groups.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

TEST(LawSchema, EveryGroupIsDimensionless) {
  for (const LawInfo& row : law_registry().rows()) {
    const LawSchema& s = *row.schema;
    for (const GroupSpec& g : s.groups) {
      const ParamSpec* a = s.find(g.a);
      const ParamSpec* b = s.find(g.b);
      ASSERT_TRUE(a && b) << s.name << ": group " << g.name << " names an unknown parameter";
      EXPECT_TRUE(std::string(g.solves) == g.a || std::string(g.solves) == g.b) << s.name << ": " << g.name;
      for (int dim : {2, 3})
        EXPECT_EQ(a->radius_exponent(dim) + g.radius_power, b->radius_exponent(dim))
            << s.name << ": group " << g.name << " is not invariant under the radius scaling in " << dim << "D";
    }
  }
}

// A 2D value per unit thickness times a thickness [m] is the 3D value: the
// thickness exponent is what the kind's units say (N/m² · m = N/m, N/m · m = N).
TEST(LawSchema, ThicknessExponentMatchesTheUnits) {
  for (const LawInfo& row : law_registry().rows())
    for (const ParamSpec& p : row.schema->params) {
      const int expected = p.kind == ParamKind::stiffness || p.kind == ParamKind::strength ? 1 : 0;
      EXPECT_EQ(p.thickness_exponent(), expected) << row.schema->name << "." << p.name;
    }
}

TEST(LawSchema, DefaultsInsideBoundsAndRolesUnique) {
  for (const LawInfo& row : law_registry().rows()) {
    std::set<ParamRole> roles;
    for (const ParamSpec& p : row.schema->params) {
      if (!p.required()) {
        EXPECT_TRUE(p.bounds.admits(p.default_value)) << row.schema->name << "." << p.name;
      }
      if (p.role != ParamRole::none) {
        EXPECT_TRUE(roles.insert(p.role).second) << row.schema->name << "." << p.name;
      }
      if (!std::isnan(p.soft)) {
        EXPECT_EQ(p.kind, ParamKind::stiffness) << row.schema->name << "." << p.name;
      }
    }
  }
}

TEST(LawSchema, CheckedParamsFillDefaults) {
  const LawParams p = checked_params(law_schema("cimne_bonded"),
                                     {{"knc", 1e9}, {"knt", 1e9}, {"kt", 0}, {"rn", 1}, {"rt", 1}, {"mu", 0.5}});
  EXPECT_EQ(p.at("xi"), 0.0);
  EXPECT_EQ(p.at("gap"), 0.0);
  EXPECT_EQ(p.at("kt"), 0.0);
  EXPECT_EQ(p.at("kr"), 0.0);  // no moment-carrying bonds: the plain law
  EXPECT_EQ(p.at("range"), 1.0);  // touching neighbours and the gap only
  EXPECT_EQ(p.at("release"), 0.0);  // the monograph's release of a broken overlapping bond
  EXPECT_EQ(p.at("mub"), 0.0);  // the shear strength R_T alone
  EXPECT_EQ(p.size(), 13u);
}

// The similarity of eq. 58–63 by hand: at s = R/R0 = 3, 3D: K × 3,
// R_n × 9, gap × 3; 2D: K unchanged, R_n × 3, gap × 3; ratios unchanged.
TEST(LawSchema, RadiusScalingByHand) {
  const LawParams base = {{"knc", 2e9}, {"kt", 1e9}, {"rn", 5e3}, {"mu", 0.4}, {"gap", 1e-5}};
  const LawSchema& s = law_schema("cimne_bonded");
  const LawParams p3 = scaled_to_radius(s, base, 3, 3.0), p2 = scaled_to_radius(s, base, 2, 3.0);
  EXPECT_DOUBLE_EQ(p3.at("knc"), 6e9);
  EXPECT_DOUBLE_EQ(p3.at("kt"), 3e9);
  EXPECT_DOUBLE_EQ(p3.at("rn"), 4.5e4);
  EXPECT_DOUBLE_EQ(p3.at("gap"), 3e-5);
  EXPECT_DOUBLE_EQ(p3.at("mu"), 0.4);
  EXPECT_DOUBLE_EQ(p2.at("knc"), 2e9);
  EXPECT_DOUBLE_EQ(p2.at("rn"), 1.5e4);
  EXPECT_DOUBLE_EQ(p2.at("gap"), 3e-5);
  // the groups the response depends on do not move (R itself scales by 3)
  const auto g0 = micro_groups_of(s, base, 1e-3), g3 = micro_groups_of(s, p3, 3e-3);
  for (const auto& [k, v] : g0) EXPECT_NEAR(g3.at(k), v, 1e-12 * v) << k;
}

// No params_3d: a sphere starts as a disc slice one diameter (2 R0) thick.
TEST(LawSchema, ThreeDFromTwoDSlice) {
  MaterialMicro m{"cimne_bonded", 1e-3, {{"knc", 2e10}, {"rn", 4e6}, {"gap", 1e-5}, {"mu", 0.5}}, {}};
  const LawParams p = micro_at_radius(m, 3, 2e-3);  // s = 2
  EXPECT_DOUBLE_EQ(p.at("knc"), 2e10 * 2e-3 * 2);   // × 2 R0, then × s
  EXPECT_DOUBLE_EQ(p.at("rn"), 4e6 * 2e-3 * 4);     // × 2 R0, then × s²
  EXPECT_DOUBLE_EQ(p.at("gap"), 2e-5);              // a length: × s only
  EXPECT_DOUBLE_EQ(p.at("mu"), 0.5);
  EXPECT_EQ(p.count("kt"), 0u);                     // only what was given
}

TEST(LawSchema, UnknownRoleIsNamed) {
  EXPECT_THROW(
      {
        try {
          law_schema("hertz_mindlin").need_role(ParamRole::tensile_strength, "bonding");
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("no tensile_strength parameter"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
}

// Calibration works in roles: the CIMNE law names them, a law without them is
// refused naming the missing role.
TEST(LawSchema, CalibrationByRole) {
  const CalibrationNames n = calibration_names("cimne_bonded");
  EXPECT_EQ(n.knc + n.knt + n.kt + n.rn + n.rt, "kncknt" "kt" "rn" "rt");
  EXPECT_DOUBLE_EQ(n.kt_knc({{"kt", 3.0}, {"knc", 4.0}}), 0.75);
  try {
    (void)calibration_names("hertz_mindlin");
    ADD_FAILURE() << "hertz_mindlin has no stiffness roles";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no normal_stiffness parameter, which calibration needs"), std::string::npos)
        << e.what();
  }
}

// K_T = 0: a bonded pair pulled sideways by s carries no tangential force;
// its normal force is K_nt (√(d0² + s²) − d0) along the line of centres
// (the bonded points are the contact points, so u_rn = s²/L), and every
// tally stays finite (½ F_T²/K_T would be 0 · ∞).
template <int D>
void pure_normal_spring_pair() {
  using Vec = typename Dim<D>::Vec;
  const double knt = 4e7, r = 0.01, g0 = 2e-5, v = 0.02, dt = 1e-6;
  const double d0 = 2 * r + g0;
  Simulation<D> sim;
  const int mat = sim.add_material(test::cimne("net", 2600, 6e7, knt, 0.0, 1e9, 1e9, 0.5));
  const Vec n0 = Vec::UnitX(), t0 = Vec::UnitY();
  const int a = sim.add_particle(Vec::Zero(), r, mat);
  const int b = sim.add_particle(d0 * n0, r, mat);
  sim.add_group("fixed", {a});
  const int moving = sim.add_group("moving", {b}, v * t0);
  sim.set_time_step(dt);
  ASSERT_EQ(sim.create_bonds(1.01 * g0), 1);
  for (int n = 0; n < 200; ++n) {
    sim.step();
    const double s = n * dt * v, L = std::sqrt(d0 * d0 + s * s);
    const double urn = s * s / L;  // (u_r · n) with u_r = s t0
    const Vec nn = (d0 * n0 + s * t0) / L;
    const Vec f = sim.groups()[moving].force;
    const double fn = -f.dot(nn);
    EXPECT_NEAR(fn, knt * urn, 1e-9 * knt * 1e-6) << "step " << n;
    EXPECT_NEAR((f + fn * nn).norm(), 0.0, 1e-9 * knt * 1e-6) << "tangential force at step " << n;
    ASSERT_TRUE(std::isfinite(sim.energy().elastic)) << "step " << n;
  }
  EXPECT_EQ(sim.stats().bonds_intact, 1);
}

TEST(LawSchema, ZeroTangentialStiffness2D) { pure_normal_spring_pair<2>(); }
TEST(LawSchema, ZeroTangentialStiffness3D) { pure_normal_spring_pair<3>(); }

}  // namespace
}  // namespace demlab
