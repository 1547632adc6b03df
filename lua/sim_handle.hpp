#pragma once
// The Lua side of a simulation: one userdata type, "demlab.Simulation", that
// holds a 2D or a 3D engine and dispatches every method on the dimension.
// Lua only ever sees indices (particles, walls, groups, materials, 0-based as
// in the engine and its messages), never pointers into the engine.
#include <memory>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/sim/simulation.hpp"
#include "lua/lua_util.hpp"

namespace demlab::lua {

inline constexpr const char* kSimulationType = "demlab.Simulation";

struct SimHandle {
  int dim = 2;
  int serial = -1;  // creation order in the run (RunContext::sims)
  std::unique_ptr<Simulation<2>> s2;
  std::unique_ptr<Simulation<3>> s3;
};

// Pushes a new simulation userdata.
SimHandle& push_simulation(lua_State* L, int dim, double thickness);
// The simulation at idx; raises a Lua error if idx is not one.
SimHandle& check_simulation(lua_State* L, int idx);
// Registers the metatable and its methods (every table of lua/bind_common.hpp's SimMethod rows).
void register_simulation(lua_State* L);
// A set of particles as an argument: an index, a sequence of indices, "all" or nil (all).
template <int D>
std::vector<int> members(lua_State* L, int idx, const Simulation<D>& s, const std::string& what) {
  const int n = s.particles().size();
  std::vector<int> out;
  if (lua_isnoneornil(L, idx) || (lua_type(L, idx) == LUA_TSTRING && std::string(lua_tostring(L, idx)) == "all")) {
    out.resize(n);
    for (int i = 0; i < n; ++i) out[i] = i;
    return out;
  }
  if (lua_type(L, idx) == LUA_TNUMBER) {
    const int64_t i = to_integer(L, idx, what);
    out.push_back(check_index(i, n, what + ": particle"));
    return out;
  }
  if (!lua_istable(L, idx))
    input_error(what, ": expected a particle index, a table of indices or \"all\", got ", type_of(L, idx));
  const size_t len = lua_rawlen(L, idx);
  out.reserve(len);
  for (size_t k = 1; k <= len; ++k) {
    lua_rawgeti(L, idx, static_cast<lua_Integer>(k));
    int ok = 0;
    const lua_Integer i = lua_tointegerx(L, -1, &ok);
    lua_pop(L, 1);
    if (!ok) input_error(what, "[", k, "]: expected a particle index");
    out.push_back(check_index(i, n, cat(what, "[", k, "]: particle")));
  }
  return out;
}

}  // namespace demlab::lua
