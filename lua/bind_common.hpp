#pragma once
// Shared by the bind_*.cpp files: the run context stored in the Lua registry.
#include "lua/run_context.hpp"

extern "C" {
#include <lauxlib.h>
#include <lua.h>
}

namespace demlab::lua {

inline constexpr const char* kContextKey = "demlab.context";

// Adds demlab.extract (lua/bind_extract.cpp) to the module table at `module`.
void add_extract(lua_State* L, int module);

inline RunContext& context(lua_State* L) {
  lua_getfield(L, LUA_REGISTRYINDEX, kContextKey);
  auto* ctx = static_cast<RunContext*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return *ctx;
}

}  // namespace demlab::lua
