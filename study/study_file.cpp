#include "study/study_file.hpp"

#include <lua.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/core/error.hpp"
#include "lua/sandbox.hpp"
#include "study/micro_groups.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

// A study file is a declaration: the strictest sandbox, and a budget
// generous for any table a study declares (the shipped ones take a few
// thousand instructions and a few hundred KB).
constexpr lua::Budget kStudyBudget{100000000,  // instructions, about a second
                                   256u << 20,  // bytes while the chunk runs
                                   "a study file declares a table"};

std::string type_of(lua_State* L, int idx) { return luaL_typename(L, idx); }

// fs::exists that reports a path the system cannot check (a name too long,
// a folder without permission) as an InputError instead of throwing filesystem_error.
bool exists_checked(const std::string& p, const std::string& where, const std::string& what) {
  std::error_code ec;
  const bool yes = fs::exists(p, ec);
  if (ec) input_error(where, ": ", what, " '", p, "' cannot be checked: ", ec.message());
  return yes;
}

std::string resolve(const fs::path& base, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() ? path.string() : (base / path).lexically_normal().string();
}

double number_at(lua_State* L, int idx, const std::string& where) {
  if (lua_type(L, idx) != LUA_TNUMBER) input_error(where, " is a ", type_of(L, idx), ", expected a number");
  const double v = lua_tonumber(L, idx);
  if (!std::isfinite(v)) input_error(where, " is not finite");
  return v;
}

std::string string_at(lua_State* L, int idx, const std::string& where) {
  if (lua_type(L, idx) != LUA_TSTRING) input_error(where, " is a ", type_of(L, idx), ", expected a string");
  return lua_tostring(L, idx);
}

// A scalar for --set: numbers print round-trip exact, strings as they are, booleans as true/false.
std::string scalar_at(lua_State* L, int idx, const std::string& where) {
  switch (lua_type(L, idx)) {
    case LUA_TNUMBER: {
      if (lua_isinteger(L, idx)) return std::to_string(lua_tointeger(L, idx));
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", lua_tonumber(L, idx));
      return buf;
    }
    case LUA_TSTRING: return lua_tostring(L, idx);
    case LUA_TBOOLEAN: return lua_toboolean(L, idx) ? "true" : "false";
    default: input_error(where, " is a ", type_of(L, idx), ", expected a number, string or boolean");
  }
}

Factor factor_at(lua_State* L, int idx, const std::string& name, const std::string& where) {
  if (!lua_istable(L, idx)) input_error(where, " is a ", type_of(L, idx), ", expected {lo, hi} or {lo, hi, log = true}");
  idx = lua_absindex(L, idx);
  Factor f;
  f.name = name;
  // Raw reads throughout: a metamethod (__index) would run Lua code outside
  // the protected call, where an error in it aborts the process.
  lua_rawgeti(L, idx, 1);
  f.lo = number_at(L, -1, where + "[1]");
  lua_pop(L, 1);
  lua_rawgeti(L, idx, 2);
  f.hi = number_at(L, -1, where + "[2]");
  lua_pop(L, 1);
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    const bool index_key = lua_type(L, -2) == LUA_TNUMBER && (lua_tointeger(L, -2) == 1 || lua_tointeger(L, -2) == 2);
    if (!index_key) {
      const std::string key = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
      if (key != "log") input_error(where, ": unknown field '", key, "' (known: [1] = lo, [2] = hi, log)");
      if (!lua_isboolean(L, -1)) input_error(where, ".log is a ", type_of(L, -1), ", expected a boolean");
      f.log = lua_toboolean(L, -1);
    }
    lua_pop(L, 1);
  }
  return f;
}

// label = {key = value, ...}: --set values, each checked as a scalar.
std::map<std::string, std::string> set_table_at(lua_State* L, int idx, const std::string& where) {
  if (!lua_istable(L, idx)) input_error(where, " is a ", type_of(L, idx), ", expected {key = value, ...}");
  idx = lua_absindex(L, idx);
  std::map<std::string, std::string> out;
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    if (lua_type(L, -2) != LUA_TSTRING) input_error(where, ": entries must be key = value");
    const std::string k = lua_tostring(L, -2);
    out[k] = scalar_at(L, -1, where + "." + k);
    lua_pop(L, 1);
  }
  return out;
}

// label = "file.lua" or label = {"file.lua", set = {...}}.
StudyProtocol protocol_at(lua_State* L, int idx, const std::string& label, const fs::path& base, const std::string& where) {
  if (lua_type(L, idx) == LUA_TSTRING) return {label, resolve(base, lua_tostring(L, idx)), {}};
  if (!lua_istable(L, idx))
    input_error(where, " is a ", type_of(L, idx), ", expected \"file.lua\" or {\"file.lua\", set = {key = value, ...}}");
  idx = lua_absindex(L, idx);
  StudyProtocol p{label, "", {}};
  bool has_path = false;
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    if (lua_type(L, -2) == LUA_TNUMBER && lua_tointeger(L, -2) == 1) {
      p.path = resolve(base, string_at(L, -1, where + "[1]"));
      has_path = true;
    } else if (lua_type(L, -2) == LUA_TSTRING && std::string(lua_tostring(L, -2)) == "set") {
      p.set = set_table_at(L, -1, where + ".set");
    } else {
      const std::string key = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
      input_error(where, ": unknown field '", key, "' (known: [1] = the protocol file, set)");
    }
    lua_pop(L, 1);
  }
  if (!has_path) input_error(where, ": no protocol file, expected {\"file.lua\", set = {...}}");
  return p;
}

}  // namespace

Study read_study_file(const std::string& path) {
  const std::string where = "study file '" + path + "'";
  if (!exists_checked(path, where, "the study file")) input_error(where, ": no such file");
  lua::BudgetedState lua(lua::kStudyFileSandbox, kStudyBudget);
  lua_State* L = lua.get();
  if (luaL_loadfilex(L, path.c_str(), "t") != LUA_OK || !lua.pcall_limited()) {
    // error() may raise any value, or a string without the position (level 0).
    const char* msg = lua_tostring(L, -1);
    input_error(where, ": ", msg ? msg : std::string("error object is a ") + type_of(L, -1));
  }
  if (!lua_istable(L, -1)) input_error(where, ": must return a table, got a ", type_of(L, -1));
  const int t = lua_gettop(L);
  const fs::path base = fs::path(path).parent_path();

  Study s;
  s.file = path;
  s.name = fs::path(path).stem().string();
  bool has_seed = false, has_specimen_seed = false;
  lua_pushnil(L);
  while (lua_next(L, t)) {
    if (lua_type(L, -2) != LUA_TSTRING) input_error(where, ": keys must be field names");
    const std::string key = lua_tostring(L, -2);
    const std::string at = where + ": field '" + key + "'";
    if (key == "name") {
      s.name = string_at(L, -1, at);
    } else if (key == "protocols") {
      if (!lua_istable(L, -1)) input_error(at, " is a ", type_of(L, -1), ", expected {label = \"file.lua\", ...}");
      const int pt = lua_gettop(L);
      lua_pushnil(L);
      while (lua_next(L, pt)) {
        if (lua_type(L, -2) != LUA_TSTRING) input_error(at, ": entries must be label = \"path\"");
        const std::string label = lua_tostring(L, -2);
        s.protocols.push_back(protocol_at(L, -1, label, base, at + "." + label));
        lua_pop(L, 1);
      }
    } else if (key == "material") {
      s.material = resolve(base, string_at(L, -1, at));
    } else if (key == "set") {
      s.set = set_table_at(L, -1, at);
    } else if (key == "report") {
      const std::string r = string_at(L, -1, at);
      if (r == "relations") s.report = StudyReport::relations;
      else if (r == "envelope") s.report = StudyReport::envelope;
      else if (r == "seed") s.report = StudyReport::seed;
      else input_error(at, " = '", r, "', expected 'relations', 'envelope' or 'seed'");
    } else if (key == "vary") {
      if (!lua_istable(L, -1)) input_error(at, " is a ", type_of(L, -1), ", expected {group = {lo, hi}, ...}");
      const int vt = lua_gettop(L);
      lua_pushnil(L);
      while (lua_next(L, vt)) {
        if (lua_type(L, -2) != LUA_TSTRING) input_error(at, ": entries must be group = {lo, hi}");
        const std::string g = lua_tostring(L, -2);
        const auto names = all_micro_group_names();
        if (std::find(names.begin(), names.end(), g) == names.end()) {
          std::string known;
          for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
          input_error(at, ": unknown micro group '", g, "' (known: ", known, ")");
        }
        s.factors.push_back(factor_at(L, -1, g, at + "." + g));
        lua_pop(L, 1);
      }
    } else if (key == "method") {
      try {
        s.method = parse_sampling_method(string_at(L, -1, at));
      } catch (const InputError& e) {
        input_error(at, ": ", e.what());
      }
    } else if (key == "samples") {
      const double n = number_at(L, -1, at);
      if (n < 1 || n != std::floor(n) || n > 1e6) input_error(at, " = ", n, ", expected a whole number from 1 to 1e6");
      s.samples = static_cast<int>(n);
    } else if (key == "seeds") {
      const double n = number_at(L, -1, at);
      if (n < 1 || n != std::floor(n) || n > 1000) input_error(at, " = ", n, ", expected a whole number from 1 to 1000");
      s.seeds = static_cast<int>(n);
    } else if (key == "seed" || key == "specimen_seed") {
      const double v = number_at(L, -1, at);
      if (v < 0 || v != std::floor(v) || v > 9.0e15) input_error(at, " = ", v, ", expected a whole number >= 0");
      (key == "seed" ? s.seed : s.specimen_seed) = static_cast<uint64_t>(v);
      (key == "seed" ? has_seed : has_specimen_seed) = true;
    } else {
      input_error(where, ": unknown field '", key,
                  "' (known: name, protocols, material, set, vary, method, samples, seed, specimen_seed, seeds, report)");
    }
    lua_pop(L, 1);
  }
  if (s.protocols.empty()) input_error(where, ": field 'protocols' is missing or empty");
  if (s.samples == 0) input_error(where, ": field 'samples' is missing");
  if (!has_seed) input_error(where, ": field 'seed' is missing (every study states its seed)");
  if (!has_specimen_seed) s.specimen_seed = s.seed;
  if (s.seeds > 1 && s.factors.empty())
    input_error(where, ": field 'seeds' = ", s.seeds,
                " needs 'vary': without it the study is of the material itself and 'samples' counts its seeds");
  for (const auto& p : s.protocols)
    if (!exists_checked(p.path, where, "protocol '" + p.label + "' file"))
      input_error(where, ": protocol '", p.label, "' file '", p.path, "' does not exist");
  if (!s.material.empty() && !exists_checked(s.material, where, "material file"))
    input_error(where, ": material file '", s.material, "' does not exist");
  std::sort(s.protocols.begin(), s.protocols.end(), [](auto& a, auto& b) { return a.label < b.label; });
  std::sort(s.factors.begin(), s.factors.end(), [](auto& a, auto& b) { return a.name < b.name; });
  for (const Factor& f : s.factors) {
    if (!(f.hi > f.lo)) input_error(where, ": vary.", f.name, " = {", f.lo, ", ", f.hi, "}, expected lo < hi");
    // Every group and raw parameter is positive (mu and xi may be 0); a log scale needs lo > 0.
    const bool may_be_zero = f.name == "mu" || f.name == "xi";
    if (f.lo < 0 || (!may_be_zero && f.lo == 0) || (f.log && !(f.lo > 0)))
      input_error(where, ": vary.", f.name, " = {", f.lo, ", ", f.hi, "}, expected ", may_be_zero && !f.log ? "lo >= 0" : "lo > 0",
                  f.log ? " (log scale)" : "");
  }
  return s;
}

}  // namespace demlab
