// The experiment protocol tests_lab/experiments/compression_then_tension_2d.lua
// (docs/seed-comparison.md): one specimen first compressed to just past its
// peak, unloaded, then pulled. Its compression stage is the standard
// compression test on the same packing — the run with stop_fraction equal to
// the experiment's precompress reaches the same peak bit for bit (recording
// does not touch the state) — the unloading leaves the platens carrying
// under a thousandth of that peak, and the run file records the tension stage
// from there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args) { return test::exit_status(std::string(DEMLAB_BINARY) + " run " + args); }

TEST(CompressionThenTension, TheCompressionStageIsTheStandardTestAndTheTensionStageIsRecorded) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_ct_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string src = DEMLAB_SOURCE_DIR;
  const std::string common = " --set n=120 --set rows=40 --seed 2";
  ASSERT_EQ(run(src + "/tests_lab/experiments/compression_then_tension_2d.lua" + common + " --out " +
                (dir / "ct.h5").string() + " > " + (dir / "ct.log").string() + " 2>&1"),
            0)
      << "see " << (dir / "ct.log").string();
  ASSERT_EQ(run(src + "/tests_lab/uniaxial_compression_2d.lua" + common + " --set stop_fraction=0.99 --out " +
                (dir / "c.h5").string() + " > " + (dir / "c.log").string() + " 2>&1"),
            0)
      << "see " << (dir / "c.log").string();
  const RunRecord ct = read_run_file((dir / "ct.h5").string());
  const RunRecord c = read_run_file((dir / "c.h5").string());
  EXPECT_EQ(ct.text.at("test"), "tension");
  EXPECT_EQ(ct.number.at("meta.precompression_peak"), c.number.at("meta.peak"));
  EXPECT_LT(ct.number.at("meta.precompression_peak"), 0.0);
  EXPECT_GT(ct.number.at("meta.unload_steps"), 0.0);
  const std::vector<double>& sig = ct.series.at("stress_axial");
  ASSERT_GT(sig.size(), 5u);
  const double peak_c = std::abs(c.number.at("meta.peak"));
  // The tension stage starts unloaded (the platens left at 1e-3 of the peak; the body's own stress relaxes
  // within the ramp) and pulls: its largest stress is tensile.
  EXPECT_LT(std::abs(sig.front()), 0.05 * peak_c);
  EXPECT_GT(*std::max_element(sig.begin(), sig.end()), 0.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
