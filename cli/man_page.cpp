#include "cli/man_page.hpp"

#include <sstream>

#include "cli/exit_codes.hpp"

namespace demlab::cli {
namespace {

// roff: a backslash is written \e; a line starting with '.' or '\'' would be a request.
std::string roff(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::string l;
    for (char c : line) l += c == '\\' ? std::string("\\e") : std::string(1, c);
    if (!l.empty() && (l[0] == '.' || l[0] == '\'')) l = "\\&" + l;
    out += l + "\n";
  }
  return out;
}

}  // namespace

void write_man_page(std::ostream& os, const std::string& version, const std::string& overview,
                    const std::vector<ManSection>& commands) {
  os << ".TH DEMLAB 1 \"\" \"demlab " << version << "\" \"demlab manual\"\n";
  os << ".SH NAME\ndemlab \\- a virtual laboratory for bonded-particle DEM\n";
  os << ".SH SYNOPSIS\n.B demlab\n.I command\n[options]\n.br\n.B demlab\n.I command\n\\-\\-help\n.br\n"
        ".B demlab\n\\-\\-version\n";
  os << ".SH DESCRIPTION\n.nf\n" << roff(overview) << ".fi\n";
  os << ".SH COMMANDS\n";
  for (const ManSection& c : commands) {
    os << ".SS " << c.command << "\n" << roff(c.summary) << ".PP\n.nf\n" << roff(c.help) << ".fi\n";
  }
  os << ".SH EXIT STATUS\n";
  for (const auto& row : kExitCodeTable) os << ".TP\n.B " << row.code << "\n" << roff(row.meaning);
  os << ".SH ENVIRONMENT\n"
        ".TP\n.B DEMLAB_DATA_DIR\nthe folder holding lua/, tests_lab/ and materials/ (default: share/demlab beside "
        "an installed program, else the source tree it was built from)\n"
        ".TP\n.B DEMLAB_LUA_PATH\nthe protocol library folder (holding demlab/*.lua)\n"
        ".TP\n.B DEMLAB_MATERIALS\nthe materials folder\n"
        ".TP\n.B DEMLAB_THREADS\nengine threads when \\-\\-threads is 0\n"
        ".TP\n.B DEMLAB_LAW_PLUGINS\ncontact-law plugins to load (colon-separated .so paths)\n"
        ".TP\n.B SOURCE_DATE_EPOCH\npins the creation time stored in run files, for byte-identical reruns\n";
  os << ".SH FILES\n.TP\n.I share/demlab/tests_lab/*.lua\nthe shipped lab protocols\n"
        ".TP\n.I share/demlab/materials/*.json\nthe shipped materials and relation tables\n";
  os << ".SH SEE ALSO\nThe manual in docs/ of the source tree (docs/index.md).\n";
}

}  // namespace demlab::cli
