// Simulation::validate() refuses, before the first step, two materials in
// use whose pair has no contact law, naming both; a material defined but
// unused needs none, and set_interaction fixes the pair.
#include <gtest/gtest.h>

#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

Simulation<2> two_materials_far_apart() {
  Simulation<2> sim;
  const int rock = sim.add_material(test::cimne("rock", 2650, 1e9, 1e9, 3e8, 1e6, 1e6, 0.5));
  const int steel = sim.add_material(test::cimne("steel", 7800, 2e9, 2e9, 6e8, 1e6, 1e6, 0.3));
  sim.add_particle(Eigen::Vector2d(0, 0), 1e-3, rock);
  sim.add_particle(Eigen::Vector2d(1, 0), 1e-3, steel);  // a metre apart: never in contact range
  return sim;
}

TEST(Validate, APairOfMaterialsInUseWithoutALawIsRefused) {
  Simulation<2> sim = two_materials_far_apart();
  try {
    sim.step(1);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("materials 'rock' and 'steel'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no interaction law is set for that pair of materials"), std::string::npos) << msg;
  }
  EXPECT_EQ(sim.steps(), 0) << "refused before a step";
  EXPECT_THROW(sim.validate(), InputError) << "still refused when asked again";
  sim.set_interaction(0, 1, "cimne_bonded", test::cimne("x", 1, 1.5e9, 1.5e9, 4e8, 1e6, 1e6, 0.4).params);
  EXPECT_NO_THROW(sim.step(1));
}

TEST(Validate, AnUnusedMaterialNeedsNoLaw) {
  Simulation<2> sim = two_materials_far_apart();
  sim.set_particle_material(1, 0);  // steel no longer in use
  EXPECT_NO_THROW(sim.step(1));
  sim.set_particle_material(1, 1);
  EXPECT_THROW(sim.step(1), InputError);
}

}  // namespace
}  // namespace demlab
