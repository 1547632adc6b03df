// The inputs the fuzz targets (tests/fuzz) once failed on, replayed in the
// normal build: tests/fuzz/regressions/<target>/ holds each one as found.
// Every one must now parse or end in an InputError naming the file, as the
// fuzz contract says; the fuzz build replays them under the sanitizers too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/io/run_file.hpp"
#include "materials/material_file.hpp"
#include "study/study_file.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> findings(const std::string& target) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(DEMLAB_SOURCE_DIR) / "tests/fuzz/regressions" / target;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A copy of the input beside the study fixtures (the inputs name p.lua, q.lua, m.json), under a name of its own.
fs::path staged(const fs::path& input, const std::string& ext) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_fuzz_findings_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* p : {"p.lua", "q.lua"}) std::ofstream(dir / p) << "-- protocol\n";
  std::ofstream(dir / "m.json") << "{}\n";
  const fs::path out = dir / (input.filename().string() + ext);
  std::ofstream(out, std::ios::binary) << bytes_of(input);
  return out;
}

template <class F>
void parses_or_names(const fs::path& file, F&& parse) {
  SCOPED_TRACE(file.string());
  try {
    parse();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << typeid(e).name() << " instead of InputError: " << e.what();
  }
}

TEST(FuzzFindings, MaterialFiles) {
  for (const auto& f : findings("material")) {
    const fs::path s = staged(f, ".json");
    parses_or_names(s, [&] { read_material_file(s.string()); });
  }
}

TEST(FuzzFindings, StudyFiles) {
  for (const auto& f : findings("study")) {
    const fs::path s = staged(f, ".lua");
    parses_or_names(s, [&] { read_study_file(s.string()); });
  }
}

TEST(FuzzFindings, RunFiles) {
  for (const auto& f : findings("run_file")) {
    const fs::path s = staged(f, ".h5");
    parses_or_names(s, [&] { read_run_file(s.string()); });
  }
}

}  // namespace
}  // namespace demlab
