// The progress of a uniaxial test (demlab.uniaxial): the fraction follows the
// expected duration of eq. 75, T = Δ_max / (2 V) with Δ_max = 3 σ/E L0, so it
// is 1/2 at T/2 and 1 at T; past the peak the softening takes the rest; and
// the snapshot thinning keeps n indices evenly spread.
#include <gtest/gtest.h>

#include "lua/lua_state.hpp"
#include "lua/run_context.hpp"

namespace {

using demlab::lua::LuaState;
using demlab::lua::RunContext;

double meta(const RunContext& ctx, const std::string& key) { return ctx.record.number.at("meta." + key); }

TEST(UniaxialProgress, FractionFollowsTheExpectedDurationOfEq75) {
  RunContext ctx;
  LuaState L(&ctx);
  // σ/E = 200 MPa / 69 GPa, L0 = 40 mm, V = 0.05 m/s each boundary:
  // T = 3 (200e6 / 69e9) 0.04 / (2 × 0.05) = 3.4782608695652e-3 s.
  L.run_string(R"(
    local U = require "demlab.uniaxial"
    local T = U.expected_duration(200e6 / 69e9, 0.04, 0.05)
    demlab.meta("T", T)
    demlab.meta("f_half", U.progress_fraction(T / 2, T))
    demlab.meta("f_end", U.progress_fraction(T, T))
    demlab.meta("f_after", U.progress_fraction(2 * T, T))
    demlab.meta("f_tenth", U.progress_fraction(0.1 * T, T))
    -- a test that peaks at 0.1 T and has softened half way to its stop
    demlab.meta("f_soft", U.progress_fraction(0.12 * T, T, 0.1, 0.5))
    demlab.meta("f_stop", U.progress_fraction(0.15 * T, T, 0.1, 1.0))
    local Sn = require "demlab.snapshots"
    local p = Sn.pick_evenly(7, 4)
    demlab.meta("pick", p[1] * 1000 + p[2] * 100 + p[3] * 10 + p[4])
    local q = Sn.pick_evenly(3, 4)
    demlab.meta("pick_short", #q)
  )", "progress.lua");
  EXPECT_NEAR(meta(ctx, "T"), 3.4782608695652e-3, 1e-15);
  EXPECT_DOUBLE_EQ(meta(ctx, "f_half"), 0.5);
  EXPECT_DOUBLE_EQ(meta(ctx, "f_end"), 1.0);
  EXPECT_DOUBLE_EQ(meta(ctx, "f_after"), 1.0);
  EXPECT_NEAR(meta(ctx, "f_tenth"), 0.1, 1e-15);
  EXPECT_NEAR(meta(ctx, "f_soft"), 0.1 + 0.9 * 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(meta(ctx, "f_stop"), 1.0);
  // 4 of 7: floor(j · 8 / 5) = 1, 3, 4, 6
  EXPECT_EQ(meta(ctx, "pick"), 1346);
  EXPECT_EQ(meta(ctx, "pick_short"), 3);
}

}  // namespace
