// The embedded Lua state and the binding layer: errors name script and line,
// engine exceptions become Lua errors, parameters and records behave, and
// material files are checked field by field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "engine/core/error.hpp"
#include "lua/lua_state.hpp"
#include "lua/run_context.hpp"
#include "materials/material_file.hpp"

using demlab::InputError;
using demlab::lua::LuaError;
using demlab::lua::LuaState;
using demlab::lua::RunContext;

namespace {

std::string error_of(LuaState& L, const std::string& code, const std::string& name = "test.lua") {
  try {
    L.run_string(code, name);
  } catch (const LuaError& e) {
    return std::string(e.what()) + "\n" + e.traceback();
  }
  return "";
}

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(LuaState, RuntimeErrorNamesScriptLineAndTraceback) {
  LuaState L;
  const std::string msg = error_of(L, "local x = 1\nlocal y = nil + x\n", "proto.lua");
  EXPECT_NE(msg.find("proto.lua:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stack traceback"), std::string::npos) << msg;
}

TEST(LuaState, SyntaxErrorIsReported) {
  LuaState L;
  const std::string msg = error_of(L, "local x = = 1\n", "bad.lua");
  EXPECT_NE(msg.find("syntax error"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.lua:1:"), std::string::npos) << msg;
}

TEST(LuaState, MissingFileIsAnInputError) {
  LuaState L;
  EXPECT_THROW(L.run_file("/nonexistent/protocol.lua"), InputError);
}

TEST(LuaState, EngineExceptionBecomesLuaErrorAtTheCallersLine) {
  LuaState L;
  const std::string msg = error_of(L,
                                   "local sim = demlab.simulation{dim = 2}\n"
                                   "sim:add_particle({0, 0}, -1, 0)\n",
                                   "p.lua");
  EXPECT_NE(msg.find("p.lua:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("radius = -1"), std::string::npos) << msg;
  // and Lua can catch it like any error
  EXPECT_EQ(error_of(L,
                     "local sim = demlab.simulation{dim = 3}\n"
                     "local ok, err = pcall(sim.add_particle, sim, {0, 0}, 1, 0)\n"
                     "assert(not ok and err:find('expected 3 components'), err)\n"),
            "");
}

TEST(LuaState, UnknownOptionIsRejected) {
  LuaState L;
  const std::string msg = error_of(L, "demlab.simulation{dim = 2, thickess = 1}\n");
  EXPECT_NE(msg.find("unknown option 'thickess'"), std::string::npos) << msg;
}

TEST(LuaState, TwoAndThreeDimensionalSimulationsStep) {
  LuaState L;
  EXPECT_EQ(error_of(L, R"(
    local m = demlab.material()
    for _, dim in ipairs{2, 3} do
      local sim = demlab.simulation{dim = dim}
      local params = dim == 2 and m.params or m.params_3d
      local k = sim:add_material{name = m.name, density = m.density, law = m.law, params = params}
      local lo, hi = {}, {}
      for c = 1, dim do lo[c], hi[c] = 0, 0.02 end
      local first, n = sim:generate{n = 40, radius = {min = 8e-4, max = 1.2e-3}, box = {lo = lo, hi = hi}, seed = 2, material = k}
      assert(first == 0 and n == 40 and sim:count() == 40)
      local g = {}
      for c = 1, dim do g[c] = 0 end
      g[dim] = -9.81
      sim:set_gravity(g)
      sim:add_wall{point = lo, normal = (dim == 2) and {0, 1} or {0, 0, 1}, name = "floor"}
      sim:step(200)
      assert(sim:steps() == 200 and sim:time() > 0)
      assert(sim:particle(0).x[dim] < 0.02)
      local sel = sim:select(function(x, r, i) return x[dim] < 0.01 end)
      assert(#sel > 0)
      local taken, why = sim:run_until{every = 10, max_steps = 50, predicate = function(s) return s:steps() >= 230 end}
      assert(why == "predicate" and taken == 30, why .. " " .. taken)
    end
  )"),
            "");
}

TEST(LuaState, ParamsTakeSetValuesWithTheDefaultsType) {
  RunContext ctx;
  ctx.sets = {{"n", "50"}, {"kappa", "0.5"}, {"on", "true"}, {"name", "abc"}};
  LuaState L(&ctx);
  EXPECT_EQ(error_of(L, R"(
    local P = demlab.params{n = 10, kappa = 0.1, on = false, name = "x", other = 3}
    assert(P.n == 50 and math.type(P.n) == "integer")
    assert(P.kappa == 0.5 and P.on == true and P.name == "abc" and P.other == 3)
  )"),
            "");
  EXPECT_EQ(ctx.record.number.at("meta.kappa"), 0.5);
  EXPECT_EQ(ctx.record.text.at("text.name"), "abc");
}

TEST(LuaState, UnknownSetKeyIsAnError) {
  RunContext ctx;
  ctx.sets = {{"kapa", "0.5"}};
  LuaState L(&ctx);
  const std::string msg = error_of(L, "demlab.params{kappa = 0.1}\n");
  EXPECT_NE(msg.find("no parameter 'kapa'"), std::string::npos) << msg;
}

TEST(LuaState, BadSetValueIsAnError) {
  RunContext ctx;
  ctx.sets = {{"kappa", "fast"}};
  LuaState L(&ctx);
  const std::string msg = error_of(L, "demlab.params{kappa = 0.1}\n");
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
}

TEST(LuaState, RecordRowsKeepOneLength) {
  RunContext ctx;
  LuaState L(&ctx);
  EXPECT_EQ(error_of(L, R"(
    demlab.record{time = 0, stress_axial = 1}
    demlab.record{time = 1, extra = 5}
    demlab.set_attr("test", "compression")
    demlab.meta("porosity", 0.2)
  )"),
            "");
  ASSERT_EQ(ctx.record.series.at("time").size(), 2u);
  ASSERT_EQ(ctx.record.series.at("extra").size(), 2u);
  EXPECT_TRUE(std::isnan(ctx.record.series.at("extra")[0]));
  EXPECT_TRUE(std::isnan(ctx.record.series.at("stress_axial")[1]));
  EXPECT_EQ(ctx.record.series_order.front(), "time");
  EXPECT_EQ(ctx.record.text.at("test"), "compression");
  EXPECT_EQ(ctx.record.number.at("meta.porosity"), 0.2);
}

// The protocol passes bare keys; the run-file module spells the attribute.
TEST(LuaState, ParamAndMetaPassBareKeys) {
  RunContext ctx;
  LuaState L(&ctx);
  EXPECT_EQ(error_of(L, R"(
    demlab.param("knc", 3e10)
    demlab.meta("dt", 2e-7)
    demlab.meta("shape", "prism")
  )"),
            "");
  EXPECT_EQ(ctx.record.params(), (std::map<std::string, double>{{"knc", 3e10}}));
  EXPECT_EQ(ctx.record.meta("dt"), 2e-7);
  EXPECT_EQ(ctx.record.text_value("shape"), "prism");
  EXPECT_NE(error_of(L, "demlab.param('knc', 'stiff')").find("param 'knc'"), std::string::npos);
}

// Units: a parameter's from its law's schema (kind and dimension), a meta's
// and a series' as the protocol declares them.
TEST(LuaState, UnitsComeFromTheLawSchemaAndTheProtocol) {
  RunContext ctx;
  LuaState L(&ctx);
  EXPECT_EQ(error_of(L, R"(
    demlab.set_attr("law", "cimne_bonded")
    demlab.set_attr("dim", 2)
    demlab.param("knc", 3e10)
    demlab.param("rn", 1e4)
    demlab.param("mu", 0.5)
    demlab.meta("dt", 2e-7, "s")
    demlab.units{force_axial = "N"}
  )"),
            "");
  EXPECT_EQ(ctx.record.attr_unit("param.knc"), "N/m^2");  // stiffness per unit thickness in 2D
  EXPECT_EQ(ctx.record.attr_unit("param.rn"), "N/m");
  EXPECT_EQ(ctx.record.attr_unit("param.mu"), "1");
  EXPECT_EQ(ctx.record.attr_unit("meta.dt"), "s");
  EXPECT_EQ(ctx.record.series_unit("force_axial"), "N");
  EXPECT_EQ(error_of(L, "demlab.set_attr('dim', 3); demlab.param('knc', 3e10)"), "");
  EXPECT_EQ(ctx.record.attr_unit("param.knc"), "N/m");
  EXPECT_NE(error_of(L, "demlab.units{force_axial = 3}").find("units"), std::string::npos);
}

TEST(LuaState, ParticleFileErrorsNameFileAndLine) {
  const std::string path = temp_file("particles.txt", "# x y r\n0 0 0.001\n0.003 0 abc\n");
  LuaState L;
  const std::string msg = error_of(L, "local sim = demlab.simulation{}\n"
                                      "local m = demlab.material()\n"
                                      "local k = sim:add_material{name = 'a', density = 1, law = m.law, params = m.params}\n"
                                      "sim:read_particles('" + path + "', k)\n");
  EXPECT_NE(msg.find(path + ":3: 'abc' is not a number"), std::string::npos) << msg;
}

TEST(MaterialFile, DefaultEqualsTheGraniteFile) {
  const demlab::MaterialFile a = demlab::default_material();
  const demlab::MaterialFile b = demlab::read_material_file(demlab::lua::materials_dir() + "/granite_ldb.json");
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.params_3d, b.params_3d);
  EXPECT_EQ(a.macro.E, b.macro.E);
  EXPECT_EQ(a.macro.sigma_c, b.macro.sigma_c);
  EXPECT_EQ(a.source, b.source);
}

TEST(MaterialFile, EveryShippedMaterialParses) {
  for (const char* name : {"granite_ldb", "sandstone_berea", "concrete_c30"}) {
    const auto m = demlab::read_material_file(demlab::lua::materials_dir() + "/" + name + ".json");
    EXPECT_EQ(m.name, name);
    EXPECT_FALSE(m.source.empty());
    EXPECT_GT(m.macro.sigma_c, m.macro.sigma_t);
  }
}

TEST(MaterialFile, UnknownFieldNamesFileAndField) {
  try {
    demlab::parse_material(R"({"name": "x", "densty": 2000})", "mat.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("material file 'mat.json': unknown field 'densty'"), std::string::npos)
        << e.what();
  }
}

TEST(MaterialFile, BadLawParameterNamesTheField) {
  std::string text = demlab::default_material_json();
  text.replace(text.find("\"knt\""), 5, "\"knt2\"");
  try {
    demlab::parse_material(text, "m.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'knt2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("m.json"), std::string::npos) << e.what();
  }
}

TEST(MaterialFile, MissingMacroTargetIsAnError) {
  std::string text = demlab::default_material_json();
  text.replace(text.find("\"sigma_t\""), 9, "\"sigma_x\"");
  EXPECT_THROW(demlab::parse_material(text, "m.json"), InputError);
}
