#include "cli/protocol_check.hpp"

extern "C" {
#include <lauxlib.h>
#include <lua.h>
}

#include <filesystem>

#include "engine/core/error.hpp"
#include "lua/lua_state.hpp"

namespace demlab::cli {
namespace {

// Lua instructions the check may take before the protocol declares its
// parameters: the protocol library's modules load in a few thousand.
constexpr int64_t kInstructionBudget = 2'000'000;

// The context the hook watches. A Lua hook takes no user data; one check runs
// at a time, on the main thread, so a file-scope pointer is enough.
const lua::RunContext* watched = nullptr;
int64_t budget = 0;

// Called at every instruction: stop as soon as the parameters are known or
// the protocol starts real work.
void stop_when_declared(lua_State* L, lua_Debug*) {
  if (!watched->declared.empty() || !watched->sims.empty() || --budget <= 0)
    luaL_error(L, "demlab: parameters checked");
}

// Runs the protocol in a fresh state of `like`'s settings until it has
// declared its parameters; ran_to_end: it finished before the hook stopped it.
lua::RunContext run_to_declaration(const std::string& protocol, const lua::RunContext& like, bool& ran_to_end) {
  lua::RunContext ctx;
  ctx.sets = like.sets;
  ctx.seed = like.seed;
  ctx.material = like.material;
  ctx.protocol_path = like.protocol_path;
  ctx.sandboxed = like.sandboxed;
  ctx.readable_dirs = like.readable_dirs;
  ran_to_end = false;
  lua::LuaState state(&ctx);
  watched = &ctx;
  budget = kInstructionBudget;
  lua_sethook(state.get(), stop_when_declared, LUA_MASKCOUNT, 1);  // replaces the interrupt hook: no signals yet
  try {
    state.run_file(protocol);
    ran_to_end = true;
  } catch (const std::exception&) {
    // stopped by the hook, or an error the real run will report with its run file
  }
  watched = nullptr;
  return ctx;
}

lua::RunContext sandboxed_like(const std::string& protocol, const std::map<std::string, std::string>& sets) {
  lua::RunContext like;
  like.sets = sets;
  like.protocol_path = protocol;
  like.sandboxed = true;
  like.readable_dirs = {std::filesystem::absolute(protocol).parent_path().string(), lua::library_dir(),
                        lua::materials_dir()};
  return like;
}

}  // namespace

void check_set_names(const std::string& protocol, const lua::RunContext& like) {
  if (like.sets.empty()) return;
  bool ran_to_end = false;
  const lua::RunContext ctx = run_to_declaration(protocol, like, ran_to_end);
  if (ctx.declared.empty() && !ran_to_end) return;  // stopped before the protocol declared anything: no verdict
  std::string list;
  for (const std::string& d : ctx.declared) list += (list.empty() ? "" : ", ") + d;
  for (const auto& [key, value] : ctx.sets) {
    bool known = false;
    for (const std::string& d : ctx.declared) known = known || d == key;
    if (!known)
      input_error("--set ", key, "=", value, ": the protocol has no parameter '", key, "' (its parameters: ",
                  list.empty() ? "none, it calls no demlab.params" : list, ")");
  }
}

double declared_number(const std::string& protocol, const std::map<std::string, std::string>& sets,
                       const std::string& name) {
  bool ran_to_end = false;
  const lua::RunContext ctx = run_to_declaration(protocol, sandboxed_like(protocol, sets), ran_to_end);
  return ctx.record.meta_or_nan(name);
}

void check_set_names(const std::string& protocol, const std::map<std::string, std::string>& sets) {
  check_set_names(protocol, sandboxed_like(protocol, sets));
}

}  // namespace demlab::cli
