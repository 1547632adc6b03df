// demlab.extract: E′ and ν′ (and the peak) of a loading curve a protocol
// holds, by the one definition `demlab report` uses (reports/extract), so the
// protocol library never fits a line of its own.
//   demlab.extract{dim = 2|3, test = "compression"|"tension",
//                  series = {time =, strain_axial =, strain_lateral =, stress_axial =,
//                            [bonds_intact =] [broken_tension =, broken_shear =]}}
//   -> {E_prime, nu_prime, E, nu, peak_stress, strain_at_peak, window_first, window_last, window_method}
//      (window rows 1-based, inclusive), or nil and the reason when the curve has no linear part.
#include <cmath>
#include <string>

#include "lua/bind_common.hpp"
#include "lua/guarded.hpp"
#include "lua/lua_util.hpp"
#include "reports/extract.hpp"

namespace demlab::lua {
namespace {

// A series may hold NaN (a row a protocol did not sample): extract leaves those rows out.
std::vector<double> series_at(lua_State* L, int idx, const std::string& what) {
  check_table(L, idx, what);
  const size_t n = lua_rawlen(L, idx);
  std::vector<double> out(n);
  for (size_t k = 0; k < n; ++k) {
    const int t = lua_rawgeti(L, idx, static_cast<lua_Integer>(k + 1));
    out[k] = lua_tonumber(L, -1);
    lua_pop(L, 1);
    if (t != LUA_TNUMBER) input_error(what, "[", k + 1, "]: expected a number");
  }
  return out;
}

int extract_curve(lua_State* L) {
  const std::string ctx = "extract";
  check_table(L, 1, ctx);
  check_keys(L, 1, {"dim", "test", "series"}, ctx);
  RunRecord run;
  run.source = "the loading curve given to demlab.extract";
  run.text["status"] = "complete";
  const double dim = number_field(L, 1, "dim", ctx);
  if (dim != 2.0 && dim != 3.0) input_error(ctx, ": dim = ", dim, ", expected 2 or 3");
  run.number["dim"] = dim;
  run.text["test"] = string_field_or(L, 1, "test", "", ctx);
  lua_settop(L, 1);
  lua_getfield(L, 1, "series");  // 2
  check_table(L, 2, ctx + ": series");
  for (const char* name : {"time", "strain_axial", "strain_lateral", "stress_axial", "bonds_intact",
                           "broken_tension", "broken_shear"}) {
    lua_getfield(L, 2, name);
    if (!lua_isnil(L, -1)) run.series[name] = series_at(L, lua_gettop(L), ctx + ": series." + name);
    lua_pop(L, 1);
  }
  RunProperties p;
  try {
    p = extract(run);
  } catch (const InputError& e) {
    lua_pushnil(L);
    lua_pushstring(L, e.what());
    return 2;
  }
  lua_createtable(L, 0, 9);
  auto set = [&](const char* k, double v) {
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
  };
  set("E_prime", p.E_prime), set("nu_prime", p.nu_prime), set("E", p.E), set("nu", p.nu);
  set("peak_stress", p.peak_stress), set("strain_at_peak", p.strain_at_peak);
  lua_pushinteger(L, static_cast<lua_Integer>(p.window_first) + 1);
  lua_setfield(L, -2, "window_first");
  lua_pushinteger(L, static_cast<lua_Integer>(p.window_last));
  lua_setfield(L, -2, "window_last");
  lua_pushstring(L, p.window_method.c_str());
  lua_setfield(L, -2, "window_method");
  return 1;
}

}  // namespace

void add_extract(lua_State* L, int module) {
  module = lua_absindex(L, module);
  lua_pushcfunction(L, guarded<extract_curve>);
  lua_setfield(L, module, "extract");
}

}  // namespace demlab::lua
