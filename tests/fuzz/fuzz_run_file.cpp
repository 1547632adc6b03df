// libFuzzer entry point: HDF5 run files (engine/io/run_file.hpp). HDF5 reads
// files, not memory, so each input is written to a new file name (HDF5 keeps
// a list of open files by name: a file it failed to close must not be met
// again under the same name) and removed after reading.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/io/run_file.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static unsigned long n = 0;
  const auto path = demlab::fuzz::scratch() / ("run_" + std::to_string(n++) + ".h5");
  demlab::fuzz::write_bytes(path, data, size);
  demlab::fuzz::expect_parse_or_input_error("run file", [&] { (void)demlab::read_run_file(path.string()); });
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
