// The `cutting` report: one run of the tool-cutting protocol
// (tests_lab/tool_cutting_2d.lua, test = "cutting"), its cutting force, tool
// temperature, wear and heat ledger against the distance the tool travelled.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/core/error.hpp"
#include "reports/report_parts.hpp"

namespace demlab::report {
namespace {

// The series a cutting run must have, in the order the figures use them.
const char* const kRequired[] = {"distance", "force_x", "force_y", "tool_temperature_mean", "tool_temperature_max",
                                 "wear_total", "tool_removed", "heat_generated", "heat_to_walls", "heat_lost"};

double meta(const RunRecord& r, const std::string& key) { return r.meta_or_nan(key); }

// Mean and extreme of y over the rows with x > from (NaN rows left out).
struct Stat {
  double mean = NAN, min = NAN, max = NAN;
  std::size_t n = 0;
};
Stat stat_after(const std::vector<double>& x, const std::vector<double>& y, double from) {
  Stat s;
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > from) || !std::isfinite(y[i])) continue;
    sum += y[i];
    s.min = s.n == 0 ? y[i] : std::min(s.min, y[i]);
    s.max = s.n == 0 ? y[i] : std::max(s.max, y[i]);
    ++s.n;
  }
  if (s.n > 0) s.mean = sum / s.n;
  return s;
}

double last_finite(const std::vector<double>& v) {
  for (auto it = v.rbegin(); it != v.rend(); ++it)
    if (std::isfinite(*it)) return *it;
  return NAN;
}

Figure base(const std::string& name, const std::string& title, const std::string& ylabel, int w, int h) {
  Figure f;
  f.name = name;
  f.title = title;
  f.xlabel = "tool travel [mm]";
  f.ylabel = ylabel;
  f.width = w;
  f.height = h;
  return f;
}

}  // namespace

ReportResult write_cutting_report(const ReportRequest& req) {
  ReportResult res;
  const RunRecord& run = single_run_of_test(req.sets.at(0), res, "cutting", "tests_lab/tool_cutting_2d.lua",
                                            {std::begin(kRequired), std::end(kRequired)});

  const auto& x = run.column("distance");
  const std::vector<double> xmm = scaled(x, 1e3);
  const double engage = std::isfinite(meta(run, "engage_distance")) ? meta(run, "engage_distance") : 0.0;
  const auto& fx = run.column("force_x");
  const auto& fy = run.column("force_y");
  const Stat sx = stat_after(x, fx, engage), sy = stat_after(x, fy, engage);
  double fmax = 0.0;
  for (double v : fx) if (std::isfinite(v)) fmax = std::max(fmax, std::abs(v));
  for (double v : fy) if (std::isfinite(v)) fmax = std::max(fmax, std::abs(v));
  const Unit fu = force_unit(fmax);
  const int w = req.options.width, h = req.options.height;

  std::vector<Figure> figures;
  {
    Figure f = base("cutting_force", "Force of the rock on the tool", cat("force [", fu.name, "] (x < 0 resists the motion)"), w, h);
    f.key = "bottom left";
    f.series.push_back({"horizontal F_x", xmm, scaled(fx, 1.0 / fu.scale), "lines lw 2 lc rgb '#1f77b4'"});
    f.series.push_back({"vertical F_y", xmm, scaled(fy, 1.0 / fu.scale), "lines lw 2 lc rgb '#d62728'"});
    if (std::isfinite(sx.mean))
      f.series.push_back({cat("mean F_x while engaged: ", num(sx.mean / fu.scale), " ", fu.name),
                          {engage * 1e3, xmm.back()}, {sx.mean / fu.scale, sx.mean / fu.scale},
                          "lines lw 2 dt 2 lc rgb '#1f77b4'"});
    f.extra.push_back(cat("set arrow from ", engage * 1e3, ", graph 0 to ", engage * 1e3,
                          ", graph 1 nohead dt 3 lc rgb '#7f7f7f'"));
    figures.push_back(f);
  }
  {
    Figure f = base("tool_temperature", "Tool temperature", "temperature [K]", w, h);
    f.series.push_back({"tool mean", xmm, run.column("tool_temperature_mean"), "lines lw 2 lc rgb '#1f77b4'"});
    f.series.push_back({"tool max", xmm, run.column("tool_temperature_max"), "lines lw 2 lc rgb '#d62728'"});
    if (run.has_series("rock_temperature_max"))
      f.series.push_back({"rock max", xmm, run.column("rock_temperature_max"), "lines lw 1 dt 2 lc rgb '#7f7f7f'"});
    figures.push_back(f);
  }
  {
    Figure f = base("tool_wear", "Accumulated Archard wear of the tool", "total wear Σw [mm]", w, h);
    f.y2label = "discs worn off [count]";
    f.series.push_back({"total wear (removed discs included)", xmm, scaled(run.column("wear_total"), 1e3),
                        "lines lw 2 lc rgb '#1f77b4'"});
    f.series.push_back({"discs worn off", xmm, run.column("tool_removed"), "steps lw 2 lc rgb '#d62728'", true});
    figures.push_back(f);
  }
  {
    Figure f = base("heat", "Heat ledger (cumulative)", "heat [J]", w, h);
    f.series.push_back({"generated χ|F_T·v_T|", xmm, run.column("heat_generated"), "lines lw 2 lc rgb '#d62728'"});
    f.series.push_back({"to the isothermal wall", xmm, run.column("heat_to_walls"), "lines lw 2 lc rgb '#2ca02c'"});
    f.series.push_back({"lost (convection, radiation)", xmm, run.column("heat_lost"), "lines lw 2 lc rgb '#1f77b4'"});
    if (run.has_series("friction_work"))
      f.series.push_back({"friction work", xmm, run.column("friction_work"), "lines lw 1 dt 2 lc rgb '#7f7f7f'"});
    figures.push_back(f);
  }
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  const double t_max = stat_after(x, run.column("tool_temperature_max"), -INFINITY).max;
  const double t_end = last_finite(run.column("tool_temperature_mean"));
  const double wear = last_finite(run.column("wear_total"));
  const double removed = last_finite(run.column("tool_removed"));
  const double q_gen = last_finite(run.column("heat_generated"));
  const double q_wall = last_finite(run.column("heat_to_walls"));
  const double q_lost = last_finite(run.column("heat_lost"));
  const double travel = last_finite(x);

  nlohmann::json j;
  j["kind"] = "cutting";
  j["source"] = run.source;
  j["material"] = attr_or_dash(run, "material");
  j["protocol"] = attr_or_dash(run, "protocol");
  j["program_version"] = attr_or_dash(run, "program_version");
  j["git_revision"] = attr_or_dash(run, "git_revision");
  j["velocity"] = jnum(meta(run, "velocity"));
  j["depth"] = jnum(meta(run, "depth"));
  j["travel"] = jnum(travel);
  j["engage_distance"] = jnum(engage);
  j["mean_force_x"] = jnum(sx.mean);
  j["mean_force_y"] = jnum(sy.mean);
  j["peak_force_x"] = jnum(sx.min);  // most resisting
  j["tool_temperature_final_mean"] = jnum(t_end);
  j["tool_temperature_max"] = jnum(t_max);
  j["initial_temperature"] = jnum(meta(run, "initial_temperature"));
  j["wear_total"] = jnum(wear);
  j["tool_removed"] = jnum(removed);
  j["heat_generated"] = jnum(q_gen);
  j["heat_to_walls"] = jnum(q_wall);
  j["heat_lost"] = jnum(q_lost);
  j["specific_energy"] = jnum(std::isfinite(sx.mean) ? -sx.mean / (meta(run, "depth") * meta(run, "thickness")) : NAN);
  nlohmann::json figs = nlohmann::json::array();
  for (const Figure& f : figures) figs.push_back(f.name + ".png");
  j["figures"] = figs;
  j["skipped"] = skipped_json(res.skipped);

  std::string md;
  md += "# Cutting report: " + std::filesystem::path(run.source).filename().string() + "\n\n";
  md += cat("- run file: `", run.source, "`\n- protocol: ", attr_or_dash(run, "protocol"), "; material: ", attr_or_dash(run, "material"),
            "; law: ", attr_or_dash(run, "law"), "\n- written by demlab ", attr_or_dash(run, "program_version"), " (",
            attr_or_dash(run, "git_revision"), ") at ", attr_or_dash(run, "created"),
            "\n- forces are those the rock exerts on the tool; the tool moves along +x, so F_x < 0 resists it\n\n");
  md += "## Cut\n\n| quantity | value |\n|---|---|\n";
  md += "| tool speed [m/s] | " + num(meta(run, "velocity")) + " |\n";
  md += "| depth of cut [mm] | " + num(meta(run, "depth") * 1e3) + " |\n";
  md += "| travel [mm] (front at the rock face after " + num(engage * 1e3) + " mm) | " + num(travel * 1e3) + " |\n";
  md += cat("| mean F_x while engaged [", fu.name, "] | ", num(sx.mean / fu.scale), " |\n");
  md += cat("| mean F_y while engaged [", fu.name, "] | ", num(sy.mean / fu.scale), " |\n");
  md += cat("| most resisting F_x [", fu.name, "] | ", num(sx.min / fu.scale), " |\n");
  md += "| specific energy −F̄_x / (depth · thickness) [MPa] | " +
        num(std::isfinite(sx.mean) ? -sx.mean / (meta(run, "depth") * meta(run, "thickness")) / 1e6 : NAN) + " |\n";
  md += "| tool temperature, initial / final mean / max [K] | " + num(meta(run, "initial_temperature"), 6) + " / " +
        num(t_end, 6) + " / " + num(t_max, 6) + " |\n";
  md += "| total wear [mm] | " + num(wear * 1e3) + " |\n";
  md += "| discs worn off | " + num(removed) + " |\n";
  md += "| heat generated / to walls / lost [J] | " + num(q_gen) + " / " + num(q_wall) + " / " + num(q_lost) + " |\n\n";
  md += "## Figures\n\n";
  for (const Figure& f : figures) md += md_figure(f.name + ".png", f.title);
  md += md_skipped(res.skipped);

  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
