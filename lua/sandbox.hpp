#pragma once
// The protocol sandbox (on unless `demlab run --unsafe-lua`). Protocols and
// material files travel between people, so a protocol gets the Lua base,
// string, table, math and utf8 libraries and the demlab API, and nothing
// that reaches the machine:
//   - no io, os, debug or coroutine library; no dofile or loadfile; load()
//     takes text chunks only (a binary chunk can crash the interpreter);
//   - require finds Lua modules in the protocol library and the protocol's
//     own folder only: no C modules (package.loadlib and the C searchers are
//     gone) and package.path is not consulted;
//   - the demlab functions that read files (demlab.material, demlab.read_run,
//     sim:read_particles) take paths inside the protocol's folder, the
//     materials folder, the protocol library or the output folders only.
// A protocol that tries any of these is stopped with an error naming the call.
// interrupt_requested() is set by SIGINT or SIGTERM (cli/cmd_run.cpp); a count hook
// turns it into a Lua error between any two VM instructions, so a runaway
// loop in a protocol can be stopped.
#include <atomic>
#include <string>
#include <vector>

struct lua_State;

namespace demlab::lua {

struct RunContext;

// Opens the safe libraries and installs the restricted require.
void open_sandboxed_libs(lua_State* L);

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
