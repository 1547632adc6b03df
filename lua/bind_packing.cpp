// Packing files (engine/io/packing_file.hpp) on "demlab.Simulation": a
// protocol's prepared specimen kept for the next test on the same seed.
//   sim:save_packing{dir = D, key = K, report = {name = value, ...}} -> path
//   sim:load_packing{dir = D, key = K} -> report, path   (or nil, path, why not)
// Two runs that need the same packing at once do not both make it: the
// first takes its lock (PATH.making, holding its pid) until it is saved, and
// the second waits for it, then loads it; a lock whose process is gone is
// taken over.
// The file's name comes from the key and the materials the particles use,
// and the key is extended with the program's version and revision and the
// protocol library's hash, so a packing made by other code or from other
// inputs is never loaded. Report values are numbers, strings or booleans,
// returned as they were given (numbers round-trip exact).
#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "engine/core/lock_file.hpp"
#include "engine/core/version.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/packing_file.hpp"
#include "lua/bind_common.hpp"
#include "lua/checkpoint.hpp"
#include "lua/sandbox.hpp"
#include "lua/lua_state.hpp"
#include "lua/lua_util.hpp"

namespace demlab::lua {
namespace {

std::string full_key(lua_State* L, int idx, const std::string& ctx) {
  const std::string key = string_field_or(L, idx, "key", "", ctx);
  if (key.empty()) input_error(ctx, ": field 'key' expected a non-empty string");
  char lib[32];
  std::snprintf(lib, sizeof lib, "%016" PRIx64, library_hash(library_dir()));
  return key + "\ndemlab " + kVersion + " (" + kGitRevision + "), library " + lib;
}

// dir/packing_<hash of the key and the particles' materials>.dat
template <int D>
std::string packing_path(lua_State* L, int idx, const std::string& key, const Simulation<D>& s, const std::string& ctx) {
  const std::string dir = string_field_or(L, idx, "dir", "", ctx);
  if (dir.empty()) input_error(ctx, ": field 'dir' expected a non-empty string (the packing cache folder)");
  checked_read_path(context(L), dir, "sim:" + ctx);
  uint64_t h = fnv1a(key);
  std::vector<bool> used(s.materials().size(), false);
  for (int i = 0; i < s.particles().size(); ++i) used[s.particles().material[i]] = true;
  for (size_t k = 0; k < used.size(); ++k) {
    if (!used[k]) continue;
    const Material& m = s.materials()[k];
    h = fnv1a(m.name + "|" + m.law, h);
    h = fnv1a(&m.density, sizeof m.density, h);
    for (const auto& [name, v] : m.params) h = fnv1a(&v, sizeof v, fnv1a(name, h));
  }
  char name[48];
  std::snprintf(name, sizeof name, "packing_%016" PRIx64 ".dat", h);
  return (std::filesystem::path(dir) / name).string();
}

// A report value as text: its Lua type's letter, then the value.
std::string encode(lua_State* L, int idx, const std::string& what) {
  switch (lua_type(L, idx)) {
    case LUA_TNUMBER: {
      char buf[40];
      if (lua_isinteger(L, idx)) std::snprintf(buf, sizeof buf, "i%lld", static_cast<long long>(lua_tointeger(L, idx)));
      else std::snprintf(buf, sizeof buf, "n%.17g", lua_tonumber(L, idx));
      return buf;
    }
    case LUA_TSTRING: return std::string("s") + lua_tostring(L, idx);
    case LUA_TBOOLEAN: return lua_toboolean(L, idx) ? "b1" : "b0";
    default: input_error(what, ": expected a number, string or boolean, got ", type_of(L, idx));
  }
}

void push_decoded(lua_State* L, const std::string& v) {
  const std::string rest = v.substr(1);
  switch (v.empty() ? '?' : v[0]) {
    case 'i': lua_pushinteger(L, std::stoll(rest)); break;
    case 'n': lua_pushnumber(L, std::strtod(rest.c_str(), nullptr)); break;
    case 's': lua_pushstring(L, rest.c_str()); break;
    case 'b': lua_pushboolean(L, rest == "1"); break;
    default: lua_pushnil(L);
  }
}

std::string lock_of(const std::string& path) { return path + ".making"; }

// Takes the packing's lock, waiting while another live process holds it
// (it is making this packing). Returns false when interrupted meanwhile.
bool lock_packing(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  bool said = false;
  while (const long holder = take_lock(lock_of(path))) {
    if (interrupt_requested()) return false;
    if (!said) std::cerr << "[packing] waiting for process " << holder << ", which is making " << path << "\n";
    said = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

void unlock_packing(const std::string& path) {
  if (lock_holder(lock_of(path)) == ::getpid()) std::filesystem::remove(lock_of(path));
}

template <int D>
int save_packing(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "save_packing";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"dir", "key", "report"}, ctx);
  const std::string key = full_key(L, 2, ctx);
  PackingReport report;
  lua_getfield(L, 2, "report");
  if (!lua_isnil(L, -1)) {
    check_table(L, -1, ctx + ": report");
    lua_pushnil(L);
    while (lua_next(L, -2)) {
      if (lua_type(L, -2) != LUA_TSTRING) input_error(ctx, ": report: keys must be names");
      const std::string name = lua_tostring(L, -2);
      report[name] = encode(L, -1, ctx + ": report." + name);
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
  const std::string path = packing_path(L, 2, key, s, ctx);
  write_packing_file(path, key, report, s);
  unlock_packing(path);
  lua_pushstring(L, path.c_str());
  return 1;
}

template <int D>
int load_packing(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "load_packing";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"dir", "key"}, ctx);
  const std::string key = full_key(L, 2, ctx);
  const std::string path = packing_path(L, 2, key, s, ctx);
  lock_packing(path);
  const PackingLoad got = load_packing_file(path, key, s);
  if (got.loaded) unlock_packing(path);  // else this run makes it, and save_packing unlocks
  if (!got.loaded) {
    lua_pushnil(L);
    lua_pushstring(L, path.c_str());
    lua_pushstring(L, got.why_not.c_str());
    return 3;
  }
  lua_newtable(L);
  for (const auto& [name, value] : got.report) {
    push_decoded(L, value);
    lua_setfield(L, -2, name.c_str());
  }
  lua_pushstring(L, path.c_str());
  return 2;
}

const SimMethod kPackingMethods[] = {
    method<save_packing<2>, save_packing<3>>("save_packing"),
    method<load_packing<2>, load_packing<3>>("load_packing"),
};

}  // namespace

std::span<const SimMethod> packing_methods() { return kPackingMethods; }

}  // namespace demlab::lua
