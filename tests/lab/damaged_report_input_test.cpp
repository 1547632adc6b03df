// `demlab report` on run files a person may hand over damaged: 20 copies of
// a small run file with 8 random bytes each flipped (those of the unit test
// DamagedRunFiles, seed 5). What the user sees must be demlab's message and
// nothing else: a refused file is named, with exit status 2, and libhdf5's
// own clean-up at exit prints nothing. (Before skip_hdf5_exit_cleanup, a
// copy whose open succeeded and whose close failed ended every such run with
// "HDF5: infinite loop closing library" and a line of interface names: the
// first copy here does.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "tests/support/file_support.hpp"
#include "tests/support/small_runs.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

TEST(DamagedReportInput, RefusedWithDemlabsMessageOnly) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_badreport_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bytes = test::small_run_file(dir / "good.h5");
  ASSERT_GT(bytes.size(), 1000u);

  std::mt19937_64 rng(5);
  int refused = 0;
  for (int g = 0; g < 20; ++g) {
    const std::string b = test::flip_bytes(bytes, rng);
    const fs::path f = dir / ("flip_" + std::to_string(g) + ".h5");
    std::ofstream(f, std::ios::binary) << b;
    const auto [code, out] =
        test::shell(std::string(DEMLAB_BINARY) + " report " + f.string() + " --out " + (dir / ("rep_" + std::to_string(g))).string());
    SCOPED_TRACE(f.filename().string() + ":\n" + out);
    EXPECT_EQ(out.find("HDF5: infinite loop"), std::string::npos);
    EXPECT_EQ(out.find("HDF5-DIAG"), std::string::npos);  // the library's own error stack
    // A synthetic run has no protocol a report knows: every copy, readable
    // or not, ends with "no usable run" and names the file.
    EXPECT_EQ(code, 2);
    EXPECT_NE(out.find(f.string()), std::string::npos);
    if (out.find("run file '" + f.string() + "'") != std::string::npos) ++refused;
  }
  std::printf("demlab report: %d of 20 byte-flipped run files refused as damaged\n", refused);
  EXPECT_GE(refused, 5);
  fs::remove_all(dir);
}

// A sweep's folder with one damaged file among good ones: the report is made
// of the others and names the damaged one ("damaged run file 'FILE': ...").
TEST(DamagedReportInput, FolderWithOneDamagedFileReportsTheOthers) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_badfolder_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "runs");
  for (int k = 0; k < 3; ++k) {
    RunRecord r = test::small_uniaxial_run(2);
    r.set_param("kt", 5e9 * (1 + 0.2 * k));  // a relations report of runs that vary a micro parameter
    write_run_file((dir / "runs" / ("run_" + std::to_string(k) + ".h5")).string(), r);
  }
  const fs::path bad = dir / "runs" / "run_1.h5";
  {
    std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(bad) / 2));
    f.write("\xff\xff\xff\xff", 4);  // into the series data: Fletcher-32 refuses the chunk
  }
  const auto [code, out] = test::shell(std::string(DEMLAB_BINARY) + " report " + (dir / "runs").string() + " --out " +
                                       (dir / "report").string());
  SCOPED_TRACE(out);
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("skipped " + bad.string() + ": damaged run file '" + bad.string() + "'"), std::string::npos);
  EXPECT_NE(out.find("report of 2 run(s), 1 input(s) skipped"), std::string::npos);
  EXPECT_NE(out.find("Fletcher32"), std::string::npos);  // what HDF5 found, in demlab's sentence
  EXPECT_EQ(out.find("HDF5-DIAG"), std::string::npos);
  EXPECT_EQ(out.find("HDF5: infinite loop"), std::string::npos);
  fs::remove_all(dir);
}

// One damaged file alone: nothing to report, exit 2, the file named.
TEST(DamagedReportInput, ALoneDamagedFileIsExit2) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_badone_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path f = dir / "run.h5";
  write_run_file(f.string(), test::small_uniaxial_run(3));
  fs::resize_file(f, fs::file_size(f) - 100);
  const auto [code, out] = test::shell(std::string(DEMLAB_BINARY) + " report " + f.string() + " --out " + (dir / "r").string());
  SCOPED_TRACE(out);
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("damaged run file '" + f.string() + "'"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
