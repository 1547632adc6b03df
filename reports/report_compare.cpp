// The `compare` report: two sets of runs (two materials, two engine
// versions, before/after a change) side by side: each property's mean and
// spread per set and their relative difference, the loading curves of both
// sets on one figure, and each relation fitted in both sets overlaid.
#include <cmath>
#include <filesystem>
#include <map>

#include "engine/core/error.hpp"
#include "reports/material.hpp"
#include "reports/report_parts.hpp"

namespace demlab::report {
namespace {

// Mean and sample sd of a property over a set (reports/material.hpp).
SampleStat stat(const std::vector<RunProperties>& runs, double (*get)(const RunProperties&)) {
  std::vector<double> v;
  for (const RunProperties& p : runs) v.push_back(get(p));
  return sample_stat(v);
}

struct Property {
  const char* key;
  const char* label;
  bool is_stress;
  double (*get)(const RunProperties&);
};

const Property kProperties[] = {
    {"E_prime", "E'", true, [](const RunProperties& p) { return p.E_prime; }},
    {"nu_prime", "ν'", false, [](const RunProperties& p) { return p.nu_prime; }},
    {"E", "E", true, [](const RunProperties& p) { return p.E; }},
    {"nu", "ν", false, [](const RunProperties& p) { return p.nu; }},
    {"sigma_c", "σc", true, [](const RunProperties& p) { return p.sigma_c(); }},
    {"sigma_t", "σt", true, [](const RunProperties& p) { return p.sigma_t(); }},
};

}  // namespace

ReportResult write_compare_report(const ReportRequest& req) {
  ReportResult res;
  std::vector<std::vector<RunProperties>> props(2);
  std::vector<std::vector<const RunRecord*>> used(2);
  std::vector<RelationStudy> studies(2);
  std::vector<std::string> labels;
  for (int k = 0; k < 2; ++k) {
    const RunSet& set = req.sets.at(static_cast<std::size_t>(k));
    labels.push_back(set.label.empty() ? std::string(k ? "B" : "A") : set.label);
    for (const SkippedRun& s : set.skipped) res.skipped.push_back({labels[k] + ": " + s.path, s.reason});
    std::vector<SkippedRun> skipped;
    props[k] = extract_set(set, req.options.extract, skipped, &used[k]);
    for (const SkippedRun& s : skipped) res.skipped.push_back({labels[k] + ": " + s.path, s.reason});
    if (props[k].empty()) input_error("compare: set '", labels[k], "' has no usable run (", set.runs.size() + set.skipped.size(), " input(s))");
    studies[k] = study_relations(props[k]);
    res.runs_used += props[k].size();
  }
  const int w = req.options.width, h = req.options.height;

  std::vector<Figure> figures;
  {
    std::vector<const RunRecord*> all = used[0];
    all.insert(all.end(), used[1].begin(), used[1].end());
    std::vector<std::string> styles;
    for (std::size_t i = 0; i < used[0].size(); ++i) styles.push_back("lines lw 1.5 lc rgb '#1f77b4'");
    for (std::size_t i = 0; i < used[1].size(); ++i) styles.push_back("lines lw 1.5 dt 2 lc rgb '#d62728'");
    Figure f = curves_figure("curves", "Stress–strain: " + labels[0] + " (solid) against " + labels[1] + " (dashed)", all, styles, w, h);
    for (std::size_t i = 0; i < f.series.size(); ++i) f.series[i].title = (i < used[0].size() ? labels[0] : labels[1]) + ": " + f.series[i].title;
    figures.push_back(f);
  }
  // Each relation present in both sets, overlaid.
  std::map<std::string, const Relation*> in_b;
  for (const Relation& r : studies[1].relations) in_b[r.id] = &r;
  std::vector<std::string> shared;
  for (const Relation& a : studies[0].relations) {
    auto it = in_b.find(a.id);
    if (it == in_b.end()) continue;
    const Relation& b = *it->second;
    if (!a.drawn() && !b.drawn()) continue;
    shared.push_back(a.id);
    Figure f = relation_figure(relation_file_name(a.id), a, w, h);
    f.title = a.title + ": " + labels[0] + " and " + labels[1];
    f.series.resize(a.fitted ? 2 : 1);  // drop A's analytic overlays: two sets of them would be unreadable
    f.series[0].title = labels[0] + " simulated";
    if (a.fitted) f.series[1].title = labels[0] + " " + model_name(a.fit.model) + " fit (R² = " + num(a.fit.r2, 4) + ")";
    f.series.push_back({labels[1] + " simulated", b.x, b.y, "points pt 5 ps 1.2 lc rgb '#9467bd'"});
    if (b.fitted) {
      const double lo = *std::min_element(b.x.begin(), b.x.end()), hi = *std::max_element(b.x.begin(), b.x.end());
      f.series.push_back(fit_series(b.fit, lo, hi, labels[1] + " " + model_name(b.fit.model) + " fit (R² = " + num(b.fit.r2, 4) + ")",
                                    "lines lw 2 dt 2 lc rgb '#ff7f0e'"));
    }
    figures.push_back(f);
  }
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  nlohmann::json j;
  j["kind"] = "compare";
  j["sign_convention"] = "tension positive; sigma_c and sigma_t are magnitudes";
  nlohmann::json sets = nlohmann::json::array();
  for (int k = 0; k < 2; ++k) {
    nlohmann::json s;
    s["label"] = labels[k];
    nlohmann::json runs = nlohmann::json::array();
    for (const RunProperties& p : props[k]) runs.push_back(run_json(p));
    s["runs"] = runs;
    nlohmann::json mean = nlohmann::json::object(), sd = nlohmann::json::object();
    for (const Property& q : kProperties) {
      const SampleStat st = stat(props[k], q.get);
      mean[q.key] = jnum(st.mean);
      sd[q.key] = jnum(st.sd);
    }
    s["mean"] = mean;
    s["std"] = sd;
    s["relations"] = study_json(studies[k]);
    sets.push_back(s);
  }
  j["sets"] = sets;
  nlohmann::json diff = nlohmann::json::object();
  std::string table = "| property | " + labels[0] + " mean ± sd (n) | " + labels[1] + " mean ± sd (n) | (" + labels[1] + " − " +
                      labels[0] + ")/" + labels[0] + " |\n|---|---|---|---|\n";
  for (const Property& q : kProperties) {
    const SampleStat a = stat(props[0], q.get), b = stat(props[1], q.get);
    const double d = (b.mean - a.mean) / std::abs(a.mean);
    diff[q.key] = jnum(d);
    auto show = [&](const SampleStat& s) {
      return (q.is_stress ? stress(s.mean) : num(s.mean)) + " ± " + (q.is_stress ? stress(s.sd) : num(s.sd)) + " (" +
             std::to_string(s.n) + ")";
    };
    table += std::string("| ") + q.label + " | " + show(a) + " | " + show(b) + " | " +
             (std::isfinite(d) ? num(100 * d, 3) + " %" : std::string("–")) + " |\n";
  }
  j["relative_difference"] = diff;
  j["skipped"] = skipped_json(res.skipped);
  nlohmann::json figs = nlohmann::json::array();
  for (const Figure& f : figures) figs.push_back(f.name + ".png");
  j["figures"] = figs;

  std::string md = "# Comparison: " + labels[0] + " against " + labels[1] + "\n\n";
  md += cat("- ", labels[0], ": ", props[0].size(), " run(s); ", labels[1], ": ", props[1].size(), " run(s); ", res.skipped.size(),
            " input(s) skipped\n- sign convention: tension positive; strengths are magnitudes\n\n");
  md += md_skipped(res.skipped);
  md += "## Properties\n\n" + table + "\n";
  for (int k = 0; k < 2; ++k) md += "## Runs of " + labels[k] + "\n\n" + md_runs_table(props[k]) + "\n";
  for (int k = 0; k < 2; ++k) md += "## Fitted relations of " + labels[k] + "\n\n" + md_fits_table(studies[k].relations) + "\n";
  md += "## Figures\n\n";
  for (const Figure& f : figures) md += md_figure(f.name + ".png", f.title);

  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
