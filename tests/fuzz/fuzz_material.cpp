// libFuzzer entry point: material files (materials/material_file.hpp),
// parsed from the bytes as given.
#include <cstddef>
#include <cstdint>
#include <string>

#include "materials/laws/builtin_laws.hpp"
#include "materials/material_file.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  demlab::register_builtin_laws(demlab::law_registry());  // the material reader checks against the law schema
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  demlab::fuzz::expect_parse_or_input_error("material file", [&] { (void)demlab::parse_material(text, "fuzz.json"); });
  return 0;
}
