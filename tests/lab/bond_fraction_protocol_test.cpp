// The protocol library's bond_fraction (docs/protocol-library.md): the same
// seed and packing bond a share of the pairs the full run bonds, binomial
// about the fraction, and the run records it; a fraction outside (0, 1] is
// refused before the compaction, naming the parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args) { return test::exit_status(std::string(DEMLAB_BINARY) + " run " + args); }

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(BondFractionProtocol, AShareOfTheFullRunsBondsIsMadeAndRecorded) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_bf_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string protocol = std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_2d.lua";
  const std::string common = " --set n=200 --set rows=20 --set stop_fraction=0.9 --seed 3";
  for (const char* f : {"1", "0.6"})
    ASSERT_EQ(run(protocol + common + " --set bond_fraction=" + f + " --out " + (dir / (std::string(f) + ".h5")).string() +
                  " > " + (dir / (std::string(f) + ".log")).string() + " 2>&1"),
              0)
        << "see " << (dir / (std::string(f) + ".log")).string();
  const RunRecord all = read_run_file((dir / "1.h5").string());
  const RunRecord part = read_run_file((dir / "0.6.h5").string());
  EXPECT_EQ(all.number_attr("meta.bond_fraction"), 1.0);
  EXPECT_EQ(part.number_attr("meta.bond_fraction"), 0.6);
  EXPECT_EQ(all.number_attr("meta.porosity"), part.number_attr("meta.porosity"));  // the same packing
  const double n = all.number_attr("meta.bonds_created"), made = part.number_attr("meta.bonds_created");
  EXPECT_NEAR(made, 0.6 * n, 4 * std::sqrt(n * 0.6 * 0.4)) << "of " << n;

  for (const char* bad : {"0", "1.5"}) {
    const fs::path log = dir / (std::string("bad_") + bad + ".log");
    EXPECT_NE(run(protocol + common + " --set bond_fraction=" + bad + " --out " + (dir / "bad.h5").string() + " > " +
                  log.string() + " 2>&1"),
              0);
    const std::string text = text_of(log);
    EXPECT_NE(text.find(std::string("bond_fraction = ") + bad + ", expected a number in (0, 1]"), std::string::npos) << text;
    EXPECT_EQ(text.find("[compaction]"), std::string::npos) << "refused after work began:\n" << text;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
