// demlab.read_snapshot gives a protocol the broken bonds of a snapshot, with
// i and j indexing its r (1-based, as Lua counts).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/io/run_file.hpp"
#include "lua/lua_state.hpp"
#include "lua/run_context.hpp"

namespace {

using demlab::lua::LuaState;
using demlab::lua::RunContext;

TEST(ReadSnapshot, GivesTheBrokenBondsWithLuaIndices) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("demlab_read_snapshot_" + std::to_string(::getpid()) + ".h5")).string();
  demlab::RunRecord run;
  run.text["status"] = "complete";
  demlab::Snapshot s;
  s.dim = 2;
  s.step = 90;
  s.x = {0, 0, 1, 0, 2, 0};
  s.r = {0.4, 0.4, 0.4};
  s.broken = {{0, 1, 0, 30}, {2, 1, 1, 80}};
  run.snapshots.push_back(s);
  demlab::write_run_file(path, run);

  RunContext ctx;
  LuaState L(&ctx);
  L.run_string("local b = demlab.read_snapshot('" + path + R"(').broken
    demlab.meta("n", #b.i)
    demlab.meta("first", b.i[1] * 10 + b.j[1])
    demlab.meta("second", b.i[2] * 10 + b.j[2])
    demlab.meta("modes", b.mode[1] * 10 + b.mode[2])
    demlab.meta("step", b.step[2])
  )", "read.lua");
  EXPECT_EQ(ctx.record.number.at("meta.n"), 2);
  EXPECT_EQ(ctx.record.number.at("meta.first"), 12);   // rows 0, 1 -> r[1], r[2]
  EXPECT_EQ(ctx.record.number.at("meta.second"), 32);
  EXPECT_EQ(ctx.record.number.at("meta.modes"), 1);    // tension, shear
  EXPECT_EQ(ctx.record.number.at("meta.step"), 80);
  std::filesystem::remove(path);
}

}  // namespace
