// Seeing the specimen, end to end on the 2D compression protocol (100 discs):
//   - with no snapshots asked, the run file holds the start, the peak and the
//     end, and --vtk writes those three and says so; the peak snapshot is the
//     record row of the largest |σ| (its time since loading began is that
//     row's time), and the last one holds every broken bond, by mode, that
//     the series counted;
//   - --set snapshots=4 gives 4 snapshots spread over the test as it ran,
//     plus the start and the end;
//   - demlab report draws specimen.png and index.md links it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("demlab_specimen_lab_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string protocol() { return std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/uniaxial_compression_2d.lua"; }

int count_vtu(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".vtu";
  return n;
}

// One run with the defaults and --vtk, shared by the tests below.
struct DefaultRun {
  int code = -1;
  std::string out;
  fs::path h5, vtk;
};
const DefaultRun& default_run() {
  static const DefaultRun run = [] {
    DefaultRun r;
    r.h5 = scratch() / "c.h5";
    r.vtk = scratch() / "vtk";
    std::tie(r.code, r.out) = test::shell(std::string(DEMLAB_BINARY) + " run " + protocol() + " --set n=100 --out " +
                                          r.h5.string() + " --vtk " + r.vtk.string());
    return r;
  }();
  return run;
}

TEST(SpecimenSnapshots, VtkWithoutSnapshotsAskedWritesStartPeakAndEnd) {
  const DefaultRun& r = default_run();
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(count_vtu(r.vtk), 3);
  EXPECT_TRUE(fs::exists(r.vtk / "uniaxial_compression_2d.pvd"));
  EXPECT_NE(r.out.find("wrote 3 VTK snapshot(s)"), std::string::npos) << r.out;

  const RunRecord run = read_run_file(r.h5.string());
  ASSERT_EQ(run.snapshots.size(), 3u);
  const Snapshot &start = run.snapshots[0], &peak = run.snapshots[1], &end = run.snapshots[2];
  EXPECT_LT(start.step, peak.step);
  EXPECT_LT(peak.step, end.step);
  // The peak: the row of the largest |σ|; series time counts from the start of loading.
  const auto& sigma = run.column("stress_axial");
  const auto& time = run.column("time");
  std::size_t k = 0;
  for (std::size_t i = 0; i < sigma.size(); ++i)
    if (std::abs(sigma[i]) > std::abs(sigma[k])) k = i;
  EXPECT_NEAR(peak.time - start.time, time[k], 1e-9 * time[k]);
  // The end holds every broken bond the series counted, by mode, all by then.
  const double tension = run.column("broken_tension").back(), shear = run.column("broken_shear").back();
  ASSERT_GT(tension + shear, 0) << "the test must break bonds for this check";
  long t = 0, s = 0;
  for (const SnapshotBond& b : end.broken) {
    (b.mode == 0 ? t : s) += 1;
    EXPECT_LE(b.step, end.step);
    EXPECT_GT(b.step, start.step);  // none broke before loading
  }
  EXPECT_EQ(t, static_cast<long>(tension));
  EXPECT_EQ(s, static_cast<long>(shear));
  EXPECT_TRUE(start.broken.empty());
  // The VTK of the end holds them as line cells.
  std::ifstream f(r.vtk / "uniaxial_compression_2d_000002.vtu");
  const std::string vtu((std::istreambuf_iterator<char>(f)), {});
  EXPECT_NE(vtu.find("Name=\"bond_mode\""), std::string::npos);
}

TEST(SpecimenSnapshots, FourSnapshotsSpreadOverTheTestAsItRan) {
  const fs::path h5 = scratch() / "c4.h5", vtk = scratch() / "vtk4";
  const auto [code, out] = test::shell(std::string(DEMLAB_BINARY) + " run " + protocol() +
                                       " --set n=100 --set snapshots=4 --out " + h5.string() + " --vtk " + vtk.string());
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(count_vtu(vtk), 6);
  const RunRecord run = read_run_file(h5.string());
  ASSERT_EQ(run.snapshots.size(), 6u);
  const double t0 = run.snapshots.front().time, t_end = run.snapshots.back().time;
  for (std::size_t k = 1; k < run.snapshots.size(); ++k)
    EXPECT_LT(run.snapshots[k - 1].step, run.snapshots[k].step) << k;
  // Spread over the test as it ran (it ends far before eq. 75's duration for
  // this material): the first within the first half, the last in the second.
  const double first = (run.snapshots[1].time - t0) / (t_end - t0);
  const double last = (run.snapshots[4].time - t0) / (t_end - t0);
  EXPECT_LT(first, 0.5);
  EXPECT_GT(last, 0.5);
  EXPECT_LT(last, 1.0);
}

TEST(SpecimenSnapshots, RunReportDrawsTheSpecimen) {
  const DefaultRun& r = default_run();
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path rep = scratch() / "report";
  const auto [code, out] = test::shell(std::string(DEMLAB_BINARY) + " report " + r.h5.string() + " --out " + rep.string());
  ASSERT_EQ(code, 0) << out;
  EXPECT_TRUE(fs::exists(rep / "specimen.png"));
  EXPECT_TRUE(fs::exists(rep / "specimen.gp"));
  std::ifstream md(rep / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("](specimen.png)"), std::string::npos) << text;
  EXPECT_NE(text.find("red in tension"), std::string::npos) << text;
}

}  // namespace
}  // namespace demlab
