// The run file is the contract between the protocol runs and every later
// stage, so these tests hold it to its word: everything written reads back
// bit for bit, a finished write leaves exactly one file, a failed one leaves
// none, and every kind of bad file stops with a message that names it.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>

#include "engine/core/error.hpp"
#include "engine/core/particle_store.hpp"
#include "engine/io/run_file.hpp"
#include "engine/io/snapshot.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

class RunFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("demlab_run_file_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// The message of the InputError that f throws; fails the test if none.
template <class F>
std::string input_error_message(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError, nothing thrown";
  return {};
}

Snapshot make_snap(int dim, int n, long step, double time, bool with_v, bool with_fields) {
  Snapshot s;
  s.dim = dim;
  s.step = step;
  s.time = time;
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < dim; ++d) {
      s.x.push_back(0.1 * i + 0.01 * d + 1e-17 * step);
      if (with_v) s.v.push_back(-1.5 * i + d + 1.0 / 3.0);
    }
    s.r.push_back(1e-3 * (1 + i % 3) + std::sqrt(2.0) * 1e-9);
  }
  if (with_fields) {
    for (int i = 0; i < n; ++i) {
      s.fields["temperature"].push_back(293.15 + i);
      s.fields["wear"].push_back(i * 1e-12);
    }
  }
  return s;
}

RunRecord full_record() {
  RunRecord run;
  run.text["status"] = "complete";
  run.text["error"] = "";
  run.text["program_version"] = "0.1.0";
  run.text["git_revision"] = "abcdef123456";
  run.text["created"] = "2026-12-13T01:13:48Z";
  run.text["protocol"] = "uniaxial_compression_2d";
  // A realistic protocol source is tens of kilobytes, with newlines, quotes
  // and non-ASCII text; attributes have size limits that this must not hit.
  std::string source = "-- σc test, ε̇ = 1e-4 \"quoted\"\nlocal t = {}\n";
  while (source.size() < 200000) source += "t[#t + 1] = math.sin(#t) -- padding line\n";
  run.text["protocol_source"] = source;
  run.text["test"] = "compression";
  run.text["material"] = "granite";
  run.text["law"] = "cimne_bonded";
  run.text["text.note"] = "a, b; c\td";
  run.number["dim"] = 2;
  run.number["seed"] = 12345;
  run.number["param.knc"] = 1.25e10;
  run.number["param.mu"] = 0.5;
  run.number["meta.dt"] = 1.0 / 3.0 * 1e-7;
  run.number["meta.porosity"] = -0.0;
  run.number["meta.huge"] = std::numeric_limits<double>::max();
  run.number["meta.tiny"] = std::numeric_limits<double>::denorm_min();
  run.number["meta.nan"] = std::numeric_limits<double>::quiet_NaN();
  run.number["meta.inf"] = -std::numeric_limits<double>::infinity();
  // Deliberately not alphabetical: the order must survive.
  run.series_order = {"time", "strain_axial", "stress_axial", "bonds_intact", "e_kinetic"};
  for (int i = 0; i < 1000; ++i) {
    run.series["time"].push_back(i * 1e-6);
    run.series["strain_axial"].push_back(-i * 1e-7);
    run.series["stress_axial"].push_back(-i * 1e3 / 7.0);
    run.series["bonds_intact"].push_back(5000 - i);
    run.series["e_kinetic"].push_back(i == 500 ? std::numeric_limits<double>::quiet_NaN() : 1e-3 * i);
  }
  run.snapshots.push_back(make_snap(2, 17, 0, 0.0, true, true));
  run.snapshots.push_back(make_snap(2, 17, 1000, 1e-3, true, false));
  run.snapshots.push_back(make_snap(3, 5, 2000, 2e-3, false, true));
  run.snapshots.push_back(make_snap(2, 0, 3000, 3e-3, true, false));
  return run;
}

// Exact, NaN-aware comparison of two double sequences.
void expect_same(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i])) {
      EXPECT_TRUE(std::isnan(b[i])) << what << "[" << i << "]";
    } else {
      EXPECT_EQ(a[i], b[i]) << what << "[" << i << "]";
      EXPECT_EQ(std::signbit(a[i]), std::signbit(b[i])) << what << "[" << i << "]";
    }
  }
}

TEST_F(RunFileTest, RoundTripKeepsEveryAttributeSeriesAndSnapshot) {
  const RunRecord run = full_record();
  const std::string p = path("run.h5");
  write_run_file(p, run);
  const RunRecord back = read_run_file(p);

  EXPECT_EQ(back.source, p);
  EXPECT_TRUE(back.complete());
  EXPECT_EQ(back.text, run.text);
  EXPECT_EQ(back.text.count("series_order"), 0u);  // bookkeeping, not user data
  ASSERT_EQ(back.number.size(), run.number.size());
  for (const auto& [key, value] : run.number) {
    ASSERT_TRUE(back.number.count(key)) << key;
    expect_same({value}, {back.number.at(key)}, key);
  }
  EXPECT_EQ(back.series_order, run.series_order);
  ASSERT_EQ(back.series.size(), run.series.size());
  for (const auto& [name, col] : run.series) expect_same(col, back.column(name), name);

  ASSERT_EQ(back.snapshots.size(), run.snapshots.size());
  for (std::size_t k = 0; k < run.snapshots.size(); ++k) {
    const Snapshot &a = run.snapshots[k], &b = back.snapshots[k];
    const std::string w = "snapshot " + std::to_string(k);
    EXPECT_EQ(a.dim, b.dim) << w;
    EXPECT_EQ(a.step, b.step) << w;
    EXPECT_EQ(a.time, b.time) << w;
    expect_same(a.x, b.x, w + " x");
    expect_same(a.r, b.r, w + " r");
    expect_same(a.v, b.v, w + " v");
    ASSERT_EQ(a.fields.size(), b.fields.size()) << w;
    for (const auto& [name, values] : a.fields) {
      ASSERT_TRUE(b.fields.count(name)) << w << " " << name;
      expect_same(values, b.fields.at(name), w + " " + name);
    }
  }
}

TEST_F(RunFileTest, SnapshotsComeBackInNumericOrder) {
  RunRecord run;
  run.text["status"] = "incomplete";
  run.text["error"] = "stopped";
  for (int k = 0; k < 12; ++k) run.snapshots.push_back(make_snap(3, 2, k * 10, k * 0.5, true, false));
  write_run_file(path("many.h5"), run);
  const RunRecord back = read_run_file(path("many.h5"));
  EXPECT_FALSE(back.complete());
  ASSERT_EQ(back.snapshots.size(), 12u);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(back.snapshots[k].step, k * 10);  // "10" after "9"
  EXPECT_TRUE(back.series.empty());
  EXPECT_TRUE(back.series_order.empty());
}

TEST_F(RunFileTest, SeriesMissingFromSeriesOrderAreKeptAfterIt) {
  RunRecord run;
  run.text["status"] = "complete";
  run.series_order = {"time"};
  run.series["time"] = {0, 1};
  run.series["b"] = {2, 3};
  run.series["a"] = {4, 5};
  write_run_file(path("r.h5"), run);
  EXPECT_EQ(read_run_file(path("r.h5")).series_order, (std::vector<std::string>{"time", "a", "b"}));
}

TEST_F(RunFileTest, WriteLeavesOnlyTheFinalFileAndReplacesAnOldOne) {
  const std::string p = path("run.h5");
  RunRecord run = full_record();
  write_run_file(p, run);
  EXPECT_TRUE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p + ".tmp"));

  run.text["material"] = "marble";
  write_run_file(p, run);
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_EQ(read_run_file(p).text.at("material"), "marble");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(RunFileTest, WriteIntoMissingDirectoryThrowsAndLeavesNothing) {
  const std::string p = path("no_such_dir/run.h5");
  const std::string msg = input_error_message([&] { write_run_file(p, full_record()); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_FALSE(fs::exists(dir_ / "no_such_dir"));
}

TEST_F(RunFileTest, MalformedRecordIsRefusedAndTheOldFileStays) {
  const std::string p = path("run.h5");
  write_run_file(p, full_record());

  RunRecord bad = full_record();
  bad.series["time"].pop_back();
  std::string msg = input_error_message([&] { write_run_file(p, bad); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("'time' has 999"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_EQ(read_run_file(p).column("time").size(), 1000u);  // the old file is untouched

  RunRecord no_status = full_record();
  no_status.text.erase("status");
  msg = input_error_message([&] { write_run_file(p, no_status); });
  EXPECT_NE(msg.find("status"), std::string::npos) << msg;

  RunRecord bad_order = full_record();
  bad_order.series_order.push_back("stres_axial");
  msg = input_error_message([&] { write_run_file(p, bad_order); });
  EXPECT_NE(msg.find("'stres_axial'"), std::string::npos) << msg;

  RunRecord slash = full_record();
  slash.series["a/b"] = slash.series["time"];
  msg = input_error_message([&] { write_run_file(p, slash); });
  EXPECT_NE(msg.find("'a/b'"), std::string::npos) << msg;

  RunRecord both = full_record();
  both.number["law"] = 1;
  msg = input_error_message([&] { write_run_file(p, both); });
  EXPECT_NE(msg.find("'law'"), std::string::npos) << msg;

  RunRecord short_x = full_record();
  short_x.snapshots[1].x.pop_back();
  msg = input_error_message([&] { write_run_file(p, short_x); });
  EXPECT_NE(msg.find("snapshot 1"), std::string::npos) << msg;

  RunRecord short_field = full_record();
  short_field.snapshots[0].fields["wear"].push_back(1.0);
  msg = input_error_message([&] { write_run_file(p, short_field); });
  EXPECT_NE(msg.find("'wear'"), std::string::npos) << msg;

  EXPECT_FALSE(fs::exists(p + ".tmp"));
}

TEST_F(RunFileTest, MissingFileThrowsNamingIt) {
  const std::string p = path("absent.h5");
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
}

TEST_F(RunFileTest, NonHdf5FileThrowsNamingIt) {
  const std::string p = path("notes.h5");
  std::ofstream(p) << "this is not HDF5\n";
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("not an HDF5 file"), std::string::npos) << msg;

  const std::string empty = path("empty.h5");
  std::ofstream{empty};
  EXPECT_NE(input_error_message([&] { read_run_file(empty); }).find(empty), std::string::npos);

  EXPECT_NE(input_error_message([&] { read_run_file(dir_.string()); }).find("directory"),
            std::string::npos);
}

TEST_F(RunFileTest, TruncatedFileThrowsNamingIt) {
  const std::string p = path("run.h5");
  write_run_file(p, full_record());
  fs::resize_file(p, 1200);  // keeps the signature, loses the rest
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
}

// Builds small HDF5 files by hand, the way a foreign or broken writer would.
struct RawFile {
  explicit RawFile(const std::string& p) : id(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {}
  ~RawFile() { H5Fclose(id); }
  void text(const char* name, const char* value, bool fixed = false) const {
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, fixed ? std::strlen(value) + 1 : H5T_VARIABLE);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(id, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    if (fixed) {
      H5Awrite(a, type, value);
    } else {
      H5Awrite(a, type, &value);
    }
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
  }
  void series(const char* name, const std::vector<double>& values) const {
    if (H5Lexists(id, "series", H5P_DEFAULT) <= 0)
      H5Gclose(H5Gcreate2(id, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    hid_t g = H5Gopen2(id, "series", H5P_DEFAULT);
    hsize_t n = values.size();
    hid_t space = H5Screate_simple(1, &n, nullptr);
    hid_t d = H5Dcreate2(g, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Dclose(d);
    H5Sclose(space);
    H5Gclose(g);
  }
  hid_t id;
};

TEST_F(RunFileTest, Hdf5FileWithoutStatusThrowsNamingIt) {
  const std::string p = path("foreign.h5");
  {
    RawFile f(p);
    f.text("material", "granite");
    f.series("time", {0, 1, 2});
  }
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("no 'status' attribute"), std::string::npos) << msg;
}

TEST_F(RunFileTest, BadStatusValueThrows) {
  const std::string p = path("odd.h5");
  { RawFile(p).text("status", "done"); }
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find("status 'done'"), std::string::npos) << msg;
}

TEST_F(RunFileTest, SeriesOfUnequalLengthThrowNamingFileAndSeries) {
  const std::string p = path("ragged.h5");
  {
    RawFile f(p);
    f.text("status", "complete");
    f.series("time", {0, 1, 2});
    f.series("stress_axial", {0, 1});
  }
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("'time'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'stress_axial'"), std::string::npos) << msg;
}

TEST_F(RunFileTest, SeriesOrderNamingAMissingSeriesThrows) {
  const std::string p = path("order.h5");
  {
    RawFile f(p);
    f.text("status", "complete");
    f.text("series_order", "time,stress_axial");
    f.series("time", {0, 1});
  }
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_NE(msg.find("'stress_axial'"), std::string::npos) << msg;
}

TEST_F(RunFileTest, ForeignWriterConventionsAreRead) {
  // Fixed-length strings and a comma-joined series_order with spaces, as a
  // hand-written h5py script might produce.
  const std::string p = path("h5py.h5");
  {
    RawFile f(p);
    f.text("status", "complete", true);
    f.text("law", "hertz_mindlin", true);
    f.text("series_order", "time, e_kinetic", true);
    f.series("e_kinetic", {3, 4});
    f.series("time", {1, 2});
  }
  const RunRecord run = read_run_file(p);
  EXPECT_EQ(run.text.at("status"), "complete");
  EXPECT_EQ(run.text_attr("law"), "hertz_mindlin");
  EXPECT_EQ(run.series_order, (std::vector<std::string>{"time", "e_kinetic"}));
  EXPECT_EQ(run.column("e_kinetic"), (std::vector<double>{3, 4}));
}

TEST_F(RunFileTest, ColumnAndAttributeLookupsNameTheFile) {
  const std::string p = path("run.h5");
  write_run_file(p, full_record());
  const RunRecord run = read_run_file(p);
  std::string msg = input_error_message([&] { run.column("stress_lateral"); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("'stress_lateral'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stress_axial"), std::string::npos) << msg;  // lists what there is

  msg = input_error_message([&] { run.number_attr("param.knt"); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("'param.knt'"), std::string::npos) << msg;
  EXPECT_EQ(run.number_attr("param.knc"), 1.25e10);
  msg = input_error_message([&] { run.text_attr("tset"); });
  EXPECT_NE(msg.find("'tset'"), std::string::npos) << msg;
  EXPECT_TRUE(run.has_series("time"));
  EXPECT_FALSE(run.has_series("stress_lateral"));
}

TEST(RunRecordRows, AddRowKeepsColumnsOfOneLength) {
  RunRecord run;
  EXPECT_EQ(run.rows(), 0u);
  run.add_row({{"time", 0.0}, {"stress_axial", -1.0}});
  run.add_row({{"time", 1.0}, {"stress_axial", -2.0}, {"bonds_intact", 10.0}});
  run.add_row({{"time", 2.0}});
  run.add_row(std::map<std::string, double>{{"time", 3.0}, {"a_new", 7.0}});
  EXPECT_EQ(run.rows(), 4u);
  EXPECT_EQ(run.series_order,
            (std::vector<std::string>{"time", "stress_axial", "bonds_intact", "a_new"}));
  EXPECT_EQ(run.column("time"), (std::vector<double>{0, 1, 2, 3}));
  const auto& s = run.column("stress_axial");
  EXPECT_EQ(s[0], -1.0);
  EXPECT_EQ(s[1], -2.0);
  EXPECT_TRUE(std::isnan(s[2]) && std::isnan(s[3]));
  const auto& b = run.column("bonds_intact");
  EXPECT_TRUE(std::isnan(b[0]));
  EXPECT_EQ(b[1], 10.0);
  EXPECT_TRUE(std::isnan(run.column("a_new")[0]));
  EXPECT_EQ(run.column("a_new")[3], 7.0);

  EXPECT_THROW(run.add_row({{"time", 4.0}, {"time", 5.0}}), InputError);
  EXPECT_EQ(run.rows(), 4u);  // a refused row changes nothing
}

TEST(RunRecordRows, StampProvenanceFillsVersionAndUtcTime) {
  RunRecord run;
  stamp_provenance(run);
  EXPECT_FALSE(run.text.at("program_version").empty());
  EXPECT_FALSE(run.text.at("git_revision").empty());
  EXPECT_TRUE(std::regex_match(run.text.at("created"),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << run.text.at("created");
}

// Reproducibility (run_file.hpp): no clock in the file but "created". The
// second write comes more than a second later, so HDF5's object timestamps
// (whole seconds) would differ if they were still on.
TEST_F(RunFileTest, SameRecordWrittenTwiceGivesIdenticalBytes) {
  const RunRecord run = full_record();
  write_run_file(path("a.h5"), run);
  ::usleep(1100 * 1000);
  write_run_file(path("b.h5"), run);
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = bytes(path("a.h5")), b = bytes(path("b.h5"));
  ASSERT_GT(a.size(), 200000u);  // the protocol source alone is that big
  EXPECT_TRUE(a == b) << "run files of one record differ";
}

// Restores (or removes) an environment variable when the test ends.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() { had_ ? ::setenv(name_, old_.c_str(), 1) : ::unsetenv(name_); }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(RunRecordRows, SourceDateEpochPinsTheCreationTime) {
  {
    ScopedEnv env("SOURCE_DATE_EPOCH", "1700000000");  // 19675 days + 80000 s after 1970-01-01
    RunRecord run;
    stamp_provenance(run);
    EXPECT_EQ(run.text.at("created"), "2023-11-14T22:13:20Z");
    EXPECT_TRUE(reproducible_time());
  }
  {
    ScopedEnv env("SOURCE_DATE_EPOCH", "17e8");
    const std::string msg = input_error_message([] { creation_time(); });
    EXPECT_NE(msg.find("SOURCE_DATE_EPOCH = '17e8'"), std::string::npos) << msg;
  }
  {
    ScopedEnv env("SOURCE_DATE_EPOCH", "");
    EXPECT_FALSE(reproducible_time());
  }
}

TEST(MakeSnapshot, CopiesTheParticleStore) {
  ParticleStore<2> p;
  p.add(Eigen::Vector2d(1.0, 2.0), 0.5, 0);
  p.add(Eigen::Vector2d(3.0, 4.0), 0.25, 1);
  p.v[1] = Eigen::Vector2d(-1.0, 0.5);
  const Snapshot s = make_snapshot(p, 7, 0.125);
  EXPECT_EQ(s.dim, 2);
  EXPECT_EQ(s.step, 7);
  EXPECT_EQ(s.time, 0.125);
  EXPECT_EQ(s.x, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(s.v, (std::vector<double>{0, 0, -1, 0.5}));
  EXPECT_EQ(s.r, (std::vector<double>{0.5, 0.25}));
  EXPECT_EQ(s.fields.at("material"), (std::vector<double>{0, 1}));
  EXPECT_EQ(s.fields.at("id"), (std::vector<double>{0, 1}));
}

}  // namespace
}  // namespace demlab

namespace demlab {
namespace {

// The param/meta/text families are named by the run-file module alone: a
// caller passes the bare key, the file holds "param.<key>" etc. (docs/run-file.md).
TEST_F(RunFileTest, AttributeFamiliesAreNamedByTheModule) {
  RunRecord rec;
  rec.text["status"] = "complete";
  rec.set_param("knc", 2e10);
  rec.set_meta("dt", 1e-7);
  rec.set_meta("gap_check_ok", true);
  rec.set_text("shape", "prism");
  rec.number["dim"] = 2;
  EXPECT_EQ(rec.number.at("param.knc"), 2e10);
  EXPECT_EQ(rec.number.at("meta.dt"), 1e-7);
  EXPECT_EQ(rec.text.at("text.shape"), "prism");
  write_run_file(path("a.h5"), rec);

  const RunRecord back = read_run_file(path("a.h5"));
  EXPECT_EQ(back.param("knc"), 2e10);
  EXPECT_EQ(back.meta("dt"), 1e-7);
  EXPECT_EQ(back.meta("gap_check_ok"), 1.0);
  EXPECT_EQ(back.text_value("shape"), "prism");
  EXPECT_TRUE(std::isnan(back.meta_or_nan("absent")));
  EXPECT_EQ(back.find_text("absent"), nullptr);
  EXPECT_EQ(back.params(), (std::map<std::string, double>{{"knc", 2e10}}));
  EXPECT_EQ(back.metas(), (std::map<std::string, double>{{"dt", 1e-7}, {"gap_check_ok", 1.0}}));
  EXPECT_EQ(back.texts(), (std::map<std::string, std::string>{{"shape", "prism"}}));
  // "dim" is a plain root attribute, in no family.
  EXPECT_EQ(back.number_attr("dim"), 2.0);
  const std::string msg = input_error_message([&] { back.param("kt"); });
  EXPECT_NE(msg.find("a.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'kt'"), std::string::npos) << msg;

  // A key of one family that becomes the other kind replaces it.
  rec.set_meta("shape", 3);
  rec.set_text("dt", "fast");
  EXPECT_EQ(rec.number.count("meta.dt"), 1u);  // meta.dt and text.dt are different names
  EXPECT_EQ(rec.text.at("text.dt"), "fast");
}

}  // namespace
}  // namespace demlab

namespace demlab {
namespace {

// Every dataset demlab writes carries Fletcher-32 (chunked storage), the file
// is in the 1.10 format (checksummed metadata), and links and attributes
// stay in their (checksummed) object headers.
TEST_F(RunFileTest, DatasetsAreChecksummedAndHeadersCompact) {
  const std::string p = path("run.h5");
  write_run_file(p, full_record());
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* name : {"/series/time", "/series/stress_axial", "/snapshots/0/x", "/snapshots/0/r"}) {
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    hid_t dcpl = H5Dget_create_plist(d);
    EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED) << name;
    ASSERT_EQ(H5Pget_nfilters(dcpl), 1) << name;
    unsigned flags = 0, config = 0;
    size_t nelmts = 0;
    EXPECT_EQ(H5Pget_filter2(dcpl, 0, &flags, &nelmts, nullptr, 0, nullptr, &config), H5Z_FILTER_FLETCHER32) << name;
    H5Pclose(dcpl);
    H5Dclose(d);
  }
  hid_t fapl = H5Fget_access_plist(f);
  H5F_libver_t lo{}, hi{};
  H5Pget_libver_bounds(fapl, &lo, &hi);
  EXPECT_EQ(lo, H5F_LIBVER_V110);
  H5Pclose(fapl);
  H5G_info_t info{};
  H5Gget_info_by_name(f, "series", &info, H5P_DEFAULT);
  EXPECT_EQ(info.storage_type, H5G_STORAGE_TYPE_COMPACT);
  H5Fclose(f);
}

// A value changed behind the checksums' back (here by HDF5 itself, which
// recomputes them) is caught by the content digest.
TEST_F(RunFileTest, ContentChangedUnderValidChecksumsIsRefused) {
  const std::string p = path("run.h5");
  write_run_file(p, full_record());
  {
    hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, "/series/stress_axial", H5P_DEFAULT);
    std::vector<double> v(static_cast<size_t>(H5Sget_simple_extent_npoints(H5Dget_space(d))));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    v[1] *= 1e251;  // the ν' = 1.2e251 of issue 20
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Fclose(f);
  }
  const std::string msg = input_error_message([&] { read_run_file(p); });
  EXPECT_EQ(msg.rfind("damaged run file '" + p + "': ", 0), 0u) << msg;
  EXPECT_NE(msg.find("content_digest"), std::string::npos) << msg;
}

// Values the reader checks before anyone uses them, in files of any writer.
TEST_F(RunFileTest, ValuesOutOfRangeAreRefusedNamingTheAttribute) {
  auto refused = [&](const std::string& name, const char* key, double value) {
    const std::string p = path(name);
    {
      RawFile f(p);
      f.text("status", "complete", true);
      hid_t space = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(f.id, key, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
      H5Aclose(a);
      H5Sclose(space);
    }
    return input_error_message([&] { read_run_file(p); });
  };
  EXPECT_NE(refused("dim.h5", "dim", 7).find("'dim' is 7"), std::string::npos);
  EXPECT_NE(refused("seed.h5", "seed", -1).find("'seed'"), std::string::npos);
  EXPECT_NE(refused("knc.h5", "param.knc", NAN).find("micro parameter 'knc'"), std::string::npos);
  EXPECT_THROW(write_run_file(path("w.h5"), [] {
                 RunRecord r;
                 r.text["status"] = "complete";
                 r.number["dim"] = 4;
                 return r;
               }()),
               InputError);
}

}  // namespace
}  // namespace demlab

namespace demlab {
namespace {

// Units as HDF5 attributes: /series/<name> "units", /units/<attribute>; the
// standard series and demlab's own attributes from the module's table, the
// rest as declared, "" when nobody declared one.
TEST_F(RunFileTest, UnitsAreStoredAsAttributesAndReadBack) {
  RunRecord rec;
  rec.text["status"] = "complete";
  rec.number["dim"] = 2;
  rec.set_param("knc", 1e10, "N/m^2");
  rec.set_meta("dt", 1e-7, "s");
  rec.set_meta("n", 400);  // undeclared
  rec.add_row({{"time", 0.0}, {"stress_axial", -1.0}, {"force_axial", -2.0}, {"mystery", 3.0}});
  rec.series_units["force_axial"] = "N";
  const std::string p = path("u.h5");
  write_run_file(p, rec);

  // In the file, as an HDF5 tool sees it.
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  auto text_attr = [&](const char* obj, const char* name) {
    hid_t o = H5Oopen(f, obj, H5P_DEFAULT);
    hid_t a = H5Aopen(o, name, H5P_DEFAULT);
    hid_t t = H5Aget_type(a);
    std::string s(H5Tget_size(t), '\0');
    H5Aread(a, t, s.data());
    H5Tclose(t);
    H5Aclose(a);
    H5Oclose(o);
    return std::string(s.c_str());
  };
  EXPECT_EQ(text_attr("/series/time", "units"), "s");
  EXPECT_EQ(text_attr("/series/stress_axial", "units"), "Pa");
  EXPECT_EQ(text_attr("/series/force_axial", "units"), "N");
  EXPECT_EQ(text_attr("/series/mystery", "units"), "");
  EXPECT_EQ(text_attr("/units", "param.knc"), "N/m^2");
  EXPECT_EQ(text_attr("/units", "meta.dt"), "s");
  EXPECT_EQ(text_attr("/units", "dim"), "1");
  EXPECT_EQ(text_attr("/units", "meta.n"), "");
  H5Fclose(f);

  const RunRecord back = read_run_file(p);
  EXPECT_EQ(back.series_unit("stress_axial"), "Pa");
  EXPECT_EQ(back.series_unit("force_axial"), "N");
  EXPECT_EQ(back.attr_unit("param.knc"), "N/m^2");
  EXPECT_EQ(back.attr_unit("meta.n"), "");
}

// Files written before units were stored: read, with the table's units.
TEST_F(RunFileTest, FilesWithoutUnitsAreReadWithTheTablesUnits) {
  const std::string p = path("old.h5");
  {
    RawFile f(p);
    f.text("status", "complete", true);
    f.series("time", {0, 1});
    f.series("stress_axial", {0, -5});
  }
  const RunRecord run = read_run_file(p);
  EXPECT_TRUE(run.series_units.empty());
  EXPECT_EQ(run.series_unit("time"), "s");
  EXPECT_EQ(run.series_unit("stress_axial"), "Pa");
  EXPECT_EQ(run.attr_unit("seed"), "1");
}

}  // namespace
}  // namespace demlab
