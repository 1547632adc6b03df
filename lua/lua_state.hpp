#pragma once
// The embedded Lua 5.4 state (RAII): standard libraries, the `demlab` module
// (lua/bind_*.cpp) and a package.path that finds the protocol library
// (lua/demlab/*.lua). Scripts run under lua_pcall with a traceback handler,
// as lua.c's docall/msghandler do, so an error reaches the caller as
// "script.lua:12: message" followed by the Lua stack traceback.
#include <stdexcept>
#include <string>

struct lua_State;

namespace demlab::lua {

struct RunContext;

// A protocol failed: message() is "script:line: what", traceback() the Lua stack.
class LuaError : public std::runtime_error {
 public:
  LuaError(const std::string& message, const std::string& traceback)
      : std::runtime_error(message), traceback_(traceback) {}
  const std::string& traceback() const { return traceback_; }

 private:
  std::string traceback_;
};

// Where the protocol library lives: $DEMLAB_LUA_PATH if set, else the source tree's lua/.
std::string library_dir();
// Where material files are looked up by name: $DEMLAB_MATERIALS if set, else the source tree's materials/.
std::string materials_dir();

class LuaState {
 public:
  // ctx may be null: then the state owns a private context (records are dropped).
  explicit LuaState(RunContext* ctx = nullptr);
  ~LuaState();
  LuaState(const LuaState&) = delete;
  LuaState& operator=(const LuaState&) = delete;

  lua_State* get() { return L_; }
  RunContext& context() { return *ctx_; }
  void add_package_path(const std::string& dir);  // dir/?.lua and dir/?/init.lua, searched first

  // Throws LuaError (syntax error, runtime error with traceback) or
  // InputError (file missing or unreadable).
  void run_file(const std::string& path);
  void run_string(const std::string& code, const std::string& chunk_name);

 private:
  void call_chunk();
  lua_State* L_ = nullptr;
  RunContext* ctx_ = nullptr;
  RunContext* owned_ = nullptr;
};

// The material file --material names ("" for none or "default"); throws
// InputError as demlab.material does when there is none.
std::string material_path(const std::string& spec);

// Opens the `demlab` module (require "demlab", also the global `demlab`).
void open_demlab(lua_State* L, RunContext* ctx);

}  // namespace demlab::lua
