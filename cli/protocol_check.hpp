#pragma once
// --set names checked against a protocol's parameters before any work.
// A protocol declares its parameters when it runs (demlab.params, its first
// statement), so the only way to know them is to run it that far: the
// protocol is run in a separate Lua state, with its own record, and stopped
// at the first instruction after demlab.params returned (or at the first
// Simulation it creates, or after a small instruction budget, for protocols
// that declare nothing first; those are then left to the real run).
// Nothing of that run reaches the real one: same sandbox, no output files.
#include <map>
#include <string>

#include "lua/run_context.hpp"

namespace demlab::cli {

// Throws InputError for a --set name of `like.sets` that the protocol does not declare.
// `like`: the real run's context (sets, sandbox, material, seed).
void check_set_names(const std::string& protocol, const lua::RunContext& like);
// The same for a child `demlab run PROTOCOL --set ...` (calibrate, sweep): sandboxed, default material.
void check_set_names(const std::string& protocol, const std::map<std::string, std::string>& sets);
// The number the protocol's demlab.params gives parameter `name` with `sets`
// applied (e.g. its dim); NaN when it declares no such number before its work.
double declared_number(const std::string& protocol, const std::map<std::string, std::string>& sets,
                       const std::string& name);

}  // namespace demlab::cli
