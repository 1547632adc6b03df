// demlab laws [NAME...]: each registered contact law's schema, as the
// material reader, the protocol library and the studies use it.
#include <iostream>
#include <string>
#include <vector>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"

namespace demlab::cli {

int cmd_laws(int argc, char** argv) {
  std::vector<std::string> names;
  CommandLine cl("laws",
                 "demlab laws [NAME...]\n\n"
                 "Prints each contact law's parameters: name [unit], bounds, default,\n"
                 "meaning, kind and how it scales with the mean particle radius R\n"
                 "(eq. 58-63), and the dimensionless groups studies vary. Without a\n"
                 "name: every registered law (the built-in ones, then any loaded from\n"
                 "DEMLAB_LAW_PLUGINS, a ':'-separated list of shared libraries).");
  cl.positional("law", &names, -1);
  if (!cl.parse(argc, argv)) return 0;
  if (names.empty()) {
    for (const LawInfo& row : law_registry().rows()) std::cout << describe(*row.schema) << "\n";
    return 0;
  }
  for (const std::string& name : names) std::cout << describe(law_schema(name)) << "\n";
  return 0;
}

}  // namespace demlab::cli
