// The seed-comparison rows against sets built to obey the monograph's own
// lines exactly (Table 1's E/K_nc = 0.9476 − 1.7087 ν, K_T/K_nc = 3.8945
// (2ν − 1)⁴; σc R/R_n = 0.9 and σt R/R_n = 0.25 at its conditions): every
// row must give the seed's number back, and a set moved off it must be
// flagged. The local fit is checked on a plane, where it is exact.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "reports/fit.hpp"
#include "reports/gnuplot.hpp"
#include "reports/relations.hpp"
#include "reports/report.hpp"
#include "reports/results_table.hpp"
#include "reports/seed_comparison.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab {
namespace {

constexpr double kR = 1e-3, kKn = 1e10;

double SeedTable1Line(double nu) { return 0.9476 - 1.7087 * nu; }

// The fractional part of i·a: a low-discrepancy point set in [0, 1).
double frac(int i, double a) { return i * a - std::floor(i * a); }

struct Sample {
  double nu, kn_r_rn, rt_rn, mu;
};

// Sample i of a quasi-random design over the seed's ranges.
Sample sample(int i) {
  return {0.01 + 0.43 * frac(i, 0.6180339887), std::pow(10.0, 2.0 + 3.0 * frac(i, 0.4142135624)),
          std::pow(10.0, -0.3 + 1.6 * frac(i, 0.7320508076)), 0.2 + 0.8 * frac(i, 0.2360679775)};
}

// Linear in every coordinate of the local fit, zero at the seed's point.
double drift(const Sample& s) {
  const SeedPoint p;
  return 0.05 * std::log(s.kn_r_rn / p.kn_r_rn) + 0.04 * std::log(s.rt_rn / p.rt_rn) + 0.1 * (s.mu - p.mu) +
         0.03 * std::log(3.8945 * std::pow(2 * s.nu - 1, 4) / p.kt_kn);
}

RunProperties run(TestKind test, const Sample& s, double seed, double e_scale = 1.0) {
  const bool comp = test == TestKind::compression;
  const double kt = 3.8945 * std::pow(2 * s.nu - 1, 4) * kKn;
  const double rn = kKn * kR / s.kn_r_rn;
  RunProperties r;
  r.source = cat(test_name(test), "_", s.nu, "_", seed, ".h5");
  r.dim = 2;
  r.test = test;
  r.law = "cimne_bonded";
  r.params = {{"knc", kKn}, {"knt", kKn}, {"kt", kt}, {"rn", rn}, {"rt", s.rt_rn * rn}, {"mu", s.mu}};
  r.mean_radius = kR;
  r.seed = seed;
  // Compression on Table 1's line; tension on the line through the seed's stated end points (0.68, 0.013).
  r.E = e_scale * kKn * (comp ? SeedTable1Line(s.nu) : 0.68 + (0.013 - 0.68) * 2 * s.nu);
  r.nu = s.nu;
  r.E_prime = r.E / (1 - r.nu * r.nu);
  r.nu_prime = r.nu / (1 - r.nu);
  r.peak_stress = (comp ? 0.9 : 0.25) * (1 + drift(s)) * rn / kR;
  return r;
}

std::vector<RunProperties> seed_like_set(int n, double e_scale = 1.0) {
  std::vector<RunProperties> runs;
  for (int i = 0; i < n; ++i) {
    runs.push_back(run(TestKind::compression, sample(i), 1, e_scale));
    runs.push_back(run(TestKind::tension, sample(i), 1, e_scale));
  }
  return runs;
}

const SeedRow& row(const SeedComparison& s, const std::string& id) {
  for (const SeedRow& r : s.rows)
    if (r.id == id) return r;
  throw std::runtime_error("no row " + id);
}

TEST(LocalFit, ExactOnAPlane) {
  std::vector<std::vector<double>> z;
  std::vector<double> y;
  for (int i = 0; i < 40; ++i) {
    z.push_back({frac(i, 0.618), 10 * frac(i, 0.414)});
    y.push_back(2.0 + 3.0 * z.back()[0] - 0.5 * z.back()[1]);
  }
  const LocalFit f = fit_local_linear(z, y, {0.3, 4.0}, {0.2, 2.0});
  EXPECT_NEAR(f.value, 2.0 + 0.9 - 2.0, 1e-12);
  EXPECT_NEAR(f.slope[0], 3.0, 1e-10);
  EXPECT_NEAR(f.slope[1], -0.5, 1e-10);
  EXPECT_LT(f.rmse, 1e-12);
  EXPECT_GT(f.effective_n, 3.0);
  EXPECT_LT(f.effective_n, 40.0);  // a kernel, not a global fit
}

TEST(LocalFit, BadInputIsAnInputError) {
  const std::vector<std::vector<double>> z = {{0}, {1}, {2}, {3}};
  const std::vector<double> y = {0, 1, 2, 3};
  EXPECT_THROW(fit_local_linear(z, y, {1}, {0.0}), InputError);      // bandwidth 0
  EXPECT_THROW(fit_local_linear(z, y, {1}, {1, 1}), InputError);     // one bandwidth per coordinate
  EXPECT_THROW(fit_local_linear(z, {0, 1}, {1}, {1}), InputError);   // values ≠ points
  EXPECT_THROW(fit_local_linear({{0}, {1}}, {0, 1}, {1}, {1}), InputError);  // fewer than d + 2 points
}

TEST(SeedComparison, ASetOnTheSeedsLinesGivesItsNumbersBack) {
  const SeedComparison s = compare_with_seed(seed_like_set(300));
  EXPECT_EQ(s.compression_runs, 300u);
  EXPECT_EQ(s.pairs, 300u);
  EXPECT_NEAR(row(s, "E_Kn_at_nu0.compression").demlab, 0.9476, 1e-9);
  EXPECT_NEAR(row(s, "E_Kn_at_nu05.compression").demlab, 0.9476 - 0.5 * 1.7087, 1e-9);
  EXPECT_NEAR(row(s, "R2_E_Kn_nu.compression").demlab, 1.0, 1e-12);
  EXPECT_NEAR(row(s, "E_Kn_at_nu0.tension").demlab, 0.68, 1e-9);
  EXPECT_NEAR(row(s, "E_Kn_at_nu05.tension").demlab, 0.013, 1e-9);
  EXPECT_NEAR(row(s, "KT_Kn_at_nu0.compression").demlab, 3.8945, 1e-9);
  EXPECT_NEAR(row(s, "R2_KT_Kn_nu4.compression").demlab, 1.0, 1e-12);
  // Table 1's 3.8945 against the text's 3.817: +2.03 %, inside the tolerance.
  EXPECT_NEAR(row(s, "KT_Kn_at_nu0.compression").difference, 3.8945 / 3.817 - 1, 1e-9);
  EXPECT_FALSE(row(s, "KT_Kn_at_nu0.compression").differs);
  // The asymptote: the mean E/K_nc of the runs with K_T/K_nc ≥ 3, i.e. ν ≤ (1 − (3/3.8945)^¼)/2, by hand.
  const double nu_top = 0.5 * (1 - std::pow(3 / 3.8945, 0.25));
  double sum = 0;
  int n = 0;
  for (int i = 0; i < 300; ++i)
    if (sample(i).nu <= nu_top) sum += SeedTable1Line(sample(i).nu), ++n;
  ASSERT_GT(n, 0);
  EXPECT_NEAR(row(s, "E_Kn_asymptote.compression").demlab, sum / n, 1e-12);
  EXPECT_EQ(row(s, "E_Kn_asymptote.compression").points, n);
  // The strength rows: the local fit reads the planted values at the seed's conditions exactly.
  EXPECT_NEAR(row(s, "sc_R_Rn.plateau").demlab, 0.9, 1e-9);
  EXPECT_NEAR(row(s, "st_R_Rn.plateau").demlab, 0.25, 1e-9);
  EXPECT_NEAR(row(s, "sc_st.mid").demlab, 3.6, 1e-9);
  EXPECT_NEAR(row(s, "sc_st.mid").difference, 0.0, 1e-12);  // at the top of the stated 3.5–3.6, to round-off
  EXPECT_FALSE(row(s, "sc_st.mid").differs);
  // "As K_n decreases": at K_n R/R_n = 100 (the design starts there), where the drift is −0.05 ln 10.
  const double low = 1 + 0.05 * std::log(100.0 / 1000.0);
  EXPECT_NEAR(row(s, "sc_R_Rn.low_kn").demlab, 0.9 * low, 1e-9);
  EXPECT_NEAR(row(s, "st_R_Rn.low_kn").demlab, 0.25 * low, 1e-9);
  EXPECT_TRUE(row(s, "sc_R_Rn.low_kn").differs == (std::abs(0.9 * low / 0.9476 - 1) > kSeedTolerance));
}

TEST(SeedComparison, ASetOffTheSeedIsFlagged) {
  const SeedComparison s = compare_with_seed(seed_like_set(300, 0.8));  // every E a fifth low
  const SeedRow& r = row(s, "E_Kn_at_nu0.compression");
  EXPECT_NEAR(r.demlab, 0.8 * 0.9476, 1e-9);
  EXPECT_NEAR(r.difference, 0.8 * 0.9476 / 0.95 - 1, 1e-9);
  EXPECT_TRUE(r.differs);
  EXPECT_NEAR(row(s, "KT_Kn_at_nu0.compression").demlab, 3.8945, 1e-9);  // K_T/K_nc against ν did not move
}

// §4.6.4's reading of the asymptotes, c/(c − t), needs the tension asymptote below the compression one: from
// the two rows by hand when it is, and left unevaluated, with the reason, when a set's tension runs are stiffer.
TEST(SeedComparison, TheAsymptoteRatioOnlyWhereTensionIsTheLowerAsymptote) {
  const SeedComparison s = compare_with_seed(seed_like_set(200));
  const double c = row(s, "E_Kn_asymptote.compression").demlab, t = row(s, "E_Kn_asymptote.tension").demlab;
  ASSERT_GT(c, t);
  EXPECT_NEAR(row(s, "asymptote_ratio").demlab, c / (c - t), 1e-12);
  std::vector<RunProperties> stiff = seed_like_set(200);
  for (RunProperties& r : stiff)
    if (r.test == TestKind::tension) r.E *= 2.0, r.E_prime *= 2.0;
  const SeedRow& ratio = row(compare_with_seed(stiff), "asymptote_ratio");
  EXPECT_TRUE(std::isnan(ratio.demlab));
  EXPECT_NE(ratio.skipped.find("is not below the compression one"), std::string::npos) << ratio.skipped;
}

TEST(SeedComparison, StrengthRowsOutsideTheSetSayWhy) {
  std::vector<RunProperties> runs;
  for (int i = 0; i < 50; ++i) {
    Sample s = sample(i);
    s.rt_rn = 1 + 3 * frac(i, 0.73);  // 1–4: the seed's R_T/R_n = 10 is outside
    runs.push_back(run(TestKind::compression, s, 1));
    runs.push_back(run(TestKind::tension, s, 1));
  }
  const SeedComparison s = compare_with_seed(runs);
  const SeedRow& r = row(s, "sc_R_Rn.plateau");
  EXPECT_TRUE(std::isnan(r.demlab));
  EXPECT_NE(r.skipped.find("R_T/R_n = 10 lies outside"), std::string::npos) << r.skipped;
}

TEST(PairRuns, PairsTheSameSpecimenSeedFirst) {
  // Three packings of one sample, the tension runs listed in another order:
  // each compression must meet the tension run of its own packing.
  std::vector<RunProperties> runs;
  for (double seed : {1.0, 2.0, 3.0}) runs.push_back(run(TestKind::compression, sample(1), seed));
  for (double seed : {3.0, 1.0, 2.0}) runs.push_back(run(TestKind::tension, sample(1), seed));
  std::vector<const RunProperties*> ptrs;
  for (const RunProperties& r : runs) ptrs.push_back(&r);
  const RunPairs p = pair_runs(ptrs);
  ASSERT_EQ(p.pairs.size(), 3u);
  for (const auto& [c, t] : p.pairs) EXPECT_EQ(c->seed, t->seed);
  EXPECT_EQ(p.unpaired_compression + p.unpaired_tension, 0u);
}

TEST(SeedReport, WritesTheTableAndTheFigures) {
  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("demlab_seed_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ReportRequest req;
  req.out_dir = dir.string();
  RunSet set;
  set.label = "synthetic atlas";
  for (int i = 0; i < 12; ++i)
    for (const char* test : {"compression", "tension"}) {
      testing::SyntheticCurve c;
      c.test = test;
      c.params["kt"] = (0.1 + 0.3 * i) * 1e10;
      c.params["rt"] = (1 + i) * 1e4;
      c.nu_prime = 0.4 - 0.02 * i;
      c.E_prime = (0.3 + 0.05 * i) * 1e10;
      c.source = cat(test, i, ".h5");
      set.runs.push_back(testing::make_synthetic_run(c));
    }
  req.sets.push_back(set);
  const ReportResult res = write_report("seed", req);
  EXPECT_EQ(res.runs_used, 24u);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["kind"], "seed");
  EXPECT_EQ(j["pairs"].get<int>(), 12);
  bool found = false;
  for (const auto& r : j["rows"])
    if (r["id"] == "KT_Kn_at_nu0.compression") found = r["demlab"].is_number();
  EXPECT_TRUE(found);
  for (const auto& name : j["figures"]) EXPECT_TRUE(read_png_header((dir / name.get<std::string>()).string()).valid) << name;
  EXPECT_GE(j["figures"].size(), 6u);
  std::ifstream md(dir / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("The seed's numbers beside demlab's"), std::string::npos);
  fs::remove_all(dir);
}

// A set written as a sweep's results.csv (the columns study/sweep.cpp writes,
// numbers as %.17g) and read back gives the same comparison, row for row:
// the table is a complete stand-in for the run files of a seed report.
std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::filesystem::path write_results_table(const std::vector<RunProperties>& runs, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".csv");
  std::ofstream out(path);
  out << "sample,packing,specimen_seed,knc_r_rn,knc,knt,kt,rn,rt,mu";
  const char* run_cols[] = {"ok", "E_prime", "nu_prime", "E", "nu", "peak", "strain_at_peak", "elastic_limit_stress",
                            "porosity", "complete"};
  for (const char* label : {"compression", "tension"})
    for (const char* c : run_cols) out << "," << label << "." << c;
  out << "\n";
  for (size_t k = 0; k + 1 < runs.size(); k += 2) {  // seed_like_set: compression then tension of one sample
    const RunProperties& c = runs[k];
    const auto& p = c.params;
    out << k / 2 << ",0," << g17(c.seed) << "," << g17(p.at("knc") * c.mean_radius / p.at("rn"));
    for (const char* n : {"knc", "knt", "kt", "rn", "rt", "mu"}) out << "," << g17(p.at(n));
    for (const RunProperties* r : {&runs[k], &runs[k + 1]}) {
      const bool comp = r->test == TestKind::compression;
      const bool ok = comp || k != 0;  // the first tension row has no linear part: counted, not read
      out << "," << (ok ? "1" : "0") << "," << g17(r->E_prime) << "," << g17(r->nu_prime) << "," << g17(r->E) << ","
          << g17(r->nu) << "," << g17(comp ? -r->peak_stress : r->peak_stress) << "," << (comp ? "-0.001" : "0.0001")
          << "," << g17(0.9 * r->peak_stress) << ",0.18,1";
    }
    out << "\n";
  }
  return path;
}

TEST(ResultsTable, ASetWrittenAsASweepTableGivesTheSameComparison) {
  std::vector<RunProperties> runs = seed_like_set(200);
  const auto path = write_results_table(runs, "demlab_seed_table");
  const ResultsTableRuns t = read_results_table(path.string());
  ASSERT_EQ(t.runs.size(), runs.size() - 1);
  runs.erase(runs.begin() + 1);  // the tension run the table marks as without a result
  ASSERT_EQ(t.notes.size(), 2u);
  EXPECT_NE(t.notes[1].find("tension: 199 run(s) read, 1 row(s) without a result"), std::string::npos) << t.notes[1];
  EXPECT_EQ(t.runs[0].test, TestKind::compression);
  EXPECT_EQ(t.runs[1].test, TestKind::compression);  // row 0's tension was left out
  EXPECT_EQ(t.runs[2].test, TestKind::tension);
  EXPECT_NEAR(t.runs[0].mean_radius, kR, 1e-15);  // from knc_r_rn R_n / K_nc
  EXPECT_EQ(t.runs[0].meta.at("porosity"), 0.18);
  const SeedComparison a = compare_with_seed(runs), b = compare_with_seed(t.runs);
  EXPECT_EQ(a.pairs, b.pairs);
  EXPECT_EQ(a.pairs, 199u);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t k = 0; k < a.rows.size(); ++k) {
    if (std::isnan(a.rows[k].demlab)) {
      EXPECT_TRUE(std::isnan(b.rows[k].demlab)) << a.rows[k].id;
      continue;
    }
    EXPECT_NEAR(b.rows[k].demlab, a.rows[k].demlab, 1e-9 * std::abs(a.rows[k].demlab)) << a.rows[k].id;
  }
  std::filesystem::remove(path);
}

TEST(ResultsTable, BadTablesAreNamed) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / ("demlab_bad_table_" + std::to_string(::getpid()) + ".csv");
  auto fails = [&](const std::string& text, const ResultsTableOptions& o, const std::string& message) {
    std::ofstream(p) << text;
    EXPECT_THAT([&] { read_results_table(p.string(), o); }, ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(message)))
        << message;
  };
  const std::string head =
      "specimen_seed,knc_r_rn,knc,knt,kt,rn,rt,mu,compression.ok,compression.E_prime,compression.nu_prime,compression.E,"
      "compression.nu,compression.peak,compression.strain_at_peak,compression.elastic_limit_stress\n";
  const std::string row = "1,1000,1e10,1e10,3e9,1e4,4e4,0.5,1,1e10,0.3,9e9,0.2,-3e7,-0.003,-2e7\n";
  fails("a,b\n1,2\n", {}, "no '<protocol>.ok' column");
  fails("compression.ok,specimen_seed\n1,1\n", {}, "no column 'compression.E_prime'");
  fails(head + "1,1000,1e10,1e10,3e9,abc,4e4,0.5,1,1e10,0.3,9e9,0.2,-3e7,-0.003,-2e7\n", {}, "line 2 column 'rn': 'abc'");
  fails(head + "1,1000\n", {}, "line 2: 2 cells, expected 16");
  ResultsTableOptions three;
  three.dim = 4;
  fails(head + row, three, "--dim = 4, expected 2 or 3");
  ResultsTableOptions bad_r;
  bad_r.radius = -1;
  fails(head + row, bad_r, "--radius = -1 m, expected > 0");
  const std::string no_group =
      "specimen_seed,knc,knt,kt,rn,rt,mu,compression.ok,compression.E_prime,compression.nu_prime,compression.E,"
      "compression.nu,compression.peak,compression.strain_at_peak,compression.elastic_limit_stress\n";
  fails(no_group + "1,1e10,1e10,3e9,1e4,4e4,0.5,1,1e10,0.3,9e9,0.2,-3e7,-0.003,-2e7\n", {}, "no column 'knc_r_rn'");
  EXPECT_THAT([] { read_results_table("/nonexistent/results.csv"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("cannot be read")));
  std::ofstream(p) << head << row;
  ResultsTableOptions given;
  given.radius = 2e-3;
  EXPECT_EQ(read_results_table(p.string(), given).runs.at(0).mean_radius, 2e-3);
  fs::remove(p);
}

}  // namespace
}  // namespace demlab
