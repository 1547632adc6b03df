// The accessor rows of "demlab.Simulation" (lua/bind_common.hpp): what Lua
// gets back (Lua integers stay integers, nil for an unknown material, vectors
// as {x, y}), and argument errors named "method: argument" at the caller's
// line, a wrong scalar reported before a wrong particle set.
#include <gtest/gtest.h>

#include "lua/lua_state.hpp"

using demlab::lua::LuaError;
using demlab::lua::LuaState;

namespace {

std::string error_of(const std::string& code) {
  LuaState L;
  try {
    L.run_string(code, "test.lua");
  } catch (const LuaError& e) {
    return e.what();
  }
  return "no error";
}

// Two discs of material 0 at (0, 0) and (3, 0), one wall.
const std::string kSetUp =
    "local s = demlab.simulation{dim = 2}\n"
    "local md = demlab.material(); local m = s:add_material{name = 'rock', density = 2000, law = md.law, params = md.params}\n"
    "s:add_particle({0, 0}, 1, m)\n"
    "s:add_particle({3, 0}, 1, m)\n"
    "s:add_wall{point = {0, -1}, normal = {0, 1}}\n";

TEST(AccessorBindings, ResultsKeepTheirLuaTypes) {
  const std::string code = kSetUp +
      "assert(math.type(s:count()) == 'integer' and s:count() == 2)\n"
      "assert(math.type(s:dim()) == 'integer' and s:dim() == 2)\n"
      "assert(math.type(s:steps()) == 'integer' and s:steps() == 0)\n"
      "assert(math.type(s:wall_count()) == 'integer' and s:wall_count() == 1)\n"
      "assert(math.type(s:time()) == 'float' and s:time() == 0)\n"
      "assert(s:thickness() == 1.0)\n"
      "assert(s:material_index('rock') == 0 and s:material_index('none') == nil)\n"
      "local c = s:mean_position({0, 1})\n"
      "assert(#c == 2 and c[1] == 1.5 and c[2] == 0)\n"
      "local x = s:positions()\n"
      "assert(#x == 2 and x[2][1] == 3 and x[2][2] == 0)\n"
      "local r = s:radii()\n"
      "assert(#r == 2 and r[1] == 1 and r[2] == 1)\n"
      "local f = s:wall_force(0)\n"
      "assert(#f == 2 and f[1] == 0 and f[2] == 0)\n"
      "s:set_velocity({1}, {0.5, -2})\n"
      "assert(s:particle(1).v[1] == 0.5 and s:particle(1).v[2] == -2 and s:particle(0).v[1] == 0)\n"
      "s:set_wall_position(0, {0, -2})\n"
      "assert(s:wall(0).point[2] == -2)\n"
      "s:set_time_step(1e-6)\n"
      "assert(s:time_step() == 1e-6)\n"
      "assert(s:porosity({-1, -1}, {4, 1}) > 0 and s:porosity({-1, -1}, {4, 1}) < 1)\n"
      "assert(s:rebuild_contacts() == nil)\n";
  EXPECT_EQ(error_of(code), "no error");
}

// wall(w).contact_speed: the mean velocity along the wall's normal of the
// particles touching it, by hand: two touch (normal speeds 1 and −3), one
// within the contact search's reach does not and must not count.
TEST(AccessorBindings, WallContactSpeedIsTheMeanNormalSpeedOfItsContacts) {
  const std::string code =
      "local s = demlab.simulation{dim = 2}\n"
      "local md = demlab.material(); local m = s:add_material{name = 'rock', density = 2000, law = md.law, params = md.params}\n"
      "s:add_particle({0, 0.99}, 1, m)\n"
      "s:add_particle({3, 0.98}, 1, m)\n"
      "s:add_particle({6, 1.02}, 1, m)\n"
      "local w = s:add_wall{point = {0, 0}, normal = {0, 1}}\n"
      "assert(s:wall(w).contact_speed == 0, 'no contact list yet: ' .. s:wall(w).contact_speed)\n"
      "s:set_velocity({0}, {0.2, 1.0}); s:set_velocity({1}, {-0.1, -3.0}); s:set_velocity({2}, {0, 7})\n"
      "s:rebuild_contacts()\n"
      "assert(s:wall(w).contacts == 2, 'contacts ' .. s:wall(w).contacts)\n"
      "assert(s:wall(w).contact_speed == -1.0, 'speed ' .. s:wall(w).contact_speed)\n";
  EXPECT_EQ(error_of(code), "no error");
}

TEST(AccessorBindings, ArgumentErrorsNameMethodArgumentAndLine) {
  EXPECT_EQ(error_of(kSetUp + "s:set_skin('x')\n"), "test.lua:6: set_skin: c_tol: expected a number, got string");
  EXPECT_EQ(error_of(kSetUp + "s:set_gravity({0})\n"),
            "test.lua:6: set_gravity: g: expected 2 components for a 2D simulation, got 1");
  EXPECT_EQ(error_of(kSetUp + "s:wall_force(1)\n"), "test.lua:6: wall index 1 out of range [0, 1)");
  EXPECT_EQ(error_of(kSetUp + "s:group_force(0)\n"), "test.lua:6: group index 0 out of range [0, 0)");
  EXPECT_EQ(error_of(kSetUp + "s:set_wall_active(0, 1)\n"), "test.lua:6: set_wall_active: active: expected a boolean, got number");
  EXPECT_EQ(error_of(kSetUp + "s:set_time_step(1e-6, 'yes')\n"), "test.lua:6: set_time_step: force: expected a boolean, got string");
  EXPECT_EQ(error_of(kSetUp + "s:mean_position({})\n"), "test.lua:6: mean_position: no particles");
  EXPECT_EQ(error_of(kSetUp + "s:mean_position({0, 5})\n"),
            "test.lua:6: mean_position: particles[2]: particle index 5 out of range [0, 2)");
  // both arguments wrong: the velocity (argument 3) is named, as before the rows
  EXPECT_EQ(error_of(kSetUp + "s:set_velocity(7, {1})\n"),
            "test.lua:6: set_velocity: velocity: expected 2 components for a 2D simulation, got 1");
  EXPECT_EQ(error_of(kSetUp + "s:set_velocity(7, {1, 0})\n"),
            "test.lua:6: set_velocity: particles: particle index 7 out of range [0, 2)");
  EXPECT_EQ(error_of(kSetUp + "s:temperature(0)\n"),
            "test.lua:6: temperature: the thermal module is off; call sim:enable_thermal{...} first");
  EXPECT_EQ(error_of(kSetUp + "s:enable_thermal()\ns:temperature(2)\n"),
            "test.lua:7: temperature: particle index 2 out of range [0, 2)");
  EXPECT_EQ(error_of(kSetUp + "s:create_bonds('x')\n"), "test.lua:6: create_bonds: gap tolerance: expected a number, got string");
}

}  // namespace
