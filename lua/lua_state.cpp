#include "lua/lua_state.hpp"
#include "lua/sandbox.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "engine/core/data_dir.hpp"
#include "engine/core/error.hpp"
#include "lua/run_context.hpp"
#include "lua/checkpoint.hpp"

extern "C" {
#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>
}


namespace demlab::lua {

void RunContext::add_row(const std::vector<std::pair<std::string, double>>& row) {
  for (const auto& [key, value] : row) {
    if (!record.series.count(key)) {
      record.series_order.push_back(key);
      record.series[key].assign(rows_, NAN);
    }
  }
  for (auto& [key, column] : record.series) column.push_back(NAN);
  for (const auto& [key, value] : row) record.series[key].back() = value;
  ++rows_;
}

std::string RunContext::last_checkpoint() const { return checkpoint ? checkpoint->last_written() : std::string(); }

namespace {

// lua.c's msghandler: turn the error object into a string and append the traceback.
int message_handler(lua_State* L) {
  const char* msg = lua_tostring(L, 1);
  if (msg == nullptr) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
    msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  luaL_traceback(L, L, msg, 1);
  return 1;
}

// Splits "message\nstack traceback:\n..." into its two parts.
LuaError make_error(const std::string& full) {
  const std::string marker = "\nstack traceback:";
  const size_t at = full.find(marker);
  if (at == std::string::npos) return LuaError(full, "");
  return LuaError(full.substr(0, at), full.substr(at + 1));
}

}  // namespace

std::string library_dir() { return protocol_library_dir(); }
std::string materials_dir() { return demlab::materials_dir(); }

LuaState::LuaState(RunContext* ctx) {
  if (ctx == nullptr) ctx = owned_ = new RunContext();
  ctx_ = ctx;
  L_ = luaL_newstate();
  if (L_ == nullptr) throw std::runtime_error("cannot create a Lua state (out of memory)");
  if (ctx_->sandboxed) {
    open_sandboxed_libs(L_);
  } else {
    luaL_openlibs(L_);
  }
  install_interrupt_hook(L_);
  open_demlab(L_, ctx_);
  add_package_path(library_dir());
}

LuaState::~LuaState() {
  if (L_) lua_close(L_);
  delete owned_;
}

void LuaState::add_package_path(const std::string& dir) {
  lua_getglobal(L_, "package");
  lua_getfield(L_, -1, "path");
  const std::string old = lua_tostring(L_, -1);
  lua_pop(L_, 1);
  const std::string path = dir + "/?.lua;" + dir + "/?/init.lua;" + old;
  lua_pushstring(L_, path.c_str());
  lua_setfield(L_, -2, "path");
  lua_pop(L_, 1);
}

void LuaState::call_chunk() {
  // stack: chunk
  const int base = lua_gettop(L_);
  lua_pushcfunction(L_, message_handler);
  lua_insert(L_, base);
  const int status = lua_pcall(L_, 0, 0, base);
  lua_remove(L_, base);
  if (status != LUA_OK) {
    std::string msg = lua_tostring(L_, -1) ? lua_tostring(L_, -1) : "(error object is not a string)";
    lua_pop(L_, 1);
    throw make_error(msg);
  }
}

void LuaState::run_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    input_error("protocol file '", path, "': not found (or not a regular file)");
  std::ifstream probe(path);
  if (!probe) input_error("protocol file '", path, "': cannot be read");
  // The protocol's own folder, for require under the sandbox.
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  lua_pushstring(L_, dir.c_str());
  lua_setfield(L_, LUA_REGISTRYINDEX, "demlab.protocol_dir");
  const int status = luaL_loadfilex(L_, path.c_str(), "t");
  if (status != LUA_OK) {
    std::string msg = lua_tostring(L_, -1);
    lua_pop(L_, 1);
    if (status == LUA_ERRSYNTAX) throw LuaError("syntax error: " + msg, "");
    throw LuaError(msg, "");
  }
  call_chunk();
}

void LuaState::run_string(const std::string& code, const std::string& chunk_name) {
  const int status = luaL_loadbuffer(L_, code.data(), code.size(), ("=" + chunk_name).c_str());
  if (status != LUA_OK) {
    std::string msg = lua_tostring(L_, -1);
    lua_pop(L_, 1);
    throw LuaError(status == LUA_ERRSYNTAX ? "syntax error: " + msg : msg, "");
  }
  call_chunk();
}

}  // namespace demlab::lua
