#pragma once
// The one Lua sandbox, for protocols (on unless `demlab run --unsafe-lua`)
// and for study files. Both travel between people, so a sandboxed chunk gets
// the Lua base, string, table and math libraries and nothing that reaches
// the machine:
//   - no io, os or debug library (stand-ins that refuse every field), no
//     coroutine library; no dofile or loadfile; load() takes text chunks only
//     (a binary chunk can crash the interpreter);
//   - require finds Lua modules in the protocol library and the protocol's
//     own folder only: no C modules (package.loadlib and the C searchers are
//     gone) and package.path is not consulted;
//   - the demlab functions that read files (demlab.material, demlab.read_run,
//     sim:read_particles) take paths inside the protocol's folder, the
//     materials folder, the protocol library or the output folders only.
// SandboxRules say what else each may see: a protocol also has utf8, load,
// collectgarbage and require; a study file, a declaration, none of them, and
// it runs under a budget of instructions and memory (BudgetedState). A chunk
// that tries a refused call is stopped with an error naming the call at its
// script line ("study.lua:3: os.execute is not allowed in a study file (the sandbox)").
// interrupt_requested() is set by SIGINT or SIGTERM (cli/cmd_run.cpp); a count hook
// turns it into a Lua error between any two VM instructions, so a runaway
// loop in a protocol can be stopped.
#include <atomic>
#include <cstddef>
#include <string>
#include <vector>

struct lua_State;
struct lua_Debug;

namespace demlab::lua {

struct RunContext;

struct SandboxRules {
  const char* who;     // names the chunk in a refusal: "a protocol"
  const char* remedy;  // ends a refusal: how to allow the call, or ""
  bool modules;        // package and the restricted require (else require is refused)
  bool load;           // load() of text chunks (else refused)
  bool utf8;           // the utf8 library
  bool collectgarbage;  // (else refused)
};
inline constexpr SandboxRules kProtocolSandbox{"a protocol", "; run with --unsafe-lua to allow it",
                                               true, true, true, true};
inline constexpr SandboxRules kStudyFileSandbox{"a study file", "", false, false, false, false};

// Opens the libraries `rules` allow and the refusing stand-ins for the rest.
// `rules` must outlive the state (one of the constants above).
void open_sandboxed_libs(lua_State* L, const SandboxRules& rules = kProtocolSandbox);

// A sandboxed state whose chunks run under a budget: a runaway loop or a huge
// string ends in an error naming the file instead of a hung sweep or an
// exhausted machine.
struct Budget {
  long instructions;     // at most, per chunk run
  std::size_t memory;    // bytes the state may hold while a chunk runs
  const char* runaway;   // the hint when instructions run out: "a study file declares a table"
};

class BudgetedState {
 public:
  BudgetedState(const SandboxRules& rules, Budget budget);
  ~BudgetedState();
  BudgetedState(const BudgetedState&) = delete;
  BudgetedState& operator=(const BudgetedState&) = delete;
  lua_State* get() { return L_; }

  // Runs the chunk on the stack top (no arguments, one result) under the
  // budget: false with the message on the stack on failure. Outside this
  // call there is no limit: the result is read outside any protected call,
  // where a Lua memory error would abort.
  bool pcall_limited();

 private:
  static void* alloc(void* ud, void* ptr, std::size_t osize, std::size_t nsize);
  static void count_hook(lua_State* L, lua_Debug*);

  Budget budget_;
  bool limited_ = false;
  std::size_t used_ = 0;
  long instructions_ = 0;
  lua_State* L_ = nullptr;
};

// The path, if the run may read it; otherwise InputError naming `what`, the
// path and the folders allowed. No check when the context is unsandboxed or
// names no folders (library use, tests).
std::string checked_read_path(const RunContext& ctx, const std::string& path, const std::string& what);

// SIGINT during a run: the Lua hook raises "interrupted" at the next instruction count.
std::atomic<bool>& interrupt_requested();
std::atomic<int>& interrupt_signal();   // the signal that set it (SIGINT or SIGTERM)
const char* interrupt_signal_name();    // "SIGINT", "SIGTERM"
void install_interrupt_hook(lua_State* L);
// With checkpointing on, the hook lets the protocol run on (a few million
// instructions at most) to its next engine call, which writes a checkpoint
// and stops; a protocol that makes none is stopped without one.
std::atomic<bool>& interrupt_deferred();

}  // namespace demlab::lua
