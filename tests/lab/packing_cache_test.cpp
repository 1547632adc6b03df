// The packing cache (--set packing_cache=DIR, lua/demlab/lab.lua) on the 2D
// compression protocol, 120 discs, one seed:
//   - the first run makes the packing and keeps it, the second loads it, and
//     both run files equal the uncached run's in every series, snapshot and
//     attribute but the packing's provenance, the wall time and (loaded) the
//     steps this process took;
//   - a material with bonds 30 % weaker (what a calibration iteration
//     changes) loads the same packing, and its run equals its own uncached run;
//   - a material with another target E (which sets the compaction stiffness)
//     does not: it makes a packing of its own;
//   - a damaged packing file is made again, with a message, not an error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/io/run_file.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kProvenance = {"packing", "created", "content_digest", "meta.wall_time",
                                           "meta.steps_total", "text.packing_cache", "set.packing_cache"};

// What differs between two run files, but for the packing's provenance.
std::vector<std::string> differences(const RunRecord& a, const RunRecord& b) {
  std::vector<std::string> out;
  for (const auto* m : {&a.text, &b.text})
    for (const auto& [k, v] : *m)
      if (!kProvenance.count(k) && (!a.text.count(k) || !b.text.count(k) || a.text.at(k) != b.text.at(k)))
        out.push_back("text " + k);
  for (const auto* m : {&a.number, &b.number})
    for (const auto& [k, v] : *m)
      if (!kProvenance.count(k) && (!a.number.count(k) || !b.number.count(k) || a.number.at(k) != b.number.at(k)))
        out.push_back("number " + k);
  if (a.series != b.series) out.push_back("series");
  if (a.snapshots.size() != b.snapshots.size()) out.push_back("snapshot count");
  for (size_t k = 0; k < std::min(a.snapshots.size(), b.snapshots.size()); ++k)
    if (a.snapshots[k].x != b.snapshots[k].x || a.snapshots[k].v != b.snapshots[k].v ||
        a.snapshots[k].fields != b.snapshots[k].fields)
      out.push_back("snapshot " + std::to_string(k));
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "; ";
  return s;
}

class PackingCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demlab_packing_cache_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ifstream in(std::string(DEMLAB_SOURCE_DIR) + "/materials/granite_ldb.json");
    std::stringstream text;
    text << in.rdbuf();
    granite_ = text.str();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A copy of granite_ldb.json with one value replaced.
  std::string material(const std::string& name, const std::string& from, const std::string& to) {
    std::string m = granite_;
    const size_t at = m.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) m.replace(at, from.size(), to);
    const fs::path p = dir_ / (name + ".json");
    std::ofstream(p) << m;
    return p.string();
  }
  // Runs the protocol; returns its log (and fails the test on a non-zero exit).
  std::string run(const std::string& name, const std::string& mat, bool cached) {
    const fs::path log = dir_ / (name + ".log");
    const std::string cmd = std::string(DEMLAB_BINARY) + " run " + DEMLAB_SOURCE_DIR +
                            "/tests_lab/uniaxial_compression_2d.lua --set n=120 --threads 1 --material " + mat +
                            (cached ? " --set packing_cache=" + (dir_ / "cache").string() : std::string()) +
                            " --out " + (dir_ / (name + ".h5")).string() + " > " + log.string() + " 2>&1";
    EXPECT_EQ(test::exit_status(cmd), 0) << "see " << log;
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  RunRecord record(const std::string& name) { return read_run_file((dir_ / (name + ".h5")).string()); }
  std::vector<fs::path> cache_files() {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(dir_ / "cache")) v.push_back(e.path());
    return v;
  }
  fs::path dir_;
  std::string granite_;
};

TEST_F(PackingCache, ALoadedPackingGivesTheRunOfOneMadeOnTheSpot) {
  const std::string granite = material("granite", "\"name\"", "\"name\"");
  run("plain", granite, false);
  run("made", granite, true);
  run("loaded", granite, true);
  EXPECT_EQ(record("made").text_attr("packing").rfind("made ", 0), 0u);
  EXPECT_EQ(record("loaded").text_attr("packing").rfind("loaded ", 0), 0u);
  EXPECT_EQ(joined(differences(record("plain"), record("made"))), "");
  EXPECT_EQ(joined(differences(record("plain"), record("loaded"))), "");
  EXPECT_LT(record("loaded").number_attr("meta.steps_total"), 0.5 * record("made").number_attr("meta.steps_total"));
  ASSERT_EQ(cache_files().size(), 1u);

  // a calibration step: bonds 30 % weaker, the same packing
  const std::string strong = material("strong", "\"rn\": 5.75e4", "\"rn\": 4.0e4");
  run("strong_plain", strong, false);
  run("strong_loaded", strong, true);
  EXPECT_EQ(record("strong_loaded").text_attr("packing").rfind("loaded ", 0), 0u);
  EXPECT_EQ(joined(differences(record("strong_plain"), record("strong_loaded"))), "");
  EXPECT_NE(record("strong_plain").series.at("stress_axial"), record("plain").series.at("stress_axial"));

  // another target E compacts with another stiffness: another packing
  run("stiff", material("stiff", "\"E\": 69.0e9", "\"E\": 80.0e9"), true);
  EXPECT_EQ(record("stiff").text_attr("packing").rfind("made ", 0), 0u);
  EXPECT_EQ(cache_files().size(), 2u);

  // a damaged file is made again
  const std::string path = record("loaded").text_attr("packing").substr(7);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(1000);
    f.put('\x7f');
  }
  const std::string log = run("after_damage", granite, true);
  EXPECT_NE(log.find("damaged"), std::string::npos) << log;
  EXPECT_EQ(record("after_damage").text_attr("packing").rfind("made ", 0), 0u);
  EXPECT_EQ(joined(differences(record("plain"), record("after_damage"))), "");
}

}  // namespace
}  // namespace demlab
