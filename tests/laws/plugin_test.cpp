// A contact law from a shared library (tests/laws/plugin/central_bond.cpp),
// loaded by path into the registry as a third party's law would be, and run
// through the engine against hand calculations: a pair bonded across a gap
// carries no force at rest (its reference is the distance at bonding) and
// breaks when K_n (d − d0) first exceeds R_n, measured from that reference,
// not from touching. Loading refusals name the path and the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/bond_pull.hpp"

namespace demlab {
namespace {

void ensure_plugin() {
  static const bool loaded = [] {
    law_registry().load_plugin(DEMLAB_EXAMPLE_LAW);
    return true;
  }();
  (void)loaded;
}

std::string message_of(const std::string& path) {
  try {
    law_registry().load_plugin(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LawPlugin, RegistersItsSchema) {
  ensure_plugin();
  const LawSchema& s = law_schema("central_bond");
  ASSERT_NE(s.find("kn"), nullptr);
  EXPECT_EQ(s.with_role(ParamRole::normal_stiffness)->name, std::string("kn"));
  EXPECT_NE(s.group("kn_r_rn"), nullptr);
  EXPECT_NE(law_registry().names().find("central_bond"), std::string::npos);
  EXPECT_THROW(make_law<2>("central_bond", {{"kn", 1e9}}, 1.0), InputError);  // rn missing
}

TEST(LawPlugin, RefusalsNameThePath) {
  ensure_plugin();
  EXPECT_NE(message_of(DEMLAB_EXAMPLE_LAW).find("'central_bond' registered twice"), std::string::npos);
  const std::string missing = message_of("/nonexistent/law.so");
  EXPECT_NE(missing.find("'/nonexistent/law.so': cannot load"), std::string::npos) << missing;
  const std::string foreign = message_of("libz.so.1");  // a library without the entry point
  EXPECT_NE(foreign.find("no function demlab_register_laws"), std::string::npos) << foreign;
}

template <int D>
void bonded_across_a_gap() {
  using Vec = typename Dim<D>::Vec;
  ensure_plugin();
  const double kn = 4e7, r = 0.01, g0 = 3e-4, v = 0.02, dt = 1e-6;
  const int n_star = 150;  // the configuration at which the bond must break
  // F at configuration n is kn · n dt v; R_n halfway between n* − 1 and n*.
  const double rn = kn * (n_star - 0.5) * dt * v;
  Simulation<D> sim;
  const int mat = sim.add_material({"net", 2600, "central_bond", {{"kn", kn}, {"rn", rn}}});
  const Vec n0 = Vec::UnitX();
  const int a = sim.add_particle(Vec::Zero(), r, mat);
  const int b = sim.add_particle((2 * r + g0) * n0, r, mat);
  sim.add_group("fixed", {a});
  const int moving = sim.add_group("moving", {b});
  sim.set_time_step(dt);
  ASSERT_EQ(sim.create_bonds(1.01 * g0), 1);
  sim.step(10);
  EXPECT_EQ(sim.groups()[moving].force.norm(), 0.0) << "a bond made at a gap must be stress-free at rest";
  test::expect_pull_to_break<D>(sim, moving, n0, kn, dt, v, n_star, rn, 5);
}

TEST(LawPlugin, BondedAcrossAGap2D) { bonded_across_a_gap<2>(); }
TEST(LawPlugin, BondedAcrossAGap3D) { bonded_across_a_gap<3>(); }

}  // namespace
}  // namespace demlab
