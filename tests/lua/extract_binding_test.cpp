// demlab.extract (lua/bind_extract.cpp): E′ and ν′ of a loading curve held in
// Lua, by reports/extract. A synthetic compression curve that is exactly
// linear (σ = E′ε, ε_lat = −ν′ε) up to its peak and then falls gives back
// E′ and ν′ (and the 2D plane-strain conversion, worked out by hand); a curve
// with no linear part gives nil and the reason, not an error; bad arguments
// are errors naming the field.
#include <gtest/gtest.h>

#include <string>

#include "lua/lua_state.hpp"

using demlab::lua::LuaError;
using demlab::lua::LuaState;

namespace {

std::string error_of(LuaState& L, const std::string& code) {
  try {
    L.run_string(code, "extract.lua");
  } catch (const LuaError& e) {
    return e.what();
  }
  return "";
}

TEST(ExtractBinding, LinearCurveGivesItsSlopes) {
  LuaState L;
  EXPECT_EQ(error_of(L, R"(
    local Ep, nup = 3e10, 0.25
    local t, e, l, s = {}, {}, {}, {}
    for k = 1, 30 do
      local eps = k <= 20 and -1e-5 * k or -2e-4 - 1e-6 * (k - 20)
      local sig = k <= 20 and Ep * eps or Ep * -2e-4 * (1 - 0.05 * (k - 20))
      t[k], e[k], l[k], s[k] = 1e-6 * k, eps, -nup * eps, sig
    end
    local ex, why = demlab.extract{dim = 2, test = "compression",
      series = {time = t, strain_axial = e, strain_lateral = l, stress_axial = s}}
    assert(ex, why)
    assert(math.abs(ex.E_prime / Ep - 1) < 1e-9, string.format("E' %.17g", ex.E_prime))
    assert(math.abs(ex.nu_prime - nup) < 1e-9, string.format("nu' %.17g", ex.nu_prime))
    -- plane strain by hand: nu = nu'/(1 + nu') = 0.2, E = E'(1 - nu^2) = 2.88e10
    assert(math.abs(ex.nu - 0.2) < 1e-9 and math.abs(ex.E / 2.88e10 - 1) < 1e-9, "conversion")
    assert(math.abs(ex.peak_stress - 6e6) < 1e-3, "peak")
    assert(ex.window_first >= 1 and ex.window_last <= 20 and ex.window_last - ex.window_first >= 4, "window")
  )"),
            "");
}

TEST(ExtractBinding, NoLinearPartIsNilAndTheReason) {
  LuaState L;
  EXPECT_EQ(error_of(L, R"(
    local ex, why = demlab.extract{dim = 3, test = "tension",
      series = {time = {1, 2, 3}, strain_axial = {1e-5, 2e-5, 3e-5}, strain_lateral = {0, 0, 0}, stress_axial = {1, 2, 3}}}
    assert(ex == nil and why:find("expected at least 5"), tostring(why))
  )"),
            "");
  EXPECT_NE(error_of(L, "demlab.extract{dim = 4, series = {}}").find("extract: dim = 4, expected 2 or 3"), std::string::npos);
  EXPECT_NE(error_of(L, "demlab.extract{dim = 2, series = {time = {1, 'x'}}}").find("extract: series.time[2]: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of(L, "demlab.extract{dim = 2, serie = {}}").find("unknown option 'serie'"), std::string::npos);
}

}  // namespace
