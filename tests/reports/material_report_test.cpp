// The material report and the choice of report kind, on synthetic runs whose
// answers are known in closed form: a compression and a tension run of one
// material (in either order) give the material's E', ν', E, ν, σc, σt, σc/σt
// and elastic limits; two seeds of each give mean ± sd worked out here by
// hand; a set that varies a micro parameter is a relations set, in which a
// relation of 2 points is neither fitted nor drawn, and analytic relations
// beyond their stated validity are flagged. The run report prints ν' as the
// property, not as the slope of the lateral fit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "reports/gnuplot.hpp"
#include "reports/material.hpp"
#include "reports/report.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using testing::make_synthetic_run;
using testing::synthetic_peak;
using testing::SyntheticCurve;

fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("demlab_material_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// One material (granite-like targets) at the reference radius 1 mm; a run's
// specimen has mean radius R, and its micro parameters are the material's
// scaled by (R/R0)^e, as the protocol library does (eq. 58–63).
SyntheticCurve curve(const std::string& test, double E_prime, double nu_prime, double peak, int seed, double R = 1e-3) {
  SyntheticCurve c;
  c.test = test;
  c.E_prime = E_prime;
  c.nu_prime = nu_prime;
  c.peak = peak;
  c.mean_radius = R;
  const LawSchema& schema = law_schema("cimne_bonded");
  for (auto& [k, v] : c.params)
    if (const ParamSpec* p = schema.find(k)) v *= std::pow(R / 1e-3, p->radius_exponent(2));
  c.source = test + "_seed" + std::to_string(seed) + ".h5";
  return c;
}

RunRecord run_of(const SyntheticCurve& c, int seed) {
  RunRecord r = make_synthetic_run(c);
  r.number["seed"] = seed;
  r.text["material"] = "granite_ldb";
  r.set_meta("reference_radius", 1e-3, "m");
  r.set_meta("density", 2650, "kg/m^3");
  r.set_meta("target_E", 50e9, "Pa");
  r.set_meta("target_nu", 0.25, "1");
  r.set_meta("target_sigma_c", 150e6, "Pa");
  r.set_meta("target_sigma_t", 10e6, "Pa");
  return r;
}

RunSet set_of(const std::vector<RunRecord>& runs) {
  RunSet s;
  s.runs = runs;
  return s;
}

// The stress at the first record whose broken bonds reach 1 % of the initial
// ones: the elastic limit as the report defines it, read off the series.
double elastic_limit_by_hand(const RunRecord& r) {
  const auto& intact = r.series.at("bonds_intact");
  const auto& sig = r.series.at("stress_axial");
  for (std::size_t i = 0; i < intact.size(); ++i)
    if (intact[0] - intact[i] >= 0.01 * intact[0]) return std::abs(sig[i]);
  return NAN;
}

// 2D plane strain, DESIGN.md §4: ν = ν'/(1 + ν'), E = E'(1 + 2ν')/(1 + ν')².
double E_of(double Ep, double nup) { return Ep * (1 + 2 * nup) / ((1 + nup) * (1 + nup)); }

class MaterialReport : public ::testing::Test {
 protected:
  void SetUp() override {
    if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  }
  nlohmann::json report(const std::string& name, const std::vector<RunRecord>& runs, const std::string& kind = "") {
    const fs::path dir = scratch(name);
    dirs_.push_back(dir);
    ReportRequest req;
    req.out_dir = dir.string();
    req.sets.push_back(set_of(runs));
    write_report(kind.empty() ? default_report_kind(req.sets[0]) : kind, req);
    return read_json(dir / "summary.json");
  }
  void TearDown() override {
    for (const fs::path& d : dirs_) fs::remove_all(d);
  }
  std::vector<fs::path> dirs_;
};

TEST(ReportKind, OneMaterialAcrossSeedsIsAMaterialSetAVariedOneIsRelations) {
  const RunRecord c1 = run_of(curve("compression", 20e9, 0.25, 30e6, 1), 1);
  // Another seed: another mean radius, so param.rn, param.rt differ in the file.
  const RunRecord t2 = run_of(curve("tension", 18e9, 0.2, 3e6, 2, 1.07e-3), 2);
  ASSERT_NE(c1.params().at("rn"), t2.params().at("rn"));
  EXPECT_EQ(default_report_kind(set_of({c1, t2})), "material");
  EXPECT_EQ(default_report_kind(set_of({t2, c1})), "material");
  EXPECT_EQ(default_report_kind(set_of({c1})), "run");
  SyntheticCurve other = curve("tension", 18e9, 0.2, 3e6, 3);
  other.params["kt"] *= 1.2;  // another material: K_T differs at the reference radius
  EXPECT_EQ(default_report_kind(set_of({c1, t2, run_of(other, 3)})), "relations");
  EXPECT_NE(material_difference(c1, run_of(other, 3)).find("param.kt"), std::string::npos);
}

TEST_F(MaterialReport, CompressionAndTensionInEitherOrder) {
  const SyntheticCurve cc = curve("compression", 20e9, 0.25, 30e6, 1), ct = curve("tension", 18e9, 0.2, 3e6, 1);
  const RunRecord c = run_of(cc, 1), t = run_of(ct, 1);
  const nlohmann::json a = report("ct", {c, t}), b = report("tc", {t, c});
  EXPECT_EQ(a, b);
  EXPECT_EQ(a["kind"], "material");
  EXPECT_NEAR(a["E_prime"].get<double>(), 20e9, 1e-3);
  EXPECT_NEAR(a["nu_prime"].get<double>(), 0.25, 1e-12);
  EXPECT_NEAR(a["E"].get<double>(), 20e9 * 1.5 / 1.5625, 1e-3);
  EXPECT_NEAR(a["nu"].get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(a["E_tension"].get<double>(), E_of(18e9, 0.2), 1e-3);
  EXPECT_NEAR(a["nu_tension"].get<double>(), 0.2 / 1.2, 1e-12);
  const double sc = synthetic_peak(cc), st = synthetic_peak(ct);
  EXPECT_NEAR(a["sigma_c"].get<double>(), sc, 1e-6);
  EXPECT_NEAR(a["sigma_t"].get<double>(), st, 1e-6);
  EXPECT_NEAR(a["sigma_c_over_sigma_t"].get<double>(), sc / st, 1e-9);
  EXPECT_NEAR(a["elastic_limit_compression"].get<double>(), elastic_limit_by_hand(c), 1e-6);
  EXPECT_NEAR(a["elastic_limit_tension"].get<double>(), elastic_limit_by_hand(t), 1e-6);
  EXPECT_TRUE(a["properties"]["E"]["sd"].is_null());  // one run: no spread
  EXPECT_EQ(a["properties"]["E"]["n"], 1);
  EXPECT_EQ(a["targets"]["sigma_c_over_sigma_t"].get<double>(), 15.0);
  EXPECT_NEAR(a["targets"]["E_prime"].get<double>(), 50e9 / (1 - 0.25 * 0.25), 1e-3);  // plane strain, the other way
  EXPECT_NEAR(a["targets"]["nu_prime"].get<double>(), 0.25 / 0.75, 1e-12);
  EXPECT_EQ(a["figures"], nlohmann::json::array({"curves.png"}));
  const std::string md = read_text(dirs_[0] / "index.md");
  EXPECT_NE(md.find("# Material report: granite_ldb"), std::string::npos);
  EXPECT_NE(md.find("first significant bond failure"), std::string::npos);  // what the elastic limit is
  EXPECT_NE(md.find("![Stress–strain: compression (solid) and tension (dashed)](curves.png)"), std::string::npos);
}

TEST_F(MaterialReport, TwoSeedsOfEachGiveMeanAndSampleSd) {
  const double Ep[] = {20e9, 22e9}, Et[] = {18e9, 17e9}, pc[] = {30e6, 33e6}, pt[] = {3e6, 2.5e6};
  std::vector<RunRecord> runs;
  std::vector<SyntheticCurve> cs, ts;
  for (int s = 0; s < 2; ++s) {
    cs.push_back(curve("compression", Ep[s], 0.25, pc[s], s + 1, 1e-3 * (1 + 0.03 * s)));
    ts.push_back(curve("tension", Et[s], 0.2, pt[s], s + 1, 1e-3 * (1 - 0.02 * s)));
    runs.push_back(run_of(ts.back(), s + 1));
    runs.push_back(run_of(cs.back(), s + 1));
  }
  const nlohmann::json j = report("seeds", runs);
  ASSERT_EQ(j["kind"], "material");
  EXPECT_EQ(j["compression_runs"], 2);
  EXPECT_EQ(j["tension_runs"], 2);
  // Two values a, b: mean (a + b)/2, sample sd |a − b|/√2.
  auto expect_stat = [&](const char* key, double a, double b, double tol) {
    SCOPED_TRACE(key);
    const auto& p = j["properties"][key];
    EXPECT_NEAR(p["mean"].get<double>(), (a + b) / 2, tol);
    EXPECT_NEAR(j[key].get<double>(), (a + b) / 2, tol);
    EXPECT_NEAR(p["sd"].get<double>(), std::abs(a - b) / std::sqrt(2.0), tol);
    EXPECT_EQ(p["n"], 2);
  };
  expect_stat("E_prime", Ep[0], Ep[1], 1e-2);
  expect_stat("E", E_of(Ep[0], 0.25), E_of(Ep[1], 0.25), 1e-2);
  expect_stat("E_tension", E_of(Et[0], 0.2), E_of(Et[1], 0.2), 1e-2);
  const double sc[] = {synthetic_peak(cs[0]), synthetic_peak(cs[1])}, st[] = {synthetic_peak(ts[0]), synthetic_peak(ts[1])};
  expect_stat("sigma_c", sc[0], sc[1], 1e-6);
  expect_stat("sigma_t", st[0], st[1], 1e-6);
  // σc/σt: ratio of the means, sd r √((s_c/σc)² + (s_t/σt)²).
  const double mc = (sc[0] + sc[1]) / 2, mt = (st[0] + st[1]) / 2;
  const double sdc = std::abs(sc[0] - sc[1]) / std::sqrt(2.0), sdt = std::abs(st[0] - st[1]) / std::sqrt(2.0);
  const double r = mc / mt;
  EXPECT_NEAR(j["sigma_c_over_sigma_t"].get<double>(), r, 1e-12 * r);
  EXPECT_NEAR(j["properties"]["sigma_c_over_sigma_t"]["sd"].get<double>(),
              r * std::sqrt(sdc * sdc / (mc * mc) + sdt * sdt / (mt * mt)), 1e-12 * r);
  // Runs sorted: compression then tension, each by seed.
  ASSERT_EQ(j["runs"].size(), 4u);
  EXPECT_EQ(j["runs"][0]["source"], "compression_seed1.h5");
  EXPECT_EQ(j["runs"][3]["source"], "tension_seed2.h5");
}

TEST_F(MaterialReport, AMixedSetIsRefusedByName) {
  const RunRecord c = run_of(curve("compression", 20e9, 0.25, 30e6, 1), 1);
  SyntheticCurve o = curve("tension", 18e9, 0.2, 3e6, 1);
  o.params["rt"] *= 2;
  ReportRequest req;
  req.out_dir = scratch("mixed").string();
  dirs_.push_back(req.out_dir);
  req.sets.push_back(set_of({c, run_of(o, 1)}));
  try {
    write_report("material", req);
    FAIL() << "a set of two materials was reported as one";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("are not one material (param.rt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--kind relations"), std::string::npos) << e.what();
  }
}

// Two samples varying K_T, each with a compression and a tension run: every
// relation has 2 points, so none is fitted or drawn; the analytic relations
// are still evaluated, and eq. 111 (valid near ν = 1/2) is flagged on runs
// with ν = 0.2.
TEST_F(MaterialReport, RelationsOfTwoSamplesDrawNoFitAndFlagAnalyticErrors) {
  std::vector<RunRecord> runs;
  for (int i = 0; i < 2; ++i)
    for (const char* test : {"compression", "tension"}) {
      SyntheticCurve c = curve(test, 20e9, 0.25, std::string(test) == "compression" ? 30e6 : 3e6, i);
      c.params["kt"] = (0.3 + 0.2 * i) * 1e10;
      runs.push_back(run_of(c, 1));
    }
  const nlohmann::json j = report("two", runs);
  ASSERT_EQ(j["kind"], "relations");
  EXPECT_TRUE(j["fits"].empty()) << j["fits"].dump();
  ASSERT_FALSE(j["unfitted"].empty());
  for (const auto& [id, why] : j["unfitted"].items())
    EXPECT_NE(why.get<std::string>().find("2 point(s): a fit needs at least 3"), std::string::npos) << id << ": " << why;
  for (const auto& f : j["figures"]) EXPECT_NE(f.get<std::string>().rfind("rel_", 0), 0u) << f;
  // eq. 111: K_T/K_nc against (1 − 2ν_c) E_t/(σc − σt), by hand.
  const auto& e111 = j["analytic"]["eq111"];
  const double nu = 0.25 / 1.25, Et = E_of(20e9, 0.25);
  const double sc = synthetic_peak(curve("compression", 20e9, 0.25, 30e6, 0)), st = synthetic_peak(curve("tension", 20e9, 0.25, 3e6, 0));
  double err = 0;
  for (double kt : {0.3, 0.5}) err += std::abs((1 - 2 * nu) * Et / (sc - st) - kt) / kt / 2;
  EXPECT_NEAR(e111["mean_abs_rel_error"].get<double>(), err, 1e-9 * err);
  EXPECT_GT(err, 100.0);  // 1e4 %: the relation is far off for ν = 0.2
  EXPECT_EQ(e111["outside_validity"], 2);
  EXPECT_EQ(e111["flag"], "outside_validity");
  const std::string md = read_text(dirs_[0] / "index.md");
  EXPECT_NE(md.find("Flagged: eq. "), std::string::npos);
  EXPECT_NE(md.find("| 111 |"), std::string::npos);
  const std::string row = md.substr(md.find("| 111 |"), md.find('\n', md.find("| 111 |")) - md.find("| 111 |"));
  EXPECT_NE(row.find("⚠ outside its validity** (2 of 2 points)"), std::string::npos) << row;
}

// The same micro parameters, asked for as a relations report: said at the top.
TEST_F(MaterialReport, ARelationsReportOfOneMaterialSaysSo) {
  const nlohmann::json j = report("onemat", {run_of(curve("compression", 20e9, 0.25, 30e6, 1), 1),
                                             run_of(curve("tension", 18e9, 0.2, 3e6, 2, 1.05e-3), 2)},
                                  "relations");
  EXPECT_FALSE(j["varies_micro_parameters"].get<bool>());
  EXPECT_NE(read_text(dirs_[0] / "index.md").find("No micro parameter varies over this set"), std::string::npos);
}

TEST_F(MaterialReport, RunReportPrintsNuPrimeNotTheSlope) {
  SyntheticCurve c = curve("compression", 20e9, 0.5011, 30e6, 1);
  const fs::path dir = scratch("nu_line");
  dirs_.push_back(dir);
  ReportRequest req;
  req.out_dir = dir.string();
  req.sets.push_back(set_of({run_of(c, 1)}));
  write_report("run", req);
  const std::string md = read_text(dir / "index.md");
  const std::size_t at = md.find("| ε_lat = b − ν' ε_ax |");
  ASSERT_NE(at, std::string::npos);
  const std::string row = md.substr(at, md.find('\n', at) - at);
  EXPECT_NE(row.find("ν' = 0.5011"), std::string::npos) << row;
  EXPECT_EQ(row.find("-0.5011"), std::string::npos) << row;
}

}  // namespace
}  // namespace demlab
