#include "reports/report_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "engine/core/error.hpp"

namespace demlab::report {
namespace {

const std::vector<double>* series(const RunRecord& run, const char* name) { return find_series(run, name); }

double fold(const RunProperties& p) { return p.test == TestKind::compression ? -1.0 : 1.0; }

std::string md_escape(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

}  // namespace

std::string num(double v, int digits) {
  if (!std::isfinite(v)) return "–";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string stress(double pa) {
  if (!std::isfinite(pa)) return "–";
  const Unit u = stress_unit(pa);
  return num(pa / u.scale) + " " + u.name;
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json run_json(const RunProperties& p) {
  nlohmann::json j;
  j["source"] = p.source;
  j["test"] = test_name(p.test);
  j["test_inferred"] = p.test_inferred;
  j["dim"] = p.dim;
  j["E_prime"] = jnum(p.E_prime);
  j["nu_prime"] = jnum(p.nu_prime);
  j["E"] = jnum(p.E);
  j["nu"] = jnum(p.nu);
  j["sigma_c"] = jnum(p.sigma_c());
  j["sigma_t"] = jnum(p.sigma_t());
  j["conversion"] = p.conversion;
  j["r2_E_prime"] = jnum(p.stress_fit.r2);
  j["r2_nu_prime"] = jnum(p.lateral_fit.r2);
  j["strain_at_peak"] = jnum(p.strain_at_peak);
  j["elastic_limit_stress"] = p.has_elastic_limit ? jnum(p.elastic_limit_stress) : nlohmann::json(nullptr);
  j["elastic_limit_strain"] = p.has_elastic_limit ? jnum(p.elastic_limit_strain) : nlohmann::json(nullptr);
  j["bonds_initial"] = jnum(p.bonds_initial);
  j["window"] = {{"first", p.window_first}, {"last", p.window_last}, {"method", p.window_method}};
  j["fits"] = {{"E_prime", {{"model", "linear"}, {"coefficients", {{"slope", p.stress_fit.slope}, {"intercept", p.stress_fit.intercept}}}, {"r2", jnum(p.stress_fit.r2)}}},
               {"nu_prime", {{"model", "linear"}, {"coefficients", {{"slope", p.lateral_fit.slope}, {"intercept", p.lateral_fit.intercept}}}, {"r2", jnum(p.lateral_fit.r2)}}}};
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : p.params) params[k] = jnum(v);
  j["params"] = params;
  nlohmann::json meta = nlohmann::json::object();  // what the protocol recorded: packing, timing, checks
  for (const auto& [k, v] : p.meta) meta[k] = jnum(v);
  j["meta"] = meta;
  j["mean_radius"] = jnum(p.mean_radius);
  j["notes"] = p.notes;
  return j;
}

nlohmann::json fit_json(const Fit& f) {
  nlohmann::json j;
  j["model"] = model_name(f.model);
  j["formula"] = f.formula;
  nlohmann::json c = nlohmann::json::object();
  for (std::size_t i = 0; i < f.names.size(); ++i) c[f.names[i]] = jnum(f.coefficients[i]);
  j["coefficients"] = c;
  nlohmann::json d = nlohmann::json::object();
  for (const auto& [k, v] : f.derived) d[k] = jnum(v);
  j["derived"] = d;
  j["r2"] = jnum(f.r2);
  j["adj_r2"] = jnum(f.adj_r2);
  j["rmse"] = jnum(f.rmse);
  j["n"] = f.n;
  nlohmann::json r = nlohmann::json::array();
  for (double v : f.residuals) r.push_back(jnum(v));
  j["residuals"] = r;
  j["selection"] = f.selection;
  return j;
}

nlohmann::json study_json(const RelationStudy& s) {
  nlohmann::json j;
  j["dim"] = s.dim;
  j["compression_runs"] = s.compression_runs;
  j["tension_runs"] = s.tension_runs;
  j["pairs"] = s.pairs;
  nlohmann::json fits = nlohmann::json::object(), unfitted = nlohmann::json::object();
  for (const Relation& r : s.relations) {
    if (r.fitted) {
      nlohmann::json f = fit_json(r.fit);
      f["x"] = r.x_label;
      f["y"] = r.y_label;
      f["sources"] = r.sources;
      fits[r.id] = f;
    } else {
      unfitted[r.id] = r.skipped;
    }
  }
  j["fits"] = fits;
  j["unfitted"] = unfitted;
  nlohmann::json an = nlohmann::json::object();
  for (const AnalyticCheck& a : s.analytic) {
    nlohmann::json e;
    e["statement"] = a.statement;
    e["scope"] = a.scope;
    e["validity"] = a.validity;
    e["n"] = a.simulated.size();
    e["outside_validity"] = a.outside_validity;
    e["tolerance"] = kAnalyticTolerance;
    e["flag"] = a.skipped.empty() ? flag_name(a.flag) : "not_evaluated";
    e["mean_abs_rel_error"] = jnum(a.mean_abs_rel_error);
    e["max_abs_rel_error"] = jnum(a.max_abs_rel_error);
    nlohmann::json fitted = nlohmann::json::object();
    for (const auto& [k, v] : a.fitted) fitted[k] = jnum(v);
    e["fitted"] = fitted;
    nlohmann::json sim = nlohmann::json::array(), ana = nlohmann::json::array();
    for (double v : a.simulated) sim.push_back(jnum(v));
    for (double v : a.analytic) ana.push_back(jnum(v));
    e["simulated"] = sim;
    e["analytic"] = ana;
    e["sources"] = a.sources;
    if (!a.skipped.empty()) e["skipped"] = a.skipped;
    an["eq" + a.eq] = e;
  }
  j["analytic"] = an;
  nlohmann::json inf = nlohmann::json::array();
  for (const GroupInfluence& g : s.influence)
    inf.push_back({{"group", g.group}, {"output", g.output}, {"spearman_rho", jnum(g.rho)}, {"n", g.n}});
  j["influence"] = inf;
  j["notes"] = s.notes;
  return j;
}

std::string md_influence_table(const std::vector<GroupInfluence>& influence) {
  std::vector<std::string> groups, outputs;
  auto add = [](std::vector<std::string>& v, const std::string& s) {
    if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
  };
  for (const GroupInfluence& g : influence) add(groups, g.group), add(outputs, g.output);
  std::string t = "| group |";
  for (const std::string& o : outputs) t += " " + o + " |";
  t += "\n|---|";
  for (std::size_t k = 0; k < outputs.size(); ++k) t += "---|";
  t += "\n";
  for (const std::string& g : groups) {
    t += "| " + g + " |";
    for (const std::string& o : outputs)
      for (const GroupInfluence& e : influence)
        if (e.group == g && e.output == o) t += " " + (std::isfinite(e.rho) ? num(e.rho, 2) : std::string("–")) + " |";
    t += "\n";
  }
  return t;
}

nlohmann::json skipped_json(const std::vector<SkippedRun>& skipped) {
  nlohmann::json j = nlohmann::json::array();
  for (const SkippedRun& s : skipped) j.push_back({{"path", s.path}, {"reason", s.reason}});
  return j;
}

PlotSeries fit_series(const Fit& f, double lo, double hi, const std::string& title, const std::string& style) {
  PlotSeries s;
  s.title = title;
  s.style = style;
  const int n = f.model == FitModel::linear ? 2 : 200;
  std::vector<double> xs;
  for (int i = 0; i < n; ++i) xs.push_back(lo + (hi - lo) * i / (n - 1));
  if (f.model == FitModel::two_regime) xs.push_back(f.coefficients[2]), std::sort(xs.begin(), xs.end());
  for (double x : xs) {
    s.x.push_back(x);
    s.y.push_back(f(x));
  }
  return s;
}

std::vector<Figure> run_figures(const RunRecord& run, const RunProperties& p, const std::string& prefix, int w, int h) {
  std::vector<Figure> out;
  const double s = fold(p);
  const std::vector<double>& eps = *series(run, "strain_axial");
  const std::vector<double>& sig = *series(run, "stress_axial");
  const std::vector<double>& lat = *series(run, "strain_lateral");
  const Unit u = stress_unit(p.peak_stress);
  const std::string dir = p.test == TestKind::compression ? "compressive" : "tensile";
  const std::string sign = p.test == TestKind::compression ? "−" : "";
  const std::string strain_label = dir + " axial strain " + sign + "ε_{ax} [-]";

  // Stress–strain, with the E' line over the window, the peak and the elastic limit.
  {
    Figure f;
    f.name = prefix + "stress_strain";
    f.title = cat("Stress–strain (", test_name(p.test), ", ", p.dim, "D)");
    f.xlabel = strain_label;
    f.ylabel = dir + " axial stress " + sign + "σ_{ax} [" + u.name + "]";
    f.width = w;
    f.height = h;
    PlotSeries curve{"simulated", {}, {}, "lines lw 2 lc rgb '#1f77b4'"};
    for (std::size_t i = 0; i < eps.size(); ++i) curve.x.push_back(s * eps[i]), curve.y.push_back(s * sig[i] / u.scale);
    PlotSeries line{cat("E' = ", stress(p.E_prime), " (R² = ", num(p.stress_fit.r2, 5), ")"), {}, {}, "lines lw 2 dt 2 lc rgb '#d62728'"};
    const double x0 = s * eps[p.window_first], x1 = s * eps[std::max(p.window_last, p.window_first + 1) - 1];
    for (double x : {x0 * 0.8, x1 * 1.2}) line.x.push_back(x), line.y.push_back((p.stress_fit.intercept * s + p.E_prime * x) / u.scale);
    PlotSeries peak{cat("peak ", stress(p.peak_stress)), {s * p.strain_at_peak}, {p.peak_stress / u.scale}, "points pt 7 ps 1.6 lc rgb '#2ca02c'"};
    f.series = {curve, line, peak};
    if (p.has_elastic_limit)
      f.series.push_back({cat("elastic limit ", stress(p.elastic_limit_stress)), {s * p.elastic_limit_strain},
                          {p.elastic_limit_stress / u.scale}, "points pt 5 ps 1.4 lc rgb '#ff7f0e'"});
    out.push_back(f);
  }
  // Lateral against axial strain with the ν' line.
  {
    Figure f;
    f.name = prefix + "lateral_strain";
    f.title = "Lateral against axial strain";
    f.xlabel = "axial strain ε_{ax} [-]";
    f.ylabel = "lateral strain ε_{lat} [-]";
    f.key = "top right";
    f.width = w;
    f.height = h;
    PlotSeries curve{"simulated", eps, lat, "lines lw 2 lc rgb '#1f77b4'"};
    PlotSeries line{cat("ν' = ", num(p.nu_prime), " (R² = ", num(p.lateral_fit.r2, 5), ")"), {}, {}, "lines lw 2 dt 2 lc rgb '#d62728'"};
    const double x1 = eps[std::max(p.window_last, p.window_first + 1) - 1];  // end of the linear part
    for (double x : {0.0, x1 * 1.5}) line.x.push_back(x), line.y.push_back(p.lateral_fit.intercept + p.lateral_fit.slope * x);
    f.series = {curve, line};
    out.push_back(f);
  }
  // Intact bonds and broken bonds by failure mode.
  {
    Figure f;
    f.name = prefix + "bonds";
    f.title = "Bonds against strain, by failure mode";
    f.xlabel = strain_label;
    f.ylabel = "bonds [count]";
    f.key = "center right";
    f.width = w;
    f.height = h;
    for (const auto& [name, title, style] :
         {std::tuple{"bonds_intact", "intact", "lines lw 2 lc rgb '#1f77b4'"},
          std::tuple{"broken_tension", "broken in tension (R_n)", "lines lw 2 lc rgb '#d62728'"},
          std::tuple{"broken_shear", "broken in shear (R_T)", "lines lw 2 lc rgb '#2ca02c'"}}) {
      const std::vector<double>* b = series(run, name);
      if (!b) continue;
      PlotSeries ps{title, {}, *b, style};
      for (double e : eps) ps.x.push_back(s * e);
      f.series.push_back(ps);
    }
    if (!f.series.empty()) out.push_back(f);
  }
  // Energies against time.
  {
    Figure f;
    f.name = prefix + "energies";
    f.title = "Energies against time";
    f.xlabel = "time t [s]";
    f.ylabel = p.dim == 2 ? "energy [J per m of thickness]" : "energy [J]";
    f.width = w;
    f.height = h;
    const std::vector<double>& t = *series(run, "time");
    for (const auto& [name, title] : {std::pair{"e_kinetic", "kinetic"}, std::pair{"e_elastic", "elastic (bonds and contacts)"},
                                      std::pair{"e_dissipated", "dissipated (damping, friction, breakage)"},
                                      std::pair{"e_external", "external work"}}) {
      const std::vector<double>* e = series(run, name);
      if (e) f.series.push_back({title, t, *e, "lines lw 2"});
    }
    if (!f.series.empty()) out.push_back(f);
  }
  return out;
}

Figure curves_figure(const std::string& name, const std::string& title, const std::vector<const RunRecord*>& runs,
                     const std::vector<std::string>& styles, int w, int h) {
  Figure f;
  f.name = name;
  f.title = title;
  f.xlabel = "axial strain |ε_{ax}| along the loading direction [-]";
  double peak = 0;
  for (const RunRecord* r : runs)
    for (double v : *series(*r, "stress_axial")) peak = std::max(peak, std::isfinite(v) ? std::abs(v) : 0.0);
  const Unit u = stress_unit(peak);
  f.ylabel = std::string("axial stress |σ_{ax}| [") + u.name + "]";
  f.width = w;
  f.height = h;
  f.key = runs.size() > 12 ? "off" : "top right";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const RunRecord& r = *runs[k];
    auto t = r.text.find("test");
    const double s = t != r.text.end() && t->second == "tension" ? 1.0 : -1.0;
    PlotSeries ps{std::filesystem::path(r.source).filename().string(), {}, {}, styles.empty() ? "lines lw 1.5" : styles[k % styles.size()]};
    const auto& eps = *series(r, "strain_axial");
    const auto& sig = *series(r, "stress_axial");
    for (std::size_t i = 0; i < eps.size(); ++i) ps.x.push_back(s * eps[i]), ps.y.push_back(s * sig[i] / u.scale);
    f.series.push_back(ps);
  }
  return f;
}

Figure relation_figure(const std::string& name, const Relation& rel, int w, int h) {
  Figure f;
  f.name = name;
  f.title = rel.title;
  f.xlabel = rel.x_label;
  f.ylabel = rel.y_label;
  f.key = "top right";
  f.width = w;
  f.height = h;
  f.logx = rel.logx;
  f.series.push_back({"simulated", rel.x, rel.y, "points pt 7 ps 1.2 lc rgb '#1f77b4'"});
  if (rel.fitted) {
    const double lo = *std::min_element(rel.x.begin(), rel.x.end()), hi = *std::max_element(rel.x.begin(), rel.x.end());
    std::string coeffs;
    for (std::size_t i = 0; i < rel.fit.names.size(); ++i)
      coeffs += (i ? ", " : "") + rel.fit.names[i] + " = " + num(rel.fit.coefficients[i]);
    f.series.push_back(fit_series(rel.fit, lo, hi, cat(model_name(rel.fit.model), ": ", coeffs, " (R² = ", num(rel.fit.r2, 4), ")"),
                                  "lines lw 2 lc rgb '#d62728'"));
  }
  const char* colours[] = {"#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  for (std::size_t k = 0; k < rel.overlays.size(); ++k)
    f.series.push_back({rel.overlays[k].label + " (analytic)", rel.overlays[k].x, rel.overlays[k].y,
                        std::string("points pt 6 ps 1.4 lw 1.5 lc rgb '") + colours[k % 4] + "'"});
  return f;
}

std::optional<Figure> parity_figure(const std::string& name, const std::vector<AnalyticCheck>& checks, int w, int h) {
  Figure f;
  f.name = name;
  // Short: a long title is clipped at the canvas edge once the key sits outside the plot.
  f.title = "Analytic relations against the simulations";
  f.xlabel = "simulated / max(simulated) [-]";
  f.ylabel = "analytic / max(simulated) [-]";
  f.width = w;
  f.height = h;
  f.key = "outside right top";
  const char* pts[] = {"5", "7", "9", "11", "13", "4", "6", "8", "10", "12", "14", "1", "2"};
  int k = 0;
  for (const AnalyticCheck& a : checks) {
    if (a.simulated.empty()) continue;
    double m = 0;
    for (double v : a.simulated) m = std::max(m, std::abs(v));
    if (!(m > 0)) continue;
    const char* flag = a.flag == AnalyticFlag::ok ? "" : a.flag == AnalyticFlag::outside_validity ? ", outside validity" : ", does not hold";
    PlotSeries s{cat("eq. ", a.eq, ": mean error ", num(100 * a.mean_abs_rel_error, 3), " %", flag), {}, {},
                 std::string("points pt ") + pts[k++ % 13] + " ps 1.2"};
    for (std::size_t i = 0; i < a.simulated.size(); ++i) s.x.push_back(a.simulated[i] / m), s.y.push_back(a.analytic[i] / m);
    f.series.push_back(s);
  }
  if (f.series.empty()) return std::nullopt;
  f.series.push_back({"analytic = simulated", {-0.05, 1.1}, {-0.05, 1.1}, "lines lw 1 dt 2 lc rgb '#555555'"});
  // A relation far off (a denominator near zero) must not squash the others onto one line.
  // The note sits under the key, in the canvas's free corner: on the axis label it was clipped at the left edge.
  f.extra = {"set xrange [-0.05:1.1]", "set yrange [-0.5:2.5]",
             "set label 'values off the plot: see the table in index.md' at screen 0.98, screen 0.04 right"};
  return f;
}

std::string md_runs_table(const std::vector<RunProperties>& runs) {
  std::string t =
      "| run | test | dim | E' | ν' | E | ν | σc | σt | strain at peak | elastic limit (σ, ε) | R² (E', ν') | window |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RunProperties& p : runs) {
    t += "| " + md_escape(std::filesystem::path(p.source).filename().string()) + " | " + test_name(p.test) +
         (p.test_inferred ? " (inferred)" : "") + " | " + std::to_string(p.dim) + " | " + stress(p.E_prime) + " | " +
         num(p.nu_prime) + " | " + stress(p.E) + " | " + num(p.nu) + " | " + stress(p.sigma_c()) + " | " + stress(p.sigma_t()) +
         " | " + num(p.strain_at_peak) + " | " +
         (p.has_elastic_limit ? stress(p.elastic_limit_stress) + ", " + num(p.elastic_limit_strain) : std::string("none")) + " | " +
         num(p.stress_fit.r2, 5) + ", " + num(p.lateral_fit.r2, 5) + " | records " + std::to_string(p.window_first) + " to " +
         std::to_string(p.window_last - 1) + ": " + md_escape(p.window_method) + " |\n";
  }
  return t;
}

std::string md_fits_table(const std::vector<Relation>& relations) {
  std::string t = "| relation | model | coefficients | R² | adj. R² | n | how chosen |\n|---|---|---|---|---|---|---|\n";
  for (const Relation& r : relations) {
    if (!r.fitted) {
      t += "| `" + r.id + "` | – | " + md_escape(r.skipped) + " | – | – | " + std::to_string(r.x.size()) + " | – |\n";
      continue;
    }
    std::string c;
    for (std::size_t i = 0; i < r.fit.names.size(); ++i) c += (i ? ", " : "") + r.fit.names[i] + " = " + num(r.fit.coefficients[i], 5);
    for (const auto& [k, v] : r.fit.derived) c += "; " + k + " = " + num(v, 5);
    t += "| `" + r.id + "` | " + md_escape(r.fit.formula) + " | " + c + " | " + num(r.fit.r2, 5) + " | " + num(r.fit.adj_r2, 5) +
         " | " + std::to_string(r.fit.n) + " | " + md_escape(r.fit.selection) + " |\n";
  }
  return t;
}

namespace {
std::string analytic_flag_text(const AnalyticCheck& a) {
  if (!a.skipped.empty()) return "–";
  switch (a.flag) {
    case AnalyticFlag::ok: return "holds";
    case AnalyticFlag::outside_validity:
      return cat("**⚠ outside its validity** (", a.outside_validity, " of ", a.simulated.size(), " points)");
    case AnalyticFlag::does_not_hold: return "**⚠ does not hold** (all points within its validity)";
  }
  return "–";
}
}  // namespace

std::string md_analytic_table(const std::vector<AnalyticCheck>& checks) {
  std::string flagged;
  for (const AnalyticCheck& a : checks)
    if (a.skipped.empty() && a.flag != AnalyticFlag::ok) flagged += (flagged.empty() ? "eq. " : ", ") + a.eq;
  std::string t = cat("A relation holds when its mean relative error is at most ", num(100 * kAnalyticTolerance), " %; beyond that "
                      "it is flagged, and the flag says whether runs lie outside the validity its derivation states "
                      "(then a large error is expected) or not.",
                      flagged.empty() ? std::string() : " **Flagged: " + flagged + ".**", "\n\n");
  t += "| eq. | relation | on | valid for | n | outside validity | mean rel. error | max rel. error | flag | fitted |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const AnalyticCheck& a : checks) {
    std::string fitted;
    for (const auto& [k, v] : a.fitted) fitted += k + " = " + num(v, 4) + " ";
    t += "| " + a.eq + " | " + md_escape(a.statement) + " | " + a.scope + " | " + (a.validity.empty() ? "–" : md_escape(a.validity)) +
         " | " + std::to_string(a.simulated.size()) + " | " + (a.skipped.empty() ? std::to_string(a.outside_validity) : "–") + " | " +
         (a.skipped.empty() ? num(100 * a.mean_abs_rel_error, 3) + " %" : "not evaluated: " + md_escape(a.skipped)) + " | " +
         (a.skipped.empty() ? num(100 * a.max_abs_rel_error, 3) + " %" : std::string("–")) + " | " + analytic_flag_text(a) + " | " +
         (fitted.empty() ? "–" : fitted) + " |\n";
  }
  return t;
}

std::string md_skipped(const std::vector<SkippedRun>& skipped) {
  if (skipped.empty()) return "";
  std::string t = "## Skipped inputs\n\n" + std::to_string(skipped.size()) +
                  " input(s) were left out of this report:\n\n| input | reason |\n|---|---|\n";
  for (const SkippedRun& s : skipped) t += "| " + md_escape(s.path) + " | " + md_escape(s.reason) + " |\n";
  return t + "\n";
}

std::string md_figure(const std::string& png, const std::string& caption) {
  return "![" + caption + "](" + png + ")\n\n*" + caption + "* — script: [`" + png.substr(0, png.size() - 4) + ".gp`](" +
         png.substr(0, png.size() - 4) + ".gp)\n\n";
}

std::string md_notes(const std::vector<std::string>& notes) {
  if (notes.empty()) return "";
  std::string md = "## Notes\n\n";
  for (const std::string& n : notes) md += "- " + n + "\n";
  return md + "\n";
}

std::string md_figures(const std::vector<Figure>& figures) {
  std::string md = "## Figures\n\n";
  for (const Figure& f : figures) md += md_figure(f.name + ".png", f.title);
  return md;
}

std::vector<std::string> draw_all(const std::vector<Figure>& figures, const std::string& dir, const std::string& gnuplot) {
  std::vector<std::string> out;
  for (const Figure& f : figures) {
    draw(f, dir, gnuplot);
    out.push_back((std::filesystem::path(dir) / (f.name + ".png")).string());
  }
  return out;
}

void finish_report(ReportResult& res, const std::string& out_dir, const nlohmann::json& summary,
                   const std::string& index_md) {
  res.summary = (std::filesystem::path(out_dir) / "summary.json").string();
  res.index = (std::filesystem::path(out_dir) / "index.md").string();
  write_atomic(res.summary, summary.dump(2) + "\n");
  write_atomic(res.index, index_md);
}

void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::filesystem::remove(tmp);
      input_error("cannot write '", path, "'");
    }
  }
  std::filesystem::rename(tmp, path);
}

std::vector<RunProperties> extract_set(const RunSet& set, const ExtractOptions& opt, std::vector<SkippedRun>& skipped,
                                       std::vector<const RunRecord*>* used) {
  std::vector<RunProperties> out;
  for (const RunRecord& r : set.runs) {
    try {
      out.push_back(extract(r, opt));
      if (used) used->push_back(&r);
    } catch (const InputError& e) {
      skipped.push_back({r.source, e.what()});
    }
  }
  return out;
}

std::vector<RunProperties> extract_usable(const RunSet& set, const ExtractOptions& opt, std::vector<SkippedRun>& skipped,
                                          std::vector<const RunRecord*>* used) {
  std::vector<RunProperties> out = extract_set(set, opt, skipped, used);
  if (out.empty()) no_usable_run(set, skipped);
  return out;
}

[[noreturn]] void no_usable_run(const RunSet& set, const std::vector<SkippedRun>& skipped) {
  std::string why;
  for (const SkippedRun& s : skipped) why += "\n  " + s.path + ": " + s.reason;
  input_error("no usable run among ", set.runs.size() + set.skipped.size(), " input(s):", why);
}

std::string attr_or_dash(const RunRecord& run, const char* key) {
  auto it = run.text.find(key);
  return it == run.text.end() || it->second.empty() ? "–" : it->second;
}

std::string stop_reason(const RunRecord& run) {
  const std::string* s = run.find_text("stop");
  return s ? *s : "–";
}

std::vector<double> scaled(const std::vector<double>& v, double s) {
  std::vector<double> o(v);
  for (double& x : o) x *= s;
  return o;
}

const RunRecord& single_run_of_test(const RunSet& set, ReportResult& res, const std::string& test,
                                    const std::string& protocols, const std::vector<const char*>& required) {
  res.skipped = set.skipped;
  if (set.runs.size() + set.skipped.size() != 1)
    input_error("report kind '", test, "' takes one run file, got ", set.runs.size() + set.skipped.size());
  if (set.runs.empty()) {
    std::string why;
    for (const SkippedRun& s : res.skipped) why += "\n  " + s.path + ": " + s.reason;
    input_error("report kind '", test, "': no usable run:", why);
  }
  const RunRecord& run = set.runs[0];
  auto it = run.text.find("test");
  if (it == run.text.end() || it->second != test)
    input_error("report kind '", test, "': run file '", run.source, "' is a '",
                it == run.text.end() ? std::string("(no test attribute)") : it->second, "' run, expected test = '",
                test, "' (", protocols, ")");
  for (const char* k : required) run.column(k);  // InputError naming the file and the missing series
  res.runs_used = 1;
  return run;
}

}  // namespace demlab::report
