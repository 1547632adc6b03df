// Run files a person may hand over damaged: truncated at 40 lengths (each
// must be refused with an InputError naming the file) and with random bytes
// flipped in 60 copies (each must be refused cleanly or still read). No
// crash, no other exception. Before run files used the 1.10 format
// (checksummed metadata), a flipped object-header byte crashed libhdf5
// 1.10.8 in H5Fclose. tests/reports/run_file_corruption_test.cpp holds the
// stronger claim: a copy still read holds exactly what was written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "engine/core/error.hpp"
#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("demlab_badrun_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

TEST(DamagedRunFiles, RefusedCleanly) {
  const fs::path dir = scratch();
  const std::string bytes = test::small_run_file(dir / "good.h5");
  ASSERT_GT(bytes.size(), 1000u);
  
  int k = 0, truncated = 0;
  for (size_t cut = 0; cut < bytes.size() * 9 / 10; cut += bytes.size() / 40) {
    const fs::path f = dir / ("run_" + std::to_string(k++) + ".h5");
    write(f, bytes.substr(0, cut));
    ++truncated;
    try {
      read_run_file(f.string());
      ADD_FAILURE() << "truncated at " << cut << " of " << bytes.size() << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "truncated at " << cut << ": " << typeid(e).name() << " instead of InputError: " << e.what();
    }
  }
  // Byte flips: a flip may land in unused space and leave a readable file, so
  // these only must not crash or throw anything but InputError.
  std::mt19937_64 rng(5);
  int flips = 0, read_anyway = 0;
  for (int g = 0; g < 60; ++g) {
    const std::string b = test::flip_bytes(bytes, rng);
    const fs::path f = dir / ("flip_" + std::to_string(g) + ".h5");
    write(f, b);
    ++flips;
    try {
      read_run_file(f.string());
      ++read_anyway;
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "byte flips " << g << ": " << typeid(e).name() << " instead of InputError: " << e.what();
    }
  }
  std::printf("run files: %d byte-flipped files, %d still readable, none crashed\n", flips, read_anyway);
  std::printf("run files: %d truncated files refused\n", truncated);
  EXPECT_GE(truncated, 30);
}


}  // namespace
}  // namespace demlab
