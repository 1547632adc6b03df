// Broken bonds in snapshots: the run file stores them as
// /snapshots/<k>/broken/{i,j,mode,step}, checksummed like every dataset and
// checked on reading (rows, modes, steps); make_snapshot's companion
// add_broken_bonds turns the engine's record (by stable particle id) into the
// snapshot's rows.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>

#include "engine/core/error.hpp"
#include "engine/io/run_file.hpp"
#include "engine/io/snapshot.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

class SnapshotBondsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demlab_snapshot_bonds_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// Four discs in a row; bonds 0–1 (tension, step 40) and 2–3 (shear, step 75) broken.
RunRecord record_with_breaks() {
  RunRecord run;
  run.text["status"] = "complete";
  Snapshot s;
  s.dim = 2;
  s.step = 100;
  s.time = 1e-4;
  for (int i = 0; i < 4; ++i) {
    s.x.push_back(2e-3 * i);
    s.x.push_back(0.0);
    s.r.push_back(1e-3);
  }
  s.broken = {{0, 1, 0, 40}, {2, 3, 1, 75}};
  run.snapshots.push_back(s);
  s.broken.clear();  // a second snapshot with none: no group at all
  run.snapshots.push_back(s);
  return run;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST_F(SnapshotBondsTest, RoundTripKeepsPairsModesAndSteps) {
  const std::string p = path("run.h5");
  write_run_file(p, record_with_breaks());
  const RunRecord back = read_run_file(p);
  ASSERT_EQ(back.snapshots.size(), 2u);
  const auto& b = back.snapshots[0].broken;
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].i, 0);
  EXPECT_EQ(b[0].j, 1);
  EXPECT_EQ(b[0].mode, 0);
  EXPECT_EQ(b[0].step, 40);
  EXPECT_EQ(b[1].i, 2);
  EXPECT_EQ(b[1].j, 3);
  EXPECT_EQ(b[1].mode, 1);
  EXPECT_EQ(b[1].step, 75);
  EXPECT_TRUE(back.snapshots[1].broken.empty());

  // The layout readers outside demlab rely on, with Fletcher-32 on each column.
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  for (const char* col : {"i", "j", "mode", "step"}) {
    const std::string name = std::string("/snapshots/0/broken/") + col;
    hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    EXPECT_EQ(H5Sget_simple_extent_npoints(H5Dget_space(d)), 2) << name;
    hid_t dcpl = H5Dget_create_plist(d);
    unsigned flags = 0, config = 0;
    size_t nelmts = 0;
    EXPECT_EQ(H5Pget_filter2(dcpl, 0, &flags, &nelmts, nullptr, 0, nullptr, &config), H5Z_FILTER_FLETCHER32) << name;
    H5Pclose(dcpl);
    H5Dclose(d);
  }
  EXPECT_EQ(H5Lexists(f, "/snapshots/1/broken", H5P_DEFAULT), 0);
  H5Fclose(f);
}

TEST_F(SnapshotBondsTest, WriterRefusesRowsOutOfRangeAndUnknownModes) {
  RunRecord run = record_with_breaks();
  run.snapshots[0].broken[1].j = 4;  // only rows 0..3
  EXPECT_NE(message_of([&] { write_run_file(path("a.h5"), run); }).find("broken bond 1: particles 2, 4"),
            std::string::npos);
  run = record_with_breaks();
  run.snapshots[0].broken[0].mode = 2;
  EXPECT_NE(message_of([&] { write_run_file(path("b.h5"), run); }).find("mode 2"), std::string::npos);
  run = record_with_breaks();
  run.snapshots[0].broken[0].step = 101;  // after the snapshot
  EXPECT_NE(message_of([&] { write_run_file(path("c.h5"), run); }).find("step 101"), std::string::npos);
  EXPECT_FALSE(fs::exists(path("a.h5")) || fs::exists(path("b.h5")) || fs::exists(path("c.h5")));
}

// A value changed in the file (under valid checksums: HDF5 recomputes them on
// write) is refused with the dataset named, before anything uses it.
TEST_F(SnapshotBondsTest, ReaderRefusesAChangedModeNamingTheDataset) {
  const std::string p = path("run.h5");
  write_run_file(p, record_with_breaks());
  {
    hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, "/snapshots/0/broken/mode", H5P_DEFAULT);
    const double bad[2] = {0.0, 7.0};
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, bad);
    H5Dclose(d);
    H5Fclose(f);
  }
  const std::string msg = message_of([&] { read_run_file(p); });
  EXPECT_EQ(msg.rfind("damaged run file '" + p + "': ", 0), 0u) << msg;
  EXPECT_NE(msg.find("/snapshots/0/broken"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mode 7"), std::string::npos) << msg;
}

TEST_F(SnapshotBondsTest, ColumnsOfUnequalLengthAreRefused) {
  const std::string p = path("run.h5");
  write_run_file(p, record_with_breaks());
  {
    hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "/snapshots/0/broken/step", H5P_DEFAULT);
    const hsize_t one = 1;
    hid_t space = H5Screate_simple(1, &one, nullptr);
    hid_t d = H5Dcreate2(f, "/snapshots/0/broken/step", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const double v = 40;
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v);
    H5Dclose(d);
    H5Sclose(space);
    H5Fclose(f);
  }
  const std::string msg = message_of([&] { read_run_file(p); });
  EXPECT_NE(msg.find("'/snapshots/0/broken/step' has 1 values"), std::string::npos) << msg;
}

// The engine keeps stable ids; a snapshot names rows. After a re-ordering the
// rows follow the ids, and a bond of a removed particle is left out.
TEST(AddBrokenBonds, MapsStableIdsToTheSnapshotsRows) {
  ParticleStore<2> p;
  for (int i = 0; i < 5; ++i) p.add(Eigen::Vector2d(i, 0.0), 0.4, 0);  // ids 0..4
  p.permute({4, 2, 0, 3, 1});  // row k now holds the particle of old row order[k]
  ASSERT_EQ(p.id[0], 4);
  ASSERT_EQ(p.id[2], 0);
  p.compact({0, -1, 1, 2, 3});  // the particle of row 1 (id 2) leaves
  const std::vector<BrokenBond> rec = {{0, 4, 0, 10}, {1, 2, 1, 12}, {3, 1, 1, 15}};
  Snapshot s = make_snapshot(p, 20, 1.0);
  add_broken_bonds(s, p, rec);
  // rows now: id 4 -> 0, id 0 -> 1, id 3 -> 2, id 1 -> 3
  ASSERT_EQ(s.broken.size(), 2u);
  EXPECT_EQ(s.broken[0].i, 1);
  EXPECT_EQ(s.broken[0].j, 0);
  EXPECT_EQ(s.broken[0].mode, 0);
  EXPECT_EQ(s.broken[0].step, 10);
  EXPECT_EQ(s.broken[1].i, 2);
  EXPECT_EQ(s.broken[1].j, 3);
  EXPECT_EQ(s.broken[1].step, 15);
}

}  // namespace
}  // namespace demlab
