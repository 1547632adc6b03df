// Study files: a full example parses; each kind of mistake names the file and field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "engine/core/error.hpp"
#include "study/study_file.hpp"

namespace demlab {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class StudyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demlab_study_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "c.lua") << "-- protocol\n";
    std::ofstream(dir_ / "t.lua") << "-- protocol\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const std::string p = (dir_ / "study.lua").string();
    std::ofstream(p) << text;
    return p;
  }
  std::string error_of(const std::string& text) {
    try {
      read_study_file(write(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(StudyFile, FullExample) {
  const Study s = read_study_file(write(R"(
    return { name = "demo", protocols = { tension = "t.lua", compression = "c.lua" },
             set = { n = 300, dim = 2, label = "x", fast = true, skin = 0.25 },
             vary = { rt_rn = {0.5, 5.0, log = true}, kt_knc = {0.1, 1.0} },
             method = "stratified", samples = 12, seed = 7 })"));
  EXPECT_EQ(s.name, "demo");
  ASSERT_EQ(s.protocols.size(), 2u);
  EXPECT_EQ(s.protocols[0].label, "compression");
  EXPECT_EQ(fs::path(s.protocols[0].path).filename(), "c.lua");
  EXPECT_EQ(s.set.at("n"), "300");
  EXPECT_EQ(s.set.at("skin"), "0.25");
  EXPECT_EQ(s.set.at("fast"), "true");
  ASSERT_EQ(s.factors.size(), 2u);
  EXPECT_EQ(s.factors[0].name, "kt_knc");
  EXPECT_FALSE(s.factors[0].log);
  EXPECT_TRUE(s.factors[1].log);
  EXPECT_EQ(s.method, SamplingMethod::kStratified);
  EXPECT_EQ(s.samples, 12);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.specimen_seed, 7u);
}

TEST_F(StudyFile, MistakesAreNamed) {
  const std::string base = R"(protocols = { c = "c.lua" }, vary = { kt_knc = {0.1, 1} }, samples = 4, seed = 1)";
  EXPECT_THAT(error_of("return {" + base + ", smaples = 3}"), HasSubstr("unknown field 'smaples'"));
  EXPECT_THAT(error_of(R"(return { protocols = { c = "c.lua" }, vary = { kt_kn = {0.1, 1} }, samples = 4, seed = 1 })"),
              HasSubstr("unknown micro group 'kt_kn'"));
  EXPECT_THAT(error_of(R"(return { protocols = { c = "missing.lua" }, vary = { kt_knc = {0.1, 1} }, samples = 4, seed = 1 })"),
              HasSubstr("missing.lua"));
  EXPECT_THAT(error_of(R"(return { protocols = { c = "c.lua" }, vary = { kt_knc = {1, 0.1} }, samples = 4, seed = 1 })"),
              HasSubstr("expected lo < hi"));
  EXPECT_THAT(error_of(R"(return { protocols = { c = "c.lua" }, vary = { kt_knc = {0.1, 1} }, samples = 4 })"),
              HasSubstr("'seed' is missing"));
  EXPECT_THAT(error_of("return {" + base + ", method = 'sobol'}"), HasSubstr("sampling method 'sobol' unknown"));
  EXPECT_THAT(error_of("return {" + base + ", samples = 2.5}"), HasSubstr("whole number"));
  EXPECT_THAT(error_of("return {"), HasSubstr("study.lua"));  // syntax error names the file
  EXPECT_THAT(error_of("os.execute('true') return {}"), HasSubstr("os"));  // no os library
}

// An envelope-like study: per-protocol --set overrides, nothing varied (the
// samples are seeds of the material itself), and its own report.
TEST_F(StudyFile, ProtocolOverridesSeedsAndEnvelopeReport) {
  const Study s = read_study_file(write(R"(
    return { protocols = { uniaxial = "c.lua", confined = { "c.lua", set = { confinement_ratio = 0.1, n = 200 } } },
             set = { n = 300 }, samples = 3, seed = 5, report = "envelope" })"));
  ASSERT_EQ(s.protocols.size(), 2u);
  EXPECT_EQ(s.protocols[0].label, "confined");
  EXPECT_EQ(fs::path(s.protocols[0].path).filename(), "c.lua");
  EXPECT_EQ(s.protocols[0].set.at("confinement_ratio"), "0.10000000000000001");  // round-trip exact, as set's
  EXPECT_EQ(s.protocols[0].set.at("n"), "200");
  EXPECT_TRUE(s.protocols[1].set.empty());
  EXPECT_TRUE(s.factors.empty());
  EXPECT_EQ(s.report, StudyReport::envelope);
  // nothing varied: one packing seed per sample; varied: one packing for all
  EXPECT_EQ(s.specimen_seed_of(0), 5u);
  EXPECT_EQ(s.specimen_seed_of(2), 7u);
  const Study v = read_study_file(write(R"(return { protocols = { c = "c.lua" }, vary = { kt_knc = {0.1, 1} }, samples = 4, seed = 2 })"));
  EXPECT_EQ(v.specimen_seed_of(3), 2u);
  EXPECT_EQ(v.report, StudyReport::relations);
}

TEST_F(StudyFile, SeedsGiveEverySampleTheSamePackings) {
  const Study v = read_study_file(
      write(R"(return { protocols = { c = "c.lua" }, vary = { kt_knc = {0.1, 1} }, samples = 4, seed = 2,
                        specimen_seed = 10, seeds = 3 })"));
  EXPECT_EQ(v.seeds, 3);
  for (int k : {0, 3}) {
    EXPECT_EQ(v.specimen_seed_of(k, 0), 10u);
    EXPECT_EQ(v.specimen_seed_of(k, 2), 12u);
  }
  const std::string head = R"(return { protocols = { c = "c.lua" }, samples = 2, seed = 1, )";
  EXPECT_EQ(read_study_file(write(head + "vary = { mu = {0, 1} } }")).seeds, 1);
  EXPECT_THAT(error_of(head + "vary = { mu = {0, 1} }, seeds = 0 }"),
              HasSubstr("field 'seeds' = 0, expected a whole number from 1 to 1000"));
  EXPECT_THAT(error_of(head + "vary = { mu = {0, 1} }, seeds = 1.5 }"), HasSubstr("field 'seeds' = 1.5"));
  EXPECT_THAT(error_of(head + "seeds = 3 }"), HasSubstr("field 'seeds' = 3 needs 'vary'"));
}

TEST_F(StudyFile, ProtocolOverrideMistakesAreNamed) {
  const std::string tail = R"(, samples = 1, seed = 1 })";
  EXPECT_THAT(error_of(R"(return { protocols = { p = { set = { n = 1 } } })" + tail), HasSubstr("field 'protocols'.p: no protocol file"));
  EXPECT_THAT(error_of(R"(return { protocols = { p = { "c.lua", sets = { n = 1 } } })" + tail),
              HasSubstr("unknown field 'sets' (known: [1] = the protocol file, set)"));
  EXPECT_THAT(error_of(R"(return { protocols = { p = { "c.lua", set = { n = {} } } })" + tail), HasSubstr("p.set.n is a table"));
  EXPECT_THAT(error_of(R"(return { protocols = { p = { "missing.lua" } })" + tail), HasSubstr("missing.lua"));
  EXPECT_THAT(error_of(R"(return { protocols = { p = 3 })" + tail), HasSubstr("expected \"file.lua\" or {"));
  EXPECT_THAT(error_of(R"(return { protocols = { p = "c.lua" }, report = "envelop")" + tail),
              HasSubstr("field 'report' = 'envelop', expected 'relations', 'envelope' or 'seed'"));
}

// The shipped envelope studies read, with their levels as ratios of σc.
TEST(ShippedStudies, EnvelopeStudiesRead) {
  for (const char* d : {"2d", "3d"}) {
    const Study s = read_study_file(std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/studies/envelope_" + d + ".lua");
    EXPECT_EQ(s.report, StudyReport::envelope);
    EXPECT_TRUE(s.factors.empty());
    std::vector<std::string> levels;
    for (const StudyProtocol& p : s.protocols)
      if (p.set.count("confinement_ratio")) levels.push_back(p.set.at("confinement_ratio"));
    EXPECT_EQ(levels, (std::vector<std::string>{"0.050000000000000003", "0.10000000000000001", "0.20000000000000001"})) << d;
  }
}

// The relation atlases (docs/seed-comparison.md) read: the seed's four groups
// over its ranges, a Latin hypercube, three packings per sample.
TEST(ShippedStudies, AtlasStudiesRead) {
  for (const auto& [d, samples] : {std::pair<const char*, int>{"2d", 200}, {"3d", 100}}) {
    const Study s = read_study_file(std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/studies/atlas_" + d + ".lua");
    EXPECT_EQ(s.samples, samples) << d;
    EXPECT_EQ(s.seeds, 3) << d;
    EXPECT_EQ(s.method, SamplingMethod::kLatinHypercube) << d;
    std::vector<std::string> names;
    for (const Factor& f : s.factors) names.push_back(f.name);
    EXPECT_EQ(names, (std::vector<std::string>{"knc_r_rn", "kt_knc", "mu", "rt_rn"})) << d;
    EXPECT_EQ(s.set.at("gap_strict"), "false") << d;
    if (std::string(d) == "3d") {
      EXPECT_EQ(s.set.at("dim"), "3");  // else the sweep is refused: a 3D protocol in 2D
      EXPECT_EQ(s.set.at("shape"), "cylinder");  // calibrate's 3D specimens
    }
    EXPECT_EQ(s.report, std::string(d) == "2d" ? StudyReport::seed : StudyReport::relations) << d;
  }
}

// The seed-conditions study holds R_T/R_n, mu and K_nc R/R_n at the
// monograph's values (10, 0.839, 1000) within a thousandth, over the atlas's
// K_T/K_nc range.
TEST(ShippedStudies, SeedConditionsHoldTheMonographsValues) {
  const Study s = read_study_file(std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/studies/seed_conditions_2d.lua");
  const std::map<std::string, double> held{{"rt_rn", 10.0}, {"mu", 0.839}, {"knc_r_rn", 1000.0}};
  for (const Factor& f : s.factors) {
    if (f.name == "kt_knc") {
      EXPECT_EQ(f.lo, 0.01);
      EXPECT_EQ(f.hi, 4.0);
      continue;
    }
    ASSERT_TRUE(held.count(f.name)) << f.name;
    const double v = held.at(f.name);
    EXPECT_LE(f.lo, v) << f.name;
    EXPECT_GE(f.hi, v) << f.name;
    EXPECT_LE(f.hi - f.lo, 1.001e-3 * v) << f.name;
  }
  EXPECT_EQ(s.factors.size(), 4u);
  EXPECT_EQ(s.seeds, 3);
}

// The Brazilian experiment on moment-carrying bonds (docs/calibration.md):
// the calibrated moment granite, the three tests on the same packings, over kr and mr.
TEST(ShippedStudies, TheBrazilianMomentExperimentReads) {
  const Study s = read_study_file(std::string(DEMLAB_SOURCE_DIR) + "/tests_lab/experiments/brazilian_moment_2d.lua");
  std::vector<std::string> labels, names;
  for (const StudyProtocol& p : s.protocols) labels.push_back(p.label);
  for (const Factor& f : s.factors) names.push_back(f.name);
  EXPECT_EQ(labels, (std::vector<std::string>{"brazilian", "compression", "tension"}));
  EXPECT_EQ(names, (std::vector<std::string>{"kr", "mr"}));
  EXPECT_EQ(fs::path(s.material).filename(), "granite_ldb_moment.json");
  EXPECT_TRUE(fs::exists(s.material)) << s.material;
}

// The study sandbox (lua/sandbox.hpp, kStudyFileSandbox): every refused call
// is named with the file and the line it stands on; the budget stops a
// runaway loop and a huge string.
TEST_F(StudyFile, SandboxRefusalsNameFileAndLine) {
  const std::string at = (dir_ / "study.lua").string() + ":2: ";
  const std::string tail = " is not allowed in a study file (the sandbox)";
  EXPECT_THAT(error_of("local x = 1\nos.execute('true')\nreturn {}"), HasSubstr(at + "os.execute" + tail));
  EXPECT_THAT(error_of("local x = 1\nlocal f = io.open('/etc/passwd')\nreturn {}"), HasSubstr(at + "io.open" + tail));
  EXPECT_THAT(error_of("local x = 1\nrequire('demlab')\nreturn {}"), HasSubstr(at + "require" + tail));
  EXPECT_THAT(error_of("local x = 1\nload('return 1')\nreturn {}"), HasSubstr(at + "load" + tail));
  EXPECT_THAT(error_of("local x = 1\ndofile('x.lua')\nreturn {}"), HasSubstr(at + "dofile" + tail));
  EXPECT_THAT(error_of("local x = 1\nlocal d = debug.getinfo(1)\nreturn {}"), HasSubstr(at + "debug.getinfo" + tail));
  EXPECT_THAT(error_of("local x = 1\ncollectgarbage('stop')\nreturn {}"), HasSubstr(at + "collectgarbage" + tail));
  EXPECT_THAT(error_of("return { n = utf8.char(72) }"), HasSubstr("utf8"));  // no utf8 library either
}

TEST_F(StudyFile, BudgetStopsRunawayLoopAndHugeString) {
  EXPECT_THAT(error_of("while true do end"), HasSubstr("stopped after 100 million instructions (a study file declares a table"));
  EXPECT_THAT(error_of("local s = string.rep('x', 300 * 1024 * 1024) return {}"), HasSubstr("not enough memory"));
  // The budget is per file: a normal study still reads after a stopped one.
  const std::string ok = R"(return { protocols = { c = "c.lua" }, vary = { kt_knc = {0.1, 1} }, samples = 4, seed = 1 })";
  EXPECT_EQ(read_study_file(write(ok)).samples, 4);
}

}  // namespace
}  // namespace demlab
