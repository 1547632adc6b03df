// The `seed` report: a relation atlas (a sweep's run files) against the
// monograph's micro–macro study (§4.6–4.7): its figures 23–35, 38–41 and
// 42–55 redrawn from the atlas with the seed's own lines, and one table of
// the seed's stated numbers beside demlab's (reports/seed_comparison.hpp).
#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "reports/report_parts.hpp"
#include "reports/seed_comparison.hpp"
#include "study/seed_relations.hpp"

namespace demlab::report {
namespace {

const char* kBlue = "points pt 7 ps 0.9 lc rgb '#1f77b4'";
const char* kOrange = "points pt 5 ps 0.9 lc rgb '#ff7f0e'";
const char* kSeedLine = "lines lw 2 dt 2 lc rgb '#2ca02c'";
const char* kSeedLine2 = "lines lw 2 dt 2 lc rgb '#9467bd'";
const char* kFitLine = "lines lw 2 lc rgb '#d62728'";
const char* kLocalLine = "linespoints pt 6 ps 0.8 lw 2 lc rgb '#d62728'";

struct TestPoints {
  std::vector<double> kt, ek, nu, nu4, ek_apparent, nu_apparent;
};

TestPoints points_of(const std::vector<RunProperties>& runs, TestKind test, int dim) {
  TestPoints p;
  for (const RunProperties& r : runs) {
    if (r.test != test || r.dim != dim) continue;
    const RunGroups g = groups_of(r);
    if (!std::isfinite(g.stiffness) || !(g.kt_kn > 0) || !std::isfinite(r.nu)) continue;
    p.kt.push_back(g.kt_kn);
    p.ek.push_back(g.stiffness);
    p.nu.push_back(r.nu);
    p.nu4.push_back(std::pow(2 * r.nu - 1, 4));
    p.ek_apparent.push_back(r.E_prime / r.E * g.stiffness);
    p.nu_apparent.push_back(r.nu_prime);
  }
  return p;
}

// The seed's elastic lines as curves in ν over [0, ½]: compression from
// Table 1 (E/K_nc = 0.9476 − 1.7087 ν, K_T/K_nc = 3.8945 (2ν − 1)⁴), tension
// through its stated end points (E/K_nt 0.68 → 0.013, K_T/K_nt = 4.66 (2ν − 1)⁴).
struct SeedElastic {
  std::vector<double> nu, ek, kt, nu4;
};
SeedElastic seed_elastic(bool compression) {
  SeedElastic s;
  for (int i = 0; i <= 50; ++i) {
    const double nu = 0.5 * i / 50.0;
    const double ek = compression ? SeedTable1::kEknc0 - SeedTable1::kEkncSlope * nu : 0.68 + (0.013 - 0.68) * 2 * nu;
    const double c = compression ? SeedTable1::kKtKnc : 4.66;
    s.nu.push_back(nu);
    s.ek.push_back(ek);
    s.nu4.push_back(std::pow(2 * nu - 1, 4));
    s.kt.push_back(c * std::pow(2 * nu - 1, 4));
  }
  return s;
}

Figure base(const std::string& name, const std::string& title, const std::string& x, const std::string& y, int w, int h) {
  Figure f;
  f.name = name;
  f.title = title;
  f.xlabel = x;
  f.ylabel = y;
  f.width = w;
  f.height = h;
  f.key = "top right";
  return f;
}

// The part of a seed curve over the data's K_T/K_n range, for a logarithmic
// axis (the curve reaches K_T/K_n = 0 at ν = ½).
PlotSeries within(PlotSeries s, const std::vector<double>& data_x) {
  const double lo = data_x.empty() ? 1e-3 : 0.5 * *std::min_element(data_x.begin(), data_x.end());
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (!(s.x[i] >= lo)) s.x[i] = s.y[i] = NAN;
  return s;
}

std::vector<Figure> elastic_figures(const std::vector<RunProperties>& runs, const SeedComparison& cmp, int w, int h) {
  const TestPoints c = points_of(runs, TestKind::compression, 2), t = points_of(runs, TestKind::tension, 2);
  const SeedElastic sc = seed_elastic(true), st = seed_elastic(false);
  std::vector<Figure> out;

  Figure f23 = base("seed_fig23_30_E", "E/K_n against K_T/K_n (seed figs. 23, 30, 33)", "K_T/K_n [-]", "E/K_n [-]", w, h);
  f23.logx = true;
  f23.key = "bottom right";
  f23.series.push_back({"demlab compression", c.kt, c.ek, kBlue});
  f23.series.push_back({"demlab tension", t.kt, t.ek, kOrange});
  f23.series.push_back(within({"seed compression (Table 1)", sc.kt, sc.ek, kSeedLine}, c.kt));
  f23.series.push_back(within({"seed tension (stated end points)", st.kt, st.ek, kSeedLine2}, c.kt));
  out.push_back(f23);

  Figure f23n = base("seed_fig23_30_nu", "ν against K_T/K_n (seed figs. 23, 30, 33)", "K_T/K_n [-]", "ν [-]", w, h);
  f23n.logx = true;
  f23n.series.push_back({"demlab compression", c.kt, c.nu, kBlue});
  f23n.series.push_back({"demlab tension", t.kt, t.nu, kOrange});
  f23n.series.push_back(within({"seed compression (Table 1)", sc.kt, sc.nu, kSeedLine}, c.kt));
  f23n.series.push_back(within({"seed tension (stated end points)", st.kt, st.nu, kSeedLine2}, c.kt));
  out.push_back(f23n);

  Figure f34 = base("seed_fig34", "E/K_n against ν (seed figs. 24, 25, 31, 34)", "ν [-]", "E/K_n [-]", w, h);
  f34.series.push_back({"demlab compression", c.nu, c.ek, kBlue});
  f34.series.push_back({"demlab tension", t.nu, t.ek, kOrange});
  for (int k = 0; k < 2; ++k)
    if (cmp.e_nu_fitted[k])
      f34.series.push_back(fit_series(cmp.e_nu[k], 0.0, 0.5,
                                      cat("demlab fit, ", k ? "tension" : "compression", " (R² = ", num(cmp.e_nu[k].r2, 3), ")"),
                                      kFitLine));
  f34.series.push_back({"seed compression", sc.nu, sc.ek, kSeedLine});
  f34.series.push_back({"seed tension", st.nu, st.ek, kSeedLine2});
  out.push_back(f34);

  Figure f35 = base("seed_fig35", "K_T/K_n against (2ν − 1)^4 (seed figs. 29, 35)", "(2ν − 1)^4 [-]", "K_T/K_n [-]", w, h);
  f35.key = "top left";
  f35.series.push_back({"demlab compression", c.nu4, c.kt, kBlue});
  f35.series.push_back({"demlab tension", t.nu4, t.kt, kOrange});
  for (int k = 0; k < 2; ++k)
    if (cmp.kt_nu4_fitted[k])
      f35.series.push_back(fit_series(cmp.kt_nu4[k], 0.0, 1.0,
                                      cat("demlab, ", k ? "tension" : "compression", ": K_T/K_n = ",
                                          num(cmp.kt_nu4[k].coefficients[1], 4), " (2ν − 1)^4"),
                                      kFitLine));
  f35.series.push_back({"seed compression: 3.8945 (2ν − 1)^4", sc.nu4, sc.kt, kSeedLine});
  f35.series.push_back({"seed tension: 4.66 (2ν − 1)^4", st.nu4, st.kt, kSeedLine2});
  out.push_back(f35);

  // Figs. 38–41: the 2D apparent constants, the seed's 2D → 3D route (E = E'(1 − ν'²), ν = ν'/(1 + ν')), and
  // real 3D runs when the set has them (E R/K_n: one more factor of R, reports/relations.hpp).
  const TestPoints c3 = points_of(runs, TestKind::compression, 3);
  Figure f38 = base("seed_fig38_41_E", "E/K_n in 2D and 3D, compression (seed figs. 38–41)", "K_T/K_n [-]", "E/K_n [-]", w, h);
  f38.logx = true;
  f38.key = "bottom right";
  f38.series.push_back({"2D apparent E'/K_n", c.kt, c.ek_apparent, kBlue});
  f38.series.push_back({"2D via the seed's route E = E'(1 − ν'^2)", c.kt, c.ek, kOrange});
  if (!c3.kt.empty()) f38.series.push_back({"3D runs (E R/K_n)", c3.kt, c3.ek, "points pt 9 ps 1.0 lc rgb '#2ca02c'"});
  out.push_back(f38);
  Figure f38n = base("seed_fig38_41_nu", "ν in 2D and 3D, compression (seed figs. 38–41)", "K_T/K_n [-]", "ν [-]", w, h);
  f38n.logx = true;
  f38n.series.push_back({"2D apparent ν'", c.kt, c.nu_apparent, kBlue});
  f38n.series.push_back({"2D via the seed's route ν = ν'/(1 + ν')", c.kt, c.nu, kOrange});
  if (!c3.kt.empty()) f38n.series.push_back({"3D runs", c3.kt, c3.nu, "points pt 9 ps 1.0 lc rgb '#2ca02c'"});
  out.push_back(f38n);
  return out;
}

// Samples x over [lo, hi], geometric for a logarithmic axis.
std::vector<double> axis(double lo, double hi, bool log, int n = 21) {
  std::vector<double> xs;
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / (n - 1);
    xs.push_back(log ? lo * std::pow(hi / lo, u) : lo + (hi - lo) * u);
  }
  return xs;
}

PlotSeries level(const std::string& title, double lo, double hi, double v, const char* style) {
  return {title, {lo, hi}, {v, v}, style};
}

std::vector<Figure> strength_figures(const std::vector<RunProperties>& runs, int w, int h) {
  struct Axis {
    const char* group;
    const char* label;
    bool log;
  };
  const Axis kn{"kn_r_rn", "K_n R/R_n [-]", true}, rt{"rt_rn", "R_T/R_n [-]", true}, mu{"mu", "μ [-]", false};
  // The pairs' x ranges (compression groups), and their points.
  std::vector<double> x_kn, x_rt, x_mu, sc, st, ratio;
  for (const auto& [c, t] : [&] {
         std::vector<const RunProperties*> ptrs;
         for (const RunProperties& r : runs)
           if (r.dim == 2) ptrs.push_back(&r);
         return pair_runs(ptrs).pairs;
       }()) {
    const RunGroups gc = groups_of(*c), gt = groups_of(*t);
    x_kn.push_back(gc.kn_r_rn);
    x_rt.push_back(gc.rt_rn);
    x_mu.push_back(micro_param(*c, ParamRole::friction));
    sc.push_back(gc.strength);
    st.push_back(gt.strength);
    ratio.push_back(gc.strength / gt.strength);
  }
  std::vector<Figure> out;
  if (x_kn.size() < 6) return out;
  auto range = [](const std::vector<double>& v) { return std::make_pair(*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())); };
  struct Spec {
    const char* name;
    const char* title;
    Axis ax;
    const std::vector<double>* x;
  };
  const Spec specs[] = {{"seed_fig42_45", "Strength against K_n R/R_n (seed figs. 42–45)", kn, &x_kn},
                        {"seed_fig48_51", "Strength against R_T/R_n (seed figs. 48–51)", rt, &x_rt},
                        {"seed_fig52", "Strength against μ (seed fig. 52)", mu, &x_mu}};
  for (const Spec& sp : specs) {
    const auto [lo, hi] = range(*sp.x);
    if (!(hi > lo)) continue;
    const std::vector<double> xs = axis(lo, hi, sp.ax.log);
    Figure f = base(sp.name, cat(sp.title, "; lines at the seed's conditions"), sp.ax.label, "σ R/R_n [-]", w, h);
    f.logx = sp.ax.log;
    f.key = "top left font ',9'";
    f.extra.push_back("set yrange [0:1.2]");
    f.series.push_back({"demlab σc R/R_n (all pairs)", *sp.x, sc, kBlue});
    f.series.push_back({"demlab σt R/R_n (all pairs)", *sp.x, st, kOrange});
    const SeedCurve csc = seed_strength_curve(runs, sp.ax.group, "sc", xs), cst = seed_strength_curve(runs, sp.ax.group, "st", xs);
    f.series.push_back({"σc R/R_n, local fit at the seed's conditions", csc.x, csc.y, kLocalLine});
    f.series.push_back({"σt R/R_n, local fit at the seed's conditions", cst.x, cst.y, "linespoints pt 4 ps 0.8 lw 2 lc rgb '#8c564b'"});
    f.series.push_back(level("seed σc R/R_n ≈ 0.9", lo, hi, 0.9, kSeedLine));
    f.series.push_back(level("seed σt R/R_n ≈ 0.25", lo, hi, 0.25, kSeedLine2));
    out.push_back(f);
  }
  const Spec ratio_specs[] = {{"seed_fig46_47", "σ_c/σ_t against K_n R/R_n (seed figs. 46–47)", kn, &x_kn},
                              {"seed_fig53_55", "σ_c/σ_t against R_T/R_n (seed figs. 53–55)", rt, &x_rt}};
  for (const Spec& sp : ratio_specs) {
    const auto [lo, hi] = range(*sp.x);
    if (!(hi > lo)) continue;
    const std::vector<double> xs = axis(lo, hi, sp.ax.log);
    Figure f = base(sp.name, cat(sp.title, "; line at the seed's conditions"), sp.ax.label, "σ_c/σ_t [-]", w, h);
    f.logx = sp.ax.log;
    f.key = "top left font ',9'";
    f.series.push_back({"demlab (all pairs)", *sp.x, ratio, kBlue});
    const SeedCurve cr = seed_strength_curve(runs, sp.ax.group, "ratio", xs);
    f.series.push_back({"local fit at the seed's conditions", cr.x, cr.y, kLocalLine});
    f.series.push_back(level("seed σc/σt ≈ 3.5–3.6", lo, hi, 3.55, kSeedLine));
    out.push_back(f);
  }
  return out;
}

std::string md_seed_table(const SeedComparison& s) {
  std::string md = "| quantity | seed | where | demlab | difference | read as | points |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const SeedRow& r : s.rows) {
    const std::string seed = r.seed_lo == r.seed_hi ? num(r.seed_lo) : num(r.seed_lo) + "–" + num(r.seed_hi);
    const std::string diff = !std::isfinite(r.demlab) ? "–"
                             : r.difference == 0.0    ? "inside"
                                                      : cat(r.difference > 0 ? "+" : "", num(100 * r.difference, 3), " %",
                                                            r.differs ? " **(> 10 %)**" : "");
    md += cat("| ", r.quantity, " | ", seed, " | ", r.source, " | ", std::isfinite(r.demlab) ? num(r.demlab) : "–", " | ", diff,
              " | ", r.skipped.empty() ? r.estimator : "not evaluated: " + r.skipped, " | ", num(r.points, 3), " |\n");
  }
  return md;
}

nlohmann::json seed_json(const SeedComparison& s) {
  nlohmann::json rows = nlohmann::json::array();
  for (const SeedRow& r : s.rows)
    rows.push_back({{"id", r.id}, {"quantity", r.quantity}, {"source", r.source}, {"seed_lo", r.seed_lo}, {"seed_hi", r.seed_hi},
                    {"demlab", jnum(r.demlab)}, {"difference", jnum(r.difference)}, {"differs", r.differs},
                    {"estimator", r.estimator}, {"points", r.points}, {"skipped", r.skipped}});
  return rows;
}

}  // namespace

ReportResult write_seed_report(const ReportRequest& req) {
  const RunSet& set = req.sets.at(0);
  ReportResult res;
  res.skipped = set.skipped;
  std::vector<RunProperties> props = extract_set(set, req.options.extract, res.skipped);
  props.insert(props.end(), set.tabled.begin(), set.tabled.end());
  if (props.empty()) no_usable_run(set, res.skipped);
  res.runs_used = props.size();
  const SeedComparison cmp = compare_with_seed(props);
  if (cmp.compression_runs + cmp.tension_runs == 0)
    input_error("seed report: none of the ", props.size(), " run(s) is 2D; the seed's study is of discs (give the 2D atlas)");
  const int w = req.options.width, h = req.options.height;
  std::vector<Figure> figures = elastic_figures(props, cmp, w, h);
  for (Figure& f : strength_figures(props, w, h)) figures.push_back(std::move(f));
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  std::size_t differing = 0, evaluated = 0;
  for (const SeedRow& r : cmp.rows) evaluated += std::isfinite(r.demlab), differing += r.differs;
  nlohmann::json j;
  j["kind"] = "seed";
  j["label"] = set.label;
  j["compression_runs"] = cmp.compression_runs;
  j["tension_runs"] = cmp.tension_runs;
  j["pairs"] = cmp.pairs;
  j["tolerance"] = kSeedTolerance;
  j["rows"] = seed_json(cmp);
  std::vector<std::string> notes = set.tabled_notes;
  notes.insert(notes.end(), cmp.notes.begin(), cmp.notes.end());
  j["notes"] = notes;
  j["skipped"] = skipped_json(res.skipped);
  nlohmann::json figs = nlohmann::json::array();
  for (const Figure& f : figures) figs.push_back(f.name + ".png");
  j["figures"] = figs;

  std::string md = "# Seed-comparison report" + (set.label.empty() ? std::string() : ": " + set.label) + "\n\n";
  md += cat("- ", cmp.compression_runs, " compression and ", cmp.tension_runs, " tension 2D runs, ", cmp.pairs,
            " compression/tension pairs (same micro parameters and specimen seed); ", res.skipped.size(), " input(s) skipped\n",
            "- the seed is the monograph (CIMNE M93) §4.6–4.7; its elastic numbers come from one-factor studies at "
            "K_nc = K_nt, its strength numbers at K_T/K_n = 1, R_T/R_n = 10, μ = 0.839\n",
            "- E and ν are plane-strain converted (ν = ν'/(1+ν'), E = E'(1−ν²)); K_n is K_nc in compression, K_nt in "
            "tension; strength groups σ R/R_n with R the mean radius\n",
            "- ", evaluated, " of ", cmp.rows.size(), " rows evaluated, ", differing, " differ from the seed by more than ",
            num(100 * kSeedTolerance, 2), " % (outside its stated value or range)\n\n");
  md += md_skipped(res.skipped);
  md += "## The seed's numbers beside demlab's\n\n" + md_seed_table(cmp) + "\n";
  md += "A row that differs is a finding to explain by experiment (another packing, specimen size or loading rate), "
        "not a test failure: docs/seed-comparison.md keeps the causes found so far.\n\n";
  md += md_notes(notes);
  md += md_figures(figures);
  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
