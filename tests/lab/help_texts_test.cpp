// Every command's --help, read as a user reads it: one heading style
// ("Usage: demlab <command> …" first, then capitalised headings ending in
// ':' after a blank line), every option the command's parser takes listed
// (the lists below are read off cli/cmd_*.cpp, and --version and --man at the
// top level), defaults as one would type them (no 0.029999999999999999),
// and --jobs defaulting alike wherever it exists.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

// stdout and stderr of `demlab ARGS`, and its exit status.
std::pair<std::string, int> run(const std::string& args) {
  const std::string cmd = std::string(DEMLAB_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

const std::map<std::string, std::vector<std::string>> kOptions = {
    {"demo", {"--help", "--dim", "--out", "--set", "--max-tests", "--seeds", "--seed", "--jobs", "--tol-E", "--tol-nu",
              "--tol-sigma", "--compression", "--tension", "--relations", "--extension", "--quiet"}},
    {"calibrate", {"--help", "--dim", "--out", "--set", "--max-tests", "--seeds", "--seed", "--jobs", "--tol-E",
                   "--tol-nu", "--tol-sigma", "--compression", "--tension", "--relations", "--extension", "--quiet"}},
    {"run", {"--help", "--material", "--set", "--out", "--vtk", "--seed", "--threads", "--unsafe-lua",
             "--checkpoint-every", "--checkpoint", "--keep-checkpoint", "--restart"}},
    {"report", {"--help", "--kind", "--out", "--against", "--label", "--label-against", "--window", "--min-r2", "--width",
                "--height"}},
    {"estimate", {"--help", "--E", "--nu", "--sigma-c", "--sigma-t", "--dim", "--relations", "--law", "--extension",
                  "--radius", "--density", "--name", "--out"}},
    {"sweep", {"--help", "--out", "--material", "--set", "--jobs", "--dim", "--quiet", "--no-report"}},
    {"regress", {"--help", "--out", "--junit", "--jobs", "--quick", "--case", "--update", "--message", "--by", "--list",
                 "--quiet"}},
    {"bench", {"--help", "--vs", "--case", "--steps", "--particles", "--repeat", "--threads", "--seed", "--dump"}},
    {"laws", {"--help"}},
    {"export", {"--help", "--csv"}},
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A heading: a line at column 0 ending in ':'. One style: capitalised, after a blank line.
void expect_one_heading_style(const std::string& what, const std::string& text) {
  const std::vector<std::string> lines = lines_of(text);
  const std::regex heading("[A-Z][a-z]+( [a-z]+)*( \\(.*\\))?:");
  int headings = 0;
  for (size_t k = 0; k < lines.size(); ++k) {
    const std::string& l = lines[k];
    if (l.empty() || l[0] == ' ' || l.back() != ':') continue;
    ++headings;
    EXPECT_TRUE(std::regex_match(l, heading)) << what << ": heading '" << l << "' is not 'Capitalised words:'";
    EXPECT_TRUE(k > 0 && lines[k - 1].empty()) << what << ": heading '" << l << "' does not follow a blank line";
  }
  EXPECT_GE(headings, 1) << what << " has no 'Options:' section:\n" << text;
  EXPECT_THAT(text, ::testing::HasSubstr("\nOptions:\n")) << what;
}

// Defaults as typed: no default printed with more digits than anyone types.
void expect_defaults_as_typed(const std::string& what, const std::string& text) {
  const std::regex long_number("\\(=-?[0-9]*\\.[0-9]{7,}");
  EXPECT_FALSE(std::regex_search(text, long_number)) << what << ":\n" << text;
}

TEST(HelpTexts, EveryCommandInOneStyleWithEveryOptionListed) {
  std::set<std::string> jobs_defaults;
  for (const auto& [command, options] : kOptions) {
    const auto [text, code] = run(command + " --help");
    EXPECT_EQ(code, 0) << command;
    EXPECT_EQ(text.rfind("Usage: demlab " + command, 0), 0u) << command << " --help does not start with its usage:\n" << text;
    expect_one_heading_style(command, text);
    expect_defaults_as_typed(command, text);
    for (const std::string& o : options)
      EXPECT_THAT(text, ::testing::ContainsRegex("(\\[ |[^-])" + o + "( |\\]|$)")) << command << " --help lacks " << o;
    std::smatch m;
    if (std::regex_search(text, m, std::regex("--jobs \\] arg \\(=([0-9]+)\\) +([^\n]*)"))) {
      jobs_defaults.insert(m[1]);
      EXPECT_THAT(text, ::testing::HasSubstr("(default: the local cores")) << command;
    }
  }
  EXPECT_EQ(jobs_defaults.size(), 1u) << "--jobs defaults differ between commands";
}

TEST(HelpTexts, TheTopLevelListsItsOwnOptionsAndEveryCommand) {
  const auto [text, code] = run("--help");
  EXPECT_EQ(code, 0);
  expect_one_heading_style("demlab --help", text);
  for (const char* o : {"--help", "--version", "--man"}) EXPECT_THAT(text, ::testing::HasSubstr(o));
  const size_t options = text.find("\nOptions:\n");
  ASSERT_NE(options, std::string::npos);
  EXPECT_NE(text.find("\n  --version ", options), std::string::npos) << "--version is not among the options:\n" << text;
  for (const auto& [command, options] : kOptions) EXPECT_THAT(text, ::testing::HasSubstr("\n  " + command + " "));
  // bench --vs has its own help in the same style.
  const auto [vs, vs_code] = run("bench --vs --help");
  EXPECT_EQ(vs_code, 0);
  EXPECT_EQ(vs.rfind("Usage: demlab bench --vs", 0), 0u) << vs;
  expect_one_heading_style("bench --vs", vs);
}

TEST(HelpTexts, AMissingMaterialIsNamedAsTyped) {
  const std::string protocol = std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_2d.lua";
  for (const std::string command : {"run " + protocol + " --material", std::string("calibrate")}) {
    const auto [text, code] = run(command + " nosuch.json --out " + ::testing::TempDir() + "nosuch_out");
    EXPECT_EQ(code, 2) << command << ": " << text;
    EXPECT_THAT(text, ::testing::HasSubstr("material file 'nosuch.json': not found")) << command;
    EXPECT_THAT(text, ::testing::Not(::testing::HasSubstr("nosuch.json.json"))) << command;
  }
}

}  // namespace
