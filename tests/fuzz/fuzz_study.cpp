// libFuzzer entry point: study files (study/study_file.hpp). The reader takes
// a path (it runs the file as a Lua chunk and resolves paths against its
// folder), so each input is written to a file in a scratch folder that also
// holds two protocols (p.lua, q.lua) and a material (m.json) for the inputs
// to name.
#include <cstddef>
#include <cstdint>
#include <string>

#include "materials/laws/builtin_laws.hpp"
#include "study/study_file.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  demlab::register_builtin_laws(demlab::law_registry());
  namespace fs = std::filesystem;
  const fs::path& d = demlab::fuzz::scratch();
  for (const char* p : {"p.lua", "q.lua"}) std::ofstream(d / p) << "-- protocol\n";
  std::ofstream(d / "m.json") << "{}\n";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = demlab::fuzz::scratch() / "study.lua";
  demlab::fuzz::write_bytes(path, data, size);
  demlab::fuzz::expect_parse_or_input_error("study file", [&] { (void)demlab::read_study_file(path.string()); });
  return 0;
}
