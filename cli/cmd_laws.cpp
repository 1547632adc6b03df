// demlab laws [NAME...]: each registered contact law's schema, as the
// material reader, the protocol library and the studies use it.
#include <iostream>
#include <string>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"

namespace demlab::cli {

int cmd_laws(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::cout << "demlab laws [NAME...]\n\nPrints each contact law's parameters: name [unit], bounds, default,\n"
                   "meaning, kind and how it scales with the mean particle radius R\n"
                   "(eq. 58-63), and the dimensionless groups studies vary. Without a\n"
                   "name: every registered law (the built-in ones, then any loaded from\n"
                   "DEMLAB_LAW_PLUGINS, a ':'-separated list of shared libraries).\n";
      return 0;
    }
    if (!a.empty() && a[0] == '-') input_error("laws: unknown option '", a, "' (see demlab laws --help)");
  }
  if (argc <= 1) {
    for (const LawInfo& row : law_registry().rows()) std::cout << describe(*row.schema) << "\n";
    return 0;
  }
  for (int k = 1; k < argc; ++k) std::cout << describe(law_schema(argv[k])) << "\n";
  return 0;
}

}  // namespace demlab::cli
