#pragma once
// The built-in contact laws, one row each. A new law is one file in this
// folder plus one row in builtin_laws.cpp.
#include "engine/laws/registry.hpp"

namespace demlab {

void register_builtin_laws(LawRegistry& registry);

}  // namespace demlab
