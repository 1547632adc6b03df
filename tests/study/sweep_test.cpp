// `demlab sweep` through the binary, on a small 2D Latin-hypercube study:
//   - the results table holds one row per sample with the sampled groups and
//     a result for every sample, and the relations report is written;
//   - a sweep killed (SIGKILL to its whole process group) after its first
//     finished run and started again completes without rerunning the runs
//     that were complete (their files untouched), and its table equals the
//     uninterrupted sweep's byte for byte;
//   - under `mpirun -n 2` (when built with MPI) the table equals the local
//     --jobs 2 table byte for byte.
//   - a finished sweep given `seeds = 2` runs the second packing only and
//     keeps the first packing's rows.
// The reference each time is an independent local sweep of the same study.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kSamples = 4;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("demlab_sweep_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path write_study(const fs::path& dir, const std::string& extra = "") {
  const fs::path f = dir / "study.lua";
  std::ofstream(f) << "return {\n" << extra
                   << "  name = 'small',\n"
                   << "  protocols = { compression = '" << DEMLAB_SOURCE_DIR
                   << "/tests_lab/uniaxial_compression_2d.lua' },\n"
                   << "  set = { n = 120 },\n"
                   << "  vary = { kt_knc = {0.15, 0.5}, rt_rn = {1.0, 4.0, log = true} },\n"
                   << "  method = 'lhs', samples = " << kSamples << ", seed = 3,\n"
                   << "}\n";
  return f;
}

using test::shell;

std::string sweep_cmd(const fs::path& study, const fs::path& out, const std::string& extra = "") {
  return std::string(DEMLAB_BINARY) + " sweep " + study.string() + " --out " + out.string() + " " + extra;
}

// The local --jobs 2 sweep every other test compares with (run once).
const std::string& reference_table() {
  static const std::string table = [] {
    const fs::path dir = scratch("reference");
    const auto [code, log] = shell(sweep_cmd(write_study(dir), dir / "out", "--jobs 2"));
    EXPECT_EQ(code, 0) << log;
    EXPECT_TRUE(fs::exists(dir / "out" / "report_compression" / "index.md")) << log;
    return read_text(dir / "out" / "results.csv");
  }();
  return table;
}

using test::csv_rows;

// The index of a column of a results table's header (fails the test when absent).
std::ptrdiff_t column(const std::vector<std::string>& head, const std::string& name) {
  const auto it = std::find(head.begin(), head.end(), name);
  EXPECT_NE(it, head.end()) << name;
  return it - head.begin();
}

TEST(Sweep, TableHasEverySampleWithAResult) {
  const auto rows = csv_rows(reference_table());
  ASSERT_EQ(rows.size(), kSamples + 1u);
  const auto& head = rows[0];
  auto col = [&](const std::string& name) { return column(head, name); };
  const auto ok = col("compression.ok"), kt = col("kt_knc"), E = col("compression.E");
  const auto seed = col("specimen_seed"), porosity = col("compression.porosity"), z = col("compression.coordination"),
             bonds = col("compression.bond_coordination");
  for (int k = 1; k <= kSamples; ++k) {
    EXPECT_EQ(rows[k][0], std::to_string(k - 1));
    EXPECT_EQ(rows[k][col("packing")], "0");
    EXPECT_EQ(rows[k][seed], "3");  // specimen_seed defaults to the study's seed
    EXPECT_EQ(rows[k][ok], "1") << "sample " << k - 1;
    const double g = std::stod(rows[k][kt]);
    EXPECT_GE(g, 0.15);
    EXPECT_LE(g, 0.5);
    EXPECT_GT(std::stod(rows[k][E]), 0.0);
    // a compacted disc packing: porosity about 0.1-0.2, 3-5 contacts and bonds per disc
    EXPECT_GT(std::stod(rows[k][porosity]), 0.05);
    EXPECT_LT(std::stod(rows[k][porosity]), 0.3);
    EXPECT_GT(std::stod(rows[k][z]), 2.5);
    EXPECT_GT(std::stod(rows[k][bonds]), 2.5);
    // one packing for every sample: the samples differ by their material only
    EXPECT_EQ(rows[k][porosity], rows[1][porosity]);
    EXPECT_EQ(rows[k][bonds], rows[1][bonds]);
  }
}

// A finished one-packing sweep given `seeds = 2`: only the second packing's
// runs are made, the first packing's rows are the reference's, and the
// second packing is another specimen (seeded specimen_seed + 1), the same
// for every sample.
// A 3D protocol in a sweep left at 2D would read the material's 3D
// parameters, which the samples do not vary: eight identical runs under a
// varied kt_knc column. Refused before any run, with the fix. A --set name
// no protocol declares is refused the same way.
TEST(Sweep, AProtocolOfAnotherDimensionIsRefusedBeforeAnyRun) {
  const fs::path dir = scratch("dim");
  const fs::path study = dir / "study.lua";
  std::ofstream(study) << "return { name = 'd3', protocols = { compression = '" << DEMLAB_SOURCE_DIR
                       << "/tests_lab/uniaxial_compression_3d.lua' },\n"
                       << "  vary = { kt_knc = {0.1, 1.0} }, method = 'lhs', samples = 2, seed = 1 }\n";
  const auto [code, log] = shell(sweep_cmd(study, dir / "out", "--jobs 1"));
  EXPECT_EQ(code, 2) << log;
  EXPECT_THAT(log, HasSubstr("protocol 'compression'"));
  EXPECT_THAT(log, HasSubstr("runs in 3D but the sweep is 2D"));
  EXPECT_THAT(log, HasSubstr("set dim = 3 in the study's set or pass --dim 3"));
  EXPECT_FALSE(fs::exists(dir / "out" / "runs")) << "refused before any work";

  const auto [code2, log2] = shell(sweep_cmd(study, dir / "out2", "--dim 2 --set n=120 --set no_such=1"));
  EXPECT_EQ(code2, 2) << log2;
  EXPECT_THAT(log2, HasSubstr("no_such"));

  // The seed comparison is of 2D discs: a 3D study asking for it is refused before its runs, not after them.
  const fs::path seed_study = dir / "seed3d.lua";
  std::ofstream(seed_study) << "return { name = 'd3s', protocols = { compression = '" << DEMLAB_SOURCE_DIR
                            << "/tests_lab/uniaxial_compression_3d.lua' }, set = { dim = 3 }, report = 'seed',\n"
                            << "  vary = { kt_knc = {0.1, 1.0} }, method = 'lhs', samples = 2, seed = 1 }\n";
  const auto [code3, log3] = shell(sweep_cmd(seed_study, dir / "out3", "--jobs 1"));
  EXPECT_EQ(code3, 2) << log3;
  EXPECT_THAT(log3, HasSubstr("report = 'seed' compares a 2D atlas"));
  EXPECT_FALSE(fs::exists(dir / "out3" / "runs"));
}

TEST(Sweep, SeedsAddPackingsToAFinishedSweep) {
  const std::string reference = reference_table();
  const fs::path dir = scratch("seeds");
  fs::copy(fs::temp_directory_path() / ("demlab_sweep_" + std::to_string(::getpid())) / "reference" / "out", dir / "out",
           fs::copy_options::recursive);
  const auto [code, log] = shell(sweep_cmd(write_study(dir, "  seeds = 2,\n"), dir / "out", "--jobs 2 --no-report"));
  ASSERT_EQ(code, 0) << log;
  EXPECT_THAT(log, HasSubstr(std::to_string(kSamples) + " runs to do, " + std::to_string(kSamples) + " already complete"));
  EXPECT_THAT(log, HasSubstr(std::to_string(kSamples) + " samples on 2 packings each"));
  const auto ref = csv_rows(reference), rows = csv_rows(read_text(dir / "out" / "results.csv"));
  ASSERT_EQ(rows.size(), 2 * kSamples + 1u);
  ASSERT_EQ(rows[0], ref[0]);
  const auto& head = rows[0];
  const auto packing = column(head, "packing"), seed = column(head, "specimen_seed"),
             porosity = column(head, "compression.porosity"), E = column(head, "compression.E");
  for (int k = 0; k < kSamples; ++k) {
    const auto& first = rows[1 + 2 * k];
    const auto& second = rows[2 + 2 * k];
    EXPECT_EQ(first, ref[1 + k]) << "sample " << k;
    EXPECT_EQ(second[0], std::to_string(k));
    EXPECT_EQ(second[packing], "1");
    EXPECT_EQ(second[seed], "4");
    EXPECT_NE(second[porosity], first[porosity]) << "sample " << k << ": the second packing is the first";
    EXPECT_EQ(second[porosity], rows[2][porosity]);
    EXPECT_NE(second[E], first[E]);
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "runs" / "s00000_p1_compression.h5"));
}

// The runs folder's complete run files and their modification times.
std::map<std::string, fs::file_time_type> complete_runs(const fs::path& out) {
  std::map<std::string, fs::file_time_type> m;
  if (!fs::exists(out / "runs")) return m;
  for (const auto& e : fs::directory_iterator(out / "runs")) {
    if (e.path().extension() != ".h5") continue;
    try {
      if (read_run_file(e.path().string()).complete()) m[e.path().filename().string()] = fs::last_write_time(e.path());
    } catch (const std::exception&) {
    }
  }
  return m;
}

TEST(Sweep, KilledSweepResumesWithoutRerunningFinishedSamples) {
  const fs::path dir = scratch("killed");
  const fs::path study = write_study(dir), out = dir / "out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setpgid(0, 0);  // its own process group, so the kill reaches the runs it started
    const std::string log = (dir / "first.log").string();
    ::freopen(log.c_str(), "w", stderr);
    ::freopen("/dev/null", "w", stdout);
    ::execl(DEMLAB_BINARY, DEMLAB_BINARY, "sweep", study.c_str(), "--out", out.c_str(), "--jobs", "1", nullptr);
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  // Kill it as soon as the first run is complete (and before the last is).
  std::map<std::string, fs::file_time_type> before;
  const auto t0 = std::chrono::steady_clock::now();
  while (before.empty() && std::chrono::steady_clock::now() - t0 < std::chrono::minutes(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    before = complete_runs(out);
  }
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the first sweep ended before it was killed";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  before = complete_runs(out);
  ASSERT_GE(before.size(), 1u);
  ASSERT_LT(before.size(), static_cast<size_t>(kSamples)) << "the kill came too late to test a resume";
  EXPECT_FALSE(fs::exists(out / "results.csv"));

  const auto [code, log] = shell(sweep_cmd(study, out, "--jobs 2"));
  ASSERT_EQ(code, 0) << log;
  EXPECT_THAT(log, HasSubstr(std::to_string(kSamples - before.size()) + " runs to do, " +
                             std::to_string(before.size()) + " already complete"));
  const auto after = complete_runs(out);
  EXPECT_EQ(after.size(), static_cast<size_t>(kSamples));
  for (const auto& [name, time] : before) {
    ASSERT_TRUE(after.count(name)) << name;
    EXPECT_EQ(after.at(name), time) << name << " was run again";
  }
  EXPECT_EQ(read_text(out / "results.csv"), reference_table());
}

// The rows of a results table whose `label.complete` column is 1.
int complete_rows(const std::string& table, const std::string& label) {
  const auto rows = csv_rows(table);
  const auto c = column(rows[0], label + ".complete");
  int n = 0;
  for (size_t k = 1; k < rows.size(); ++k) n += rows[k][c] == "1";
  return n;
}

TEST(Sweep, StoppedSweepResumesFromItsTableAlone) {
  const fs::path dir = scratch("stopped");
  const fs::path study = write_study(dir);
  // 0.12 s: the first run starts, and lasts longer
  const auto [code, log] = shell(sweep_cmd(study, dir / "first", "--jobs 1 --stop-after 0.002"));
  ASSERT_EQ(code, 3) << log;
  EXPECT_THAT(log, HasSubstr("runs not started: no report"));
  EXPECT_FALSE(fs::exists(dir / "first" / "report_compression"));
  const std::string first = read_text(dir / "first" / "results.csv");
  const int done = complete_rows(first, "compression");
  ASSERT_EQ(done, 1) << first;
  EXPECT_THAT(log, HasSubstr(std::to_string(kSamples - done) + " runs not started"));
  fs::copy_file(dir / "first" / "results.csv", dir / "first.csv");
  fs::remove_all(dir / "first");  // the run files are gone: only the table is left

  // what is left, asked without running or writing anything
  const auto [code_dry, log_dry] =
      shell(sweep_cmd(study, dir / "second", "--dry-run --resume-from " + (dir / "first.csv").string()));
  ASSERT_EQ(code_dry, 0) << log_dry;
  EXPECT_THAT(log_dry, HasSubstr(std::to_string(kSamples - done) + " runs to do, 0 already complete, " +
                                 std::to_string(done) + " kept from"));
  EXPECT_FALSE(fs::exists(dir / "second")) << "a dry run writes nothing";

  const auto [code2, log2] =
      shell(sweep_cmd(study, dir / "second", "--jobs 2 --resume-from " + (dir / "first.csv").string()));
  ASSERT_EQ(code2, 0) << log2;
  EXPECT_THAT(log2, HasSubstr(std::to_string(kSamples - done) + " runs to do, 0 already complete, " +
                              std::to_string(done) + " kept from"));
  EXPECT_EQ(read_text(dir / "second" / "results.csv"), reference_table());
  EXPECT_EQ(complete_rows(reference_table(), "compression"), kSamples);
}

TEST(Sweep, ResumeFromRefusesAnotherStudysOrADamagedTable) {
  const fs::path dir = scratch("resume_bad");
  const fs::path table = dir / "reference.csv";
  std::ofstream(table) << reference_table();
  // another sampling seed: the first row's specimen seed and groups are not this plan's
  const fs::path other = scratch("resume_bad_other");
  std::string text = read_text(write_study(other));
  text.replace(text.find("seed = 3"), 8, "seed = 4");
  std::ofstream(other / "study.lua") << text;
  const auto [code, log] = shell(sweep_cmd(other / "study.lua", dir / "out", "--resume-from " + table.string()));
  EXPECT_EQ(code, 2) << log;
  EXPECT_THAT(log, HasSubstr("--resume-from '" + table.string() + "' line 2, column 'specimen_seed': 3, but this study's plan has 4"));
  EXPECT_FALSE(fs::exists(dir / "out" / "runs")) << "refused before any work";

  // a row cut short
  std::string cut = reference_table();
  cut.erase(cut.rfind(',', cut.size() - 2));
  std::ofstream(table) << cut << "\n";
  const auto [code2, log2] = shell(sweep_cmd(write_study(dir), dir / "out", "--resume-from " + table.string()));
  EXPECT_EQ(code2, 2) << log2;
  EXPECT_THAT(log2, HasSubstr("line " + std::to_string(kSamples + 1) + ": "));
  EXPECT_THAT(log2, HasSubstr(" values, expected "));

  // a table without the runs' complete column (an older demlab's)
  std::ofstream(table) << "sample,packing,specimen_seed,kt_knc\n0,0,3,0.2\n";
  const auto [code3, log3] = shell(sweep_cmd(write_study(dir), dir / "out", "--resume-from " + table.string()));
  EXPECT_EQ(code3, 2) << log3;
  EXPECT_THAT(log3, HasSubstr("not a results.csv of this study"));
  EXPECT_FALSE(fs::exists(dir / "out" / "runs"));
}

// The shipped relation tables are their studies' tables (tests_lab/studies/atlas_<dim>d.lua,
// grown across sessions with --resume-from): every row is the plan's, and every run is
// complete, as its complete columns mark them (2D: 200 samples x 3 packings x 2 tests,
// 3D: 100 x 3 x 2).
TEST(Sweep, TheShippedAtlasesAreTheirStudysCompleteTables) {
  struct Atlas {
    const char* study;
    const char* table;
    int samples, runs;
  };
  for (const Atlas& a : {Atlas{"atlas_2d.lua", "relations_2d.csv", 200, 1200},
                         Atlas{"atlas_3d.lua", "relations_3d.csv", 100, 600}}) {
    SCOPED_TRACE(a.table);
    const std::string study = std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/studies/" + a.study;
    const std::string table = std::string(DEMLAB_SOURCE_DIR) + "/materials/" + a.table;
    const auto rows = csv_rows(read_text(table));
    ASSERT_GT(rows.size(), 1u);
    int complete = 0;
    for (const char* label : {"compression", "tension"}) {
      const auto c = column(rows[0], std::string(label) + ".complete");
      for (size_t k = 1; k < rows.size(); ++k) complete += rows[k][c] == "1";
    }
    const fs::path dir = scratch(std::string("atlas_") + a.study);
    const auto [code, log] = shell(sweep_cmd(study, dir / "out", "--dry-run --resume-from " + table));
    ASSERT_EQ(code, 0) << log;
    EXPECT_EQ(complete, a.runs);
    EXPECT_THAT(log, HasSubstr(std::to_string(a.samples) + " samples, 0 runs to do, 0 already complete, " +
                               std::to_string(a.runs) + " kept from"));
  }
}

TEST(Sweep, MpiRanksGiveTheLocalTable) {
#ifndef DEMLAB_WITH_MPI
  GTEST_SKIP() << "demlab built without MPI (-DDEMLAB_MPI=ON)";
#else
  const fs::path dir = scratch("mpi");
  // Root in CI containers: OpenMPI refuses without these; loopback TCP only.
  const std::string env =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,tcp "
      "OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo OMPI_MCA_rmaps_base_oversubscribe=1 ";
  const auto [code, log] = shell(env + "mpirun -n 2 " + sweep_cmd(write_study(dir), dir / "out", "--jobs 1"));
  ASSERT_EQ(code, 0) << log;
  EXPECT_THAT(log, HasSubstr("rank 0/2, " + std::to_string(kSamples / 2) + " samples"));  // rank 0 took half
  EXPECT_EQ(read_text(dir / "out" / "results.csv"), reference_table());
#endif
}

}  // namespace
}  // namespace demlab
