#pragma once
// `demlab --man`: the manual page demlab(1), made from the same help texts
// the commands print (each command's --help, captured), so the two never
// disagree. CMake writes it to build/demlab.1 and installs it.
#include <ostream>
#include <string>
#include <vector>

namespace demlab::cli {

struct ManSection {
  std::string command;  // "run", "calibrate", ...
  std::string summary;  // the one line of `demlab --help`
  std::string help;     // what `demlab COMMAND --help` prints
};

// Writes the page in man(7) roff: NAME, SYNOPSIS, DESCRIPTION (the overview
// given), COMMANDS (one subsection per command, its help verbatim), EXIT
// STATUS, ENVIRONMENT, FILES.
void write_man_page(std::ostream& os, const std::string& version, const std::string& overview,
                    const std::vector<ManSection>& commands);

}  // namespace demlab::cli
