// The probe methods of demlab.Simulation (lua/bind_probes.cpp): one
// read_probes call gives the values the separate getters give (mean
// positions summed as the old Lua code did, bit for bit), and an id that was
// removed, belongs to another simulation or is not an id at all ends in a Lua
// error that names the entry and says which, never a value.
#include <gtest/gtest.h>

#include <string>

#include "lua/lua_state.hpp"

using demlab::lua::LuaError;
using demlab::lua::LuaState;

namespace {

std::string error_of(LuaState& L, const std::string& code) {
  try {
    L.run_string(code, "probes.lua");
  } catch (const LuaError& e) {
    return e.what();
  }
  return "";
}

// Nine discs on a jittered 3 × 3 grid between a floor wall and a clamped top row.
const char* kGrid = R"(
  sim = demlab.simulation{dim = 2, thickness = 0.01}
  rock = sim:add_material{name = "rock", density = 2500, law = "cimne_bonded",
    params = {knc = 1e9, knt = 1e9, kt = 4e8, rn = 1e9, rt = 1e9, mu = 0.5}}
  for k = 0, 8 do
    sim:add_particle({0.002 * (k % 3) + 1e-5 * k, 0.002 * (k // 3) - 1e-5 * k}, 0.00101, rock)
  end
  floor = sim:add_wall{point = {0, -0.001}, normal = {0, 1}}
  top = sim:add_group("top", {6, 7, 8}, {0, -0.01})
  sim:create_bonds(1e-5)
  sim:set_gravity({0, -9.81})
)";

TEST(ProbeBindings, OneReadGivesWhatTheGettersGive) {
  LuaState L;
  EXPECT_EQ(error_of(L, std::string(kGrid) + R"(
    local left = {3, 0, 6}  -- not in index order: the mean follows the order given
    local P = {
      left = sim:add_probe{kind = "position", particles = left, axis = 1},
      floor_f = sim:add_probe{kind = "force", wall = floor, axis = 2},
      top_f = sim:add_probe{kind = "force", group = top, axis = 2},
      floor_y = sim:add_probe{kind = "position", wall = floor, axis = 2},
      ring = sim:add_probe{kind = "radial", particles = {0, 1, 2, 3, 4}, axis = 2},
      bonds = sim:add_probe{kind = "stat", name = "bonds_intact"},
      t = sim:add_probe{kind = "stat", name = "time"},
      ek = sim:add_probe{kind = "energy", name = "kinetic"},
      ov = sim:add_probe{kind = "max_overlap"},
    }
    sim:step(200)
    local r = sim:read_probes(P)
    local x = sim:positions()
    local sum = 0.0
    for _, i in ipairs(left) do sum = sum + x[i + 1][1] end
    assert(r.left == sum / 3, string.format("mean %.17g vs %.17g", r.left, sum / 3))
    local cx = (x[1][1] + x[2][1] + x[3][1] + x[4][1] + x[5][1]) / 5
    local d = 0.0
    for i = 1, 5 do d = d + math.abs(x[i][1] - cx) end
    assert(math.abs(r.ring - d / 5) < 1e-15, "radial in 2D: the mean |x - cx|")
    assert(r.floor_f == sim:wall_force(floor)[2] and r.floor_f ~= 0, "wall force")
    assert(r.top_f == sim:group_force(top)[2], "group force")
    assert(r.floor_y == sim:wall(floor).point[2], "wall position")
    assert(r.bonds == sim:stats().bonds_intact and r.bonds > 0, "bonds")
    assert(r.t == sim:time() and r.ek == sim:energy().kinetic, "time, energy")
    assert(r.ov == sim:max_overlap().depth, "overlap")
    local all = sim:read_probes()
    assert(all[P.left] == r.left and all[P.ov] == r.ov, "the unnamed form is keyed by id")
  )"),
            "");
}

TEST(ProbeBindings, StaleForeignAndBadIdsAreRefused) {
  LuaState L;
  ASSERT_EQ(error_of(L, std::string(kGrid) + R"(
    other = demlab.simulation{dim = 2}
    id = sim:add_probe{kind = "stat", name = "time"}
    foreign = other:add_probe{kind = "stat", name = "time"}
    sim:remove_probe(id)
    reused = sim:add_probe{kind = "stat", name = "steps"}
  )"),
            "");
  auto refused = [&](const std::string& code, const std::string& why) {
    const std::string e = error_of(L, code);
    EXPECT_NE(e.find(why), std::string::npos) << code << "\n -> " << e;
  };
  refused("sim:read_probes{a = id}", "read_probes: a: probe id");
  refused("sim:read_probes{a = id}", "refers to a probe that was removed");
  refused("sim:read_probes{b = foreign}", "belongs to another simulation");
  refused("sim:read_probes{c = 'x'}", "expected a probe id (from sim:add_probe), got string");
  refused("sim:read_probes{c = 0}", "is not a probe id");
  refused("sim:remove_probe(id)", "refers to a probe that was removed");
  refused("sim:add_probe{kind = 'gauge'}", "kind = 'gauge', expected 'force'");
  refused("sim:add_probe{kind = 'position', particles = {0}, axis = 3}", "axis = 3, expected 1 to 2");
  refused("sim:add_probe{kind = 'position', particles = {0}}", "missing field 'axis'");
  refused("sim:add_probe{kind = 'position', wall = 0, particles = {0}, axis = 1}", "give one of wall, group and particles");
  refused("sim:add_probe{kind = 'force', wall = 5, axis = 1}", "wall index 5 out of range [0, 1)");
  refused("sim:add_probe{kind = 'stat', name = 'speed'}", "unknown quantity 'speed'");
  refused("sim:add_probe{kind = 'stat', name = 'time', axis = 1}", "takes no axis");
  refused("sim:add_probe{kind = 'position', particles = {0, 99}, axis = 1}", "particle index 99 out of range");
  EXPECT_EQ(error_of(L, "assert(sim:read_probes{s = reused}.s == 0)"), "");
}

}  // namespace
