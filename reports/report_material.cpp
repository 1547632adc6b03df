// The `material` report: the compression and tension runs of one material
// (seeds may differ) summarised as the material's E', ν', E, ν, σc, σt,
// σc/σt and elastic limits, mean ± sd over the runs of each test, beside the
// material file's targets; both tests' loading curves on one figure. What
// counts as one material and how each number is summarised: reports/material.hpp.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "engine/core/error.hpp"
#include "reports/material.hpp"
#include "reports/report_parts.hpp"

namespace demlab::report {
namespace {

double seed_of(const RunRecord& r) {
  auto it = r.number.find("seed");
  return it == r.number.end() ? NAN : it->second;
}

// The material file's target for a summary key (meta.target_*), NaN when the
// runs carry none; E' and ν' by the inverse of the plane-strain conversion in 2D.
double target_of(const RunRecord& r, const std::string& key) {
  const double E = r.meta_or_nan("target_E"), nu = r.meta_or_nan("target_nu");
  const bool plane = r.number.count("dim") && r.number.at("dim") == 2.0;
  if (key == "E_prime") return plane ? E / (1 - nu * nu) : E;  // E' = E/(1 − ν²)
  if (key == "nu_prime") return plane ? nu / (1 - nu) : nu;    // ν' = ν/(1 − ν)
  if (key == "sigma_c_over_sigma_t") return r.meta_or_nan("target_sigma_c") / r.meta_or_nan("target_sigma_t");
  for (const char* k : {"E", "nu", "sigma_c", "sigma_t", "E_tension"})
    if (key == k) return r.meta_or_nan(std::string("target_") + k);
  return NAN;
}

// "12.3 ± 0.4 GPa", "0.2311 ± 0.0120", "12.3 GPa" for one run.
std::string mean_sd(const MaterialProperty& p) {
  const SampleStat& s = p.stat;
  if (!std::isfinite(s.mean)) return "–";
  if (std::string(p.unit) == "Pa") {
    const Unit u = stress_unit(s.mean);
    return num(s.mean / u.scale) + (std::isfinite(s.sd) ? " ± " + num(s.sd / u.scale, 2) : "") + " " + u.name;
  }
  return num(s.mean) + (std::isfinite(s.sd) ? " ± " + num(s.sd, 2) : "");
}

std::string value(double v, const char* unit) { return std::string(unit) == "Pa" ? stress(v) : num(v); }

// Compression runs first, then tension, each by seed then path: the report
// does not depend on the order the files were given in.
void sort_runs(std::vector<RunProperties>& props, std::vector<const RunRecord*>& used) {
  std::vector<std::size_t> order(props.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::size_t i) {
    const double seed = seed_of(*used[i]);
    return std::make_tuple(props[i].test == TestKind::tension, std::isfinite(seed) ? seed : -1.0, props[i].source);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<RunProperties> p;
  std::vector<const RunRecord*> u;
  for (std::size_t i : order) p.push_back(props[i]), u.push_back(used[i]);
  props = std::move(p);
  used = std::move(u);
}

Figure material_curves(const std::vector<RunProperties>& props, const std::vector<const RunRecord*>& used, int w, int h) {
  std::vector<std::string> styles;
  for (const RunProperties& p : props)
    styles.push_back(p.test == TestKind::compression ? "lines lw 2 lc rgb '#1f77b4'" : "lines lw 2 dt 2 lc rgb '#d62728'");
  Figure f = curves_figure("curves", "Stress–strain: compression (solid) and tension (dashed)", used, styles, w, h);
  double peak = 0;  // the unit curves_figure chose, from the same largest |σ|
  for (const RunRecord* r : used)
    for (double v : *find_series(*r, "stress_axial")) peak = std::max(peak, std::isfinite(v) ? std::abs(v) : 0.0);
  const Unit u = stress_unit(peak);
  for (std::size_t i = 0; i < props.size(); ++i) {
    const std::string seed = std::isfinite(seed_of(*used[i])) ? num(seed_of(*used[i]), 12) : std::string("–");
    f.series[i].title = cat(test_name(props[i].test), ", seed ", seed, ": ", f.series[i].title);
  }
  PlotSeries peaks{"peaks (σc, σt)", {}, {}, "points pt 7 ps 1.5 lc rgb '#2ca02c'"};
  PlotSeries limits{"elastic limits (first significant bond failure)", {}, {}, "points pt 5 ps 1.3 lc rgb '#ff7f0e'"};
  for (const RunProperties& p : props) {
    peaks.x.push_back(std::abs(p.strain_at_peak));
    peaks.y.push_back(p.peak_stress / u.scale);
    if (p.has_elastic_limit) limits.x.push_back(std::abs(p.elastic_limit_strain)), limits.y.push_back(p.elastic_limit_stress / u.scale);
  }
  f.series.push_back(peaks);
  if (!limits.x.empty()) f.series.push_back(limits);
  f.key = props.size() > 8 ? "off" : "top left";  // the curves rise from the bottom left and fall to the right
  return f;
}

}  // namespace

ReportResult write_material_report(const ReportRequest& req) {
  const RunSet& set = req.sets.at(0);
  ReportResult res;
  res.skipped = set.skipped;
  for (const RunRecord& r : set.runs) {
    const std::string d = material_difference(set.runs.front(), r);
    if (!d.empty())
      input_error("report kind 'material': '", set.runs.front().source, "' and '", r.source, "' are not one material (", d,
                  "); a set that varies micro parameters is a relations set (--kind relations)");
  }
  std::vector<const RunRecord*> used;
  std::vector<RunProperties> props = extract_usable(set, req.options.extract, res.skipped, &used);
  sort_runs(props, used);
  res.runs_used = props.size();
  MaterialSummary m = summarise_material(props);
  const RunRecord& first = *used.front();
  for (const RunRecord* r : used)
    if (const std::string d = target_difference(first, *r); !d.empty()) {
      m.notes.push_back(cat("'", r->source, "' and '", first.source, "' differ in ", d,
                            " though their micro parameters agree: the targets shown are the first run's"));
      break;
    }

  const std::vector<Figure> figures = {material_curves(props, used, req.options.width, req.options.height)};
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  nlohmann::json j;
  j["kind"] = "material";
  j["label"] = set.label;
  j["material"] = attr_or_dash(first, "material");
  j["law"] = attr_or_dash(first, "law");
  j["dim"] = props.front().dim;
  j["sign_convention"] = "tension positive; sigma_c, sigma_t and the elastic limits are magnitudes";
  j["conventions"] = {
      {"E_nu", props.front().conversion + "; E', nu', E, nu from the compression runs, *_tension from the tension runs"},
      {"elastic_limit", "stress at the first significant bond failure (bonds broken since the start reach max(1, 1 % of the initial bonds))"},
      {"spread", "mean over the runs of a test, sd the sample standard deviation (n - 1), null for one run"},
      {"sigma_c_over_sigma_t", "ratio of the means; sd propagated to first order from both tests' sd"}};
  j["compression_runs"] = m.compression_runs;
  j["tension_runs"] = m.tension_runs;
  nlohmann::json detail = nlohmann::json::object(), targets = nlohmann::json::object();
  for (const MaterialProperty& p : m.properties) {
    j[p.key] = jnum(p.stat.mean);
    detail[p.key] = {{"mean", jnum(p.stat.mean)}, {"sd", jnum(p.stat.sd)}, {"n", p.stat.n}, {"unit", p.unit}, {"from", p.from},
                     {"values", p.stat.values}, {"sources", p.stat.sources}};
    if (std::isfinite(target_of(first, p.key))) targets[p.key] = target_of(first, p.key);
  }
  j["properties"] = detail;
  j["targets"] = targets;
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : reference_params(first)) params[k] = jnum(v);
  j["params_at_reference_radius"] = params;
  j["reference_radius"] = jnum(first.meta_or_nan("reference_radius"));
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t i = 0; i < props.size(); ++i) {
    nlohmann::json r = run_json(props[i]);
    r["seed"] = jnum(seed_of(*used[i]));
    runs.push_back(r);
  }
  j["runs"] = runs;
  j["notes"] = m.notes;
  j["skipped"] = skipped_json(res.skipped);
  j["figures"] = nlohmann::json::array({"curves.png"});

  std::string md;
  md += "# Material report: " + attr_or_dash(first, "material") + (set.label.empty() ? std::string() : " (" + set.label + ")") + "\n\n";
  md += cat("- ", m.compression_runs, " compression and ", m.tension_runs, " tension run(s) of one material (", props.front().dim,
            "D, law ", attr_or_dash(first, "law"), "), ", res.skipped.size(), " input(s) skipped\n",
            "- each property is extracted per run, then mean ± sd over the runs of its test (sample sd, n − 1; no sd "
            "for one run)\n- E', ν', E, ν are the compression runs', as a material file's macro E and ν; ",
            props.front().conversion, "\n",
            "- elastic limit: the stress at the first significant bond failure (the bonds broken since the start reach "
            "max(1, 1 % of the initial bonds))\n",
            "- σc/σt is the ratio of the means; its sd is propagated from both tests' sd\n",
            "- sign convention: tension positive; strengths and elastic limits are magnitudes\n\n");
  md += "## Macro properties\n\n| property | mean ± sd | n | target | from |\n|---|---|---|---|---|\n";
  for (const MaterialProperty& p : m.properties) {
    const double t = target_of(first, p.key);
    md += cat("| ", p.label, " | ", mean_sd(p), " | ", p.stat.n, " | ", std::isfinite(t) ? value(t, p.unit) : std::string("–"),
              " | ", p.from, " |\n");
  }
  md += "\n";
  md += md_notes(m.notes);
  md += md_figures(figures);
  md += "## Runs\n\n" + md_runs_table(props) + "\n";
  md += "## Micro parameters (at the reference radius " + num(first.meta_or_nan("reference_radius"), 6) +
        " m)\n\n| parameter | value |\n|---|---|\n";
  for (const auto& [k, v] : reference_params(first)) md += "| " + k + " | " + num(v, 8) + " |\n";
  md += "\n" + md_skipped(res.skipped);

  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
