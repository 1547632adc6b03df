#include "lua/sandbox.hpp"

#include <lua.hpp>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>

#include "engine/core/error.hpp"
#include "lua/lua_state.hpp"
#include "lua/run_context.hpp"

namespace demlab::lua {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRulesKey = "demlab.sandbox";
constexpr int kHookEvery = 100000;  // instructions between two budget checks

int refused(lua_State* L, const char* call) {
  lua_getfield(L, LUA_REGISTRYINDEX, kRulesKey);
  const auto* rules = static_cast<const SandboxRules*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return luaL_error(L, "%s is not allowed in %s (the sandbox)%s", call, rules->who, rules->remedy);
}
// __index of the stand-in io, os and debug tables: names the call refused.
int refused_field(lua_State* L) {
  const std::string call = std::string(lua_tostring(L, lua_upvalueindex(1))) + "." + luaL_optstring(L, 2, "?");
  return refused(L, call.c_str());
}

// A refused global function: names itself (upvalue 1).
int refused_call(lua_State* L) { return refused(L, lua_tostring(L, lua_upvalueindex(1))); }

void set_refused(lua_State* L, const char* name) {
  lua_pushstring(L, name);
  lua_pushcclosure(L, refused_call, 1);
  lua_setglobal(L, name);
}

// load(chunk [, name [, mode [, env]]]) with mode forced to text.
int text_load(lua_State* L) {
  if (!lua_isnoneornil(L, 3)) {
    const char* mode = luaL_checkstring(L, 3);
    if (std::string(mode) != "t") return refused(L, "load of a binary chunk (mode 'b')");
  }
  if (lua_type(L, 1) == LUA_TSTRING) {
    size_t n = 0;
    const char* s = lua_tolstring(L, 1, &n);
    if (n > 0 && s[0] == LUA_SIGNATURE[0]) return refused(L, "load of a binary chunk");
  }
  // An absent env differs from a nil one (nil: the chunk sees no globals), so keep the count.
  const int n = std::max(lua_gettop(L), 3);
  lua_settop(L, n);
  lua_pushstring(L, "t");
  lua_replace(L, 3);
  lua_pushvalue(L, lua_upvalueindex(1));  // the original load
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  return lua_gettop(L);
}

bool inside(const fs::path& p, const fs::path& root) {
  const fs::path rel = p.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}

fs::path canonical_or_weak(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

// The searcher require uses instead of the path and C searchers: NAME (dots
// as folders) .lua or /init.lua under the protocol library, then the
// protocol's folder.
int sandbox_searcher(lua_State* L) {
  const std::string name = luaL_checkstring(L, 1);
  std::string rel = name;
  for (char& c : rel)
    if (c == '.') c = '/';
  lua_getfield(L, LUA_REGISTRYINDEX, "demlab.protocol_dir");
  const std::string protocol_dir = lua_isstring(L, -1) ? lua_tostring(L, -1) : "";
  lua_pop(L, 1);
  std::string tried;
  for (const std::string& root : {library_dir(), protocol_dir}) {
    if (root.empty()) continue;
    for (const std::string& tail : {rel + ".lua", rel + "/init.lua"}) {
      const fs::path file = canonical_or_weak(fs::path(root) / tail);
      tried += "\n\tno file '" + file.string() + "'";
      std::error_code ec;
      if (!inside(file, canonical_or_weak(root)) || !fs::is_regular_file(file, ec)) continue;
      if (luaL_loadfilex(L, file.c_str(), "t") != LUA_OK)
        return luaL_error(L, "error loading module '%s' from '%s':\n\t%s", name.c_str(), file.c_str(), lua_tostring(L, -1));
      lua_pushstring(L, file.c_str());
      return 2;
    }
  }
  lua_pushstring(L, (tried + "\n\t(the sandbox: modules from the protocol library and the protocol's folder only; run with --unsafe-lua to allow others)").c_str());
  return 1;
}

void hook(lua_State* L, lua_Debug*) {
  static int grace = 0;
  if (!interrupt_requested().load()) return;
  if (interrupt_deferred().load() && ++grace < 300) return;
  luaL_error(L, "interrupted (%s)", interrupt_signal_name());
}

}  // namespace

void open_sandboxed_libs(lua_State* L, const SandboxRules& rules) {
  lua_pushlightuserdata(L, const_cast<SandboxRules*>(&rules));
  lua_setfield(L, LUA_REGISTRYINDEX, kRulesKey);
  std::vector<luaL_Reg> libs = {{LUA_GNAME, luaopen_base},
                                {LUA_STRLIBNAME, luaopen_string},
                                {LUA_TABLIBNAME, luaopen_table},
                                {LUA_MATHLIBNAME, luaopen_math}};
  if (rules.modules) libs.push_back({LUA_LOADLIBNAME, luaopen_package});
  if (rules.utf8) libs.push_back({LUA_UTF8LIBNAME, luaopen_utf8});
  for (const luaL_Reg& lib : libs) {
    luaL_requiref(L, lib.name, lib.func, 1);
    lua_pop(L, 1);
  }
  for (const char* lib : {"io", "os", "debug"}) {
    lua_newtable(L);
    lua_newtable(L);
    lua_pushstring(L, lib);
    lua_pushcclosure(L, refused_field, 1);
    lua_setfield(L, -2, "__index");
    lua_pushstring(L, "sandboxed");
    lua_setfield(L, -2, "__metatable");
    lua_setmetatable(L, -2);
    lua_setglobal(L, lib);
  }
  set_refused(L, "dofile");
  set_refused(L, "loadfile");
  if (!rules.collectgarbage) set_refused(L, "collectgarbage");
  if (rules.load) {
    lua_getglobal(L, "load");
    lua_pushcclosure(L, text_load, 1);
    lua_setglobal(L, "load");
  } else {
    set_refused(L, "load");
  }
  if (!rules.modules) {
    set_refused(L, "require");
    return;
  }
  // package: the preload searcher and ours; no C loading, no path.
  lua_getglobal(L, "package");
  lua_pushstring(L, "package.loadlib");
  lua_pushcclosure(L, refused_call, 1);
  lua_setfield(L, -2, "loadlib");
  lua_pushstring(L, "");
  lua_setfield(L, -2, "cpath");
  lua_getfield(L, -1, "searchers");
  lua_rawgeti(L, -1, 1);  // preload
  lua_newtable(L);
  lua_insert(L, -2);
  lua_rawseti(L, -2, 1);
  lua_pushcfunction(L, sandbox_searcher);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, -3, "searchers");
  lua_pop(L, 2);  // old searchers, package
}

BudgetedState::BudgetedState(const SandboxRules& rules, Budget budget) : budget_(budget) {
  L_ = lua_newstate(&BudgetedState::alloc, this);  // in the body: alloc reads the members
  if (!L_) simulation_error("cannot create a Lua state (out of memory)");
  open_sandboxed_libs(L_, rules);
}

BudgetedState::~BudgetedState() { lua_close(L_); }

bool BudgetedState::pcall_limited() {
  limited_ = true;
  instructions_ = 0;
  lua_sethook(L_, &BudgetedState::count_hook, LUA_MASKCOUNT, kHookEvery);
  const bool ok = lua_pcall(L_, 0, 1, 0) == LUA_OK;
  lua_sethook(L_, nullptr, 0, 0);
  limited_ = false;
  return ok;
}

void* BudgetedState::alloc(void* ud, void* ptr, std::size_t osize, std::size_t nsize) {
  auto* self = static_cast<BudgetedState*>(ud);
  const std::size_t old = ptr ? osize : 0;
  if (nsize == 0) {
    std::free(ptr);
    self->used_ -= old;
    return nullptr;
  }
  if (self->limited_ && nsize > old && self->used_ - old + nsize > self->budget_.memory)
    return nullptr;  // Lua raises "not enough memory"
  void* p = std::realloc(ptr, nsize);
  if (p) self->used_ = self->used_ - old + nsize;
  return p;
}

void BudgetedState::count_hook(lua_State* L, lua_Debug*) {
  void* ud = nullptr;
  lua_getallocf(L, &ud);
  auto* self = static_cast<BudgetedState*>(ud);
  self->instructions_ += kHookEvery;
  if (self->instructions_ > self->budget_.instructions)
    luaL_error(L, "stopped after %d million instructions (%s; is there a runaway loop?)",
               static_cast<int>(self->budget_.instructions / 1000000), self->budget_.runaway);
}

std::string checked_read_path(const RunContext& ctx, const std::string& path, const std::string& what) {
  if (!ctx.sandboxed || ctx.readable_dirs.empty()) return path;
  const fs::path p = canonical_or_weak(path);
  for (const std::string& dir : ctx.readable_dirs)
    if (inside(p, canonical_or_weak(dir))) return path;
  std::string dirs;
  for (const std::string& dir : ctx.readable_dirs) dirs += (dirs.empty() ? "" : ", ") + canonical_or_weak(dir).string();
  input_error(what, ": '", path, "' is outside the folders a protocol may read (", dirs,
              "); run with --unsafe-lua to allow it");
}

std::atomic<bool>& interrupt_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

std::atomic<bool>& interrupt_deferred() {
  static std::atomic<bool> flag{false};
  return flag;
}

std::atomic<int>& interrupt_signal() {
  static std::atomic<int> sig{0};
  return sig;
}

const char* interrupt_signal_name() { return interrupt_signal().load() == SIGTERM ? "SIGTERM" : "SIGINT"; }

void install_interrupt_hook(lua_State* L) { lua_sethook(L, hook, LUA_MASKCOUNT, 10000); }

}  // namespace demlab::lua
