// The `brazilian` report: one run of a Brazilian test (tests_lab/brazilian_*d.lua,
// test = "brazilian"): the force–displacement curve with σt,BTS = 2 F_max/(π D t),
// the expansion across the loading line against the elastic disc's, and the
// bonds broken by mode as the platens close.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "engine/core/error.hpp"
#include "reports/extract.hpp"
#include "reports/report_parts.hpp"
#include "reports/specimen.hpp"

namespace demlab::report {
namespace {

const char* const kRequired[] = {"force", "displacement", "stress_bts", "expansion", "broken_tension", "broken_shear"};

// The expansion per unit force of an elastic disc under two point loads,
// ΔD/F = (4 − π + π ν)/(π E t), with the 2D moduli E′ = E/(1 − ν²),
// ν′ = ν/(1 − ν) of the plane-strain targets in 2D (demlab's 2D E and ν
// are plane-strain values of E′, ν′), E and ν themselves in 3D.
double elastic_disc_compliance(int dim, double E, double nu, double t) {
  const double Ep = dim == 2 ? E / (1 - nu * nu) : E;
  const double nup = dim == 2 ? nu / (1 - nu) : nu;
  return (4 - M_PI + M_PI * nup) / (M_PI * Ep * t);
}

// The elastic limit as the uniaxial reports define it (ExtractOptions): the
// first row where the bonds broken reach 1 % of the initial ones. The central
// splitting starts there, at 2F/(π D t) ≈ σt in an elastic disc; how far the
// force climbs beyond it tells how stably the cracks grow. None without it.
std::optional<std::size_t> elastic_limit_row(const RunRecord& run) {
  const auto& t = run.column("broken_tension");
  const auto& s = run.column("broken_shear");
  const auto it = run.series.find("bonds_intact");
  const double initial = it == run.series.end() || it->second.empty() ? 0.0 : it->second.front();
  std::vector<double> broken(std::min(t.size(), s.size()));
  for (std::size_t k = 0; k < broken.size(); ++k) broken[k] = t[k] + s[k];
  return first_significant_failure(broken, initial, ExtractOptions{});
}

}  // namespace

ReportResult write_brazilian_report(const ReportRequest& req) {
  ReportResult res;
  const RunRecord& run = single_run_of_test(req.sets.at(0), res, "brazilian",
                                            "tests_lab/brazilian_2d.lua, brazilian_3d.lua",
                                            {std::begin(kRequired), std::end(kRequired)});
  const int dim = static_cast<int>(run.number_attr("dim"));
  const double sigma_t = run.meta_or_nan("sigma_t_bts"), F_max = run.meta_or_nan("peak_force");
  const double D = run.meta_or_nan("diameter"), t = run.meta_or_nan("disc_thickness");
  // The disc's size in particle diameters: with moment-carrying bonds σt,BTS falls with it (docs/calibration.md).
  const double D_over_d = D / (2 * run.meta_or_nan("mean_radius"));
  // The material's Brazilian strength when it gives one, else its tensile strength.
  const bool bts_target = std::isfinite(run.meta_or_nan("target_sigma_t_brazilian"));
  const double target_st = run.meta_or_nan(bts_target ? "target_sigma_t_brazilian" : "target_sigma_t");
  const double E = run.meta_or_nan("target_E"), nu = run.meta_or_nan("target_nu");
  const double measured_c = run.meta_or_nan("expansion_compliance");
  const double elastic_c = elastic_disc_compliance(dim, E, nu, t);

  const auto& F = run.column("force");
  const Unit fu = force_unit(std::isfinite(F_max) ? F_max : 0.0);
  const std::vector<double> Fs = scaled(F, 1.0 / fu.scale);
  const std::vector<double> d_um = scaled(run.column("displacement"), 1e6);
  const std::vector<double> e_um = scaled(run.column("expansion"), 1e6);
  const auto peak = std::max_element(F.begin(), F.end());
  const std::size_t k_peak = peak - F.begin();
  const std::optional<std::size_t> k_limit = elastic_limit_row(run);
  const double sigma_limit = k_limit ? run.column("stress_bts")[*k_limit] : NAN;
  const int w = req.options.width, h = req.options.height;

  std::vector<Figure> figures;
  {
    Figure f;
    f.name = "force_displacement";
    f.title = cat("Platen force against displacement: σt,BTS = 2 Fmax/(π D t) = ", num(sigma_t / 1e6),
                  " MPa");
    f.xlabel = "platen displacement δ [µm]";
    f.ylabel = cat("platen force F [", fu.name, "]");
    f.series.push_back({"simulated", d_um, Fs, "lines lw 2 lc rgb '#1f77b4'"});
    if (F.size() > 0)
      f.series.push_back({cat("peak F_max = ", num(F_max / fu.scale), " ", fu.name), {d_um[k_peak]}, {Fs[k_peak]},
                          "points pt 7 ps 1.6 lc rgb '#d62728'"});
    if (k_limit)
      f.series.push_back({cat("elastic limit (1 % of the bonds broken): 2F/(π D t) = ", num(sigma_limit / 1e6), " MPa"), {d_um[*k_limit]},
                          {Fs[*k_limit]}, "points pt 6 ps 1.6 lc rgb '#2ca02c'"});
    f.width = w, f.height = h;
    figures.push_back(f);
  }
  {
    Figure f;
    f.name = "expansion";
    f.title = "Expansion across the loading line";
    f.key = "bottom right";
    f.xlabel = cat("platen force F [", fu.name, "]");
    f.ylabel = "expansion ΔD [µm]";
    f.series.push_back({"simulated", Fs, e_um, "lines lw 2 lc rgb '#1f77b4'"});
    // ΔD = c F from 0 to F_max, in the figure's units (F in fu, ΔD in µm)
    auto through_origin = [&](const std::string& title, double c, const char* style) {
      if (std::isfinite(c) && std::isfinite(F_max))
        f.series.push_back({cat(title, num(c), " m/N"), {0.0, F_max / fu.scale}, {0.0, c * F_max * 1e6}, style});
    };
    through_origin("elastic disc of the target E, ν: ΔD/F = (4 − π + πν)/(πEt) = ", elastic_c,
                   "lines lw 2 dt 2 lc rgb '#7f7f7f'");
    through_origin("fitted before the first break: ", measured_c, "lines lw 1 lc rgb '#d62728'");
    f.width = w, f.height = h;
    figures.push_back(f);
  }
  {
    Figure f;
    f.name = "bonds_broken";
    f.title = "Bonds broken as the platens close";
    f.xlabel = "platen displacement δ [µm]";
    f.ylabel = "bonds broken [count]";
    f.series.push_back({"tension", d_um, run.column("broken_tension"), "steps lw 2 lc rgb '#d62728'"});
    f.series.push_back({"shear", d_um, run.column("broken_shear"), "steps lw 2 lc rgb '#1f77b4'"});
    f.extra.push_back(cat("set arrow from ", d_um.empty() ? 0.0 : d_um[k_peak], ", graph 0 to ",
                          d_um.empty() ? 0.0 : d_um[k_peak], ", graph 1 nohead dt 3 lc rgb '#7f7f7f'"));
    f.width = w, f.height = h;
    figures.push_back(f);
  }
  // the split disc: its face (3D: the section normal to the cylinder's axis z)
  const auto picture = specimen_picture(run, "specimen", w, h, 2);
  if (picture) {
    figures.push_back(picture->figure);
    figures.back().key = "below";  // a round specimen: the legend under it, not beside
  }
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  const double bt = run.meta_or_nan("broken_tension"), bs = run.meta_or_nan("broken_shear");
  nlohmann::json j;
  j["kind"] = "brazilian";
  j["source"] = run.source;
  j["dim"] = dim;
  j["material"] = attr_or_dash(run, "material");
  j["protocol"] = attr_or_dash(run, "protocol");
  j["program_version"] = attr_or_dash(run, "program_version");
  j["git_revision"] = attr_or_dash(run, "git_revision");
  j["sigma_t_bts"] = jnum(sigma_t);
  j["elastic_limit_bts"] = jnum(sigma_limit);
  j["peak_force"] = jnum(F_max);
  j["peak_displacement"] = jnum(run.meta_or_nan("peak_displacement"));
  j["diameter"] = jnum(D);
  j["thickness"] = jnum(t);
  j["diameter_over_particle_diameter"] = jnum(D_over_d);
  j["target_sigma_t"] = jnum(target_st);
  j["target_key"] = bts_target ? "sigma_t_brazilian" : "sigma_t";
  j["sigma_t_bts_over_target"] = jnum(sigma_t / target_st);
  j["broken_tension"] = jnum(bt);
  j["broken_shear"] = jnum(bs);
  j["expansion_compliance"] = jnum(measured_c);
  j["elastic_disc_compliance"] = jnum(elastic_c);
  j["stop"] = stop_reason(run);
  j["quasi_static_ok"] = jnum(run.meta_or_nan("qs_unbalanced_ok"));
  nlohmann::json figs = nlohmann::json::array();
  for (const Figure& f : figures) figs.push_back(f.name + ".png");
  j["figures"] = figs;
  j["skipped"] = skipped_json(res.skipped);

  std::string md;
  md += "# Brazilian test report: " + std::filesystem::path(run.source).filename().string() + "\n\n";
  md += cat("- run file: `", run.source, "`\n- protocol: ", attr_or_dash(run, "protocol"), "; material: ", attr_or_dash(run, "material"),
            "; law: ", attr_or_dash(run, "law"), "; ", dim, "D\n- written by demlab ", attr_or_dash(run, "program_version"), " (",
            attr_or_dash(run, "git_revision"), ") at ", attr_or_dash(run, "created"), "\n\n");
  md += "| quantity | value |\n|---|---|\n";
  md += "| σt,BTS = 2 F_max/(π D t) [MPa] | " + num(sigma_t / 1e6) + " |\n";
  md += std::string(bts_target ? "| target σt,BTS (sigma_t_brazilian) of the material file [MPa] | "
                                : "| target σt of the material file [MPa] | ") +
        num(target_st / 1e6) + (bts_target ? " (σt,BTS / target = " : " (σt,BTS / σt = ") + num(sigma_t / target_st, 3) + ") |\n";
  md += "| elastic limit: 2F/(π D t) when 1 % of the bonds have broken [MPa] | " + num(sigma_limit / 1e6) + " (/ σt,BTS = " +
        num(sigma_limit / sigma_t, 3) + ") |\n";
  md += cat("| F_max [", fu.name, "] | ", num(F_max / fu.scale), " |\n");
  md += "| δ at the peak [µm] | " + num(run.meta_or_nan("peak_displacement") * 1e6) + " |\n";
  md += "| diameter D, thickness t [mm] | " + num(D * 1e3) + ", " + num(t * 1e3) + " |\n";
  md += "| D / mean particle diameter | " + num(D_over_d, 3) + " |\n";
  md += "| bonds broken in tension / shear | " + num(bt) + " / " + num(bs) + " |\n";
  md += "| expansion ΔD/F before the first break [m/N] | " + num(measured_c) + " (elastic disc of the target E, ν: " +
        num(elastic_c) + ") |\n";
  md += "| stop | " + stop_reason(run) + " |\n\n";
  md += "The elastic disc's ΔD/F = (4 − π + πν)/(πEt) is Hertz's point-loaded disc; a packing calibrated to E, ν "
        "in uniaxial tests widens by about that much when its elastic response is isotropic.\n\n";
  md += "## Figures\n\n";
  for (const Figure& f : figures)
    md += md_figure(f.name + ".png", picture && f.name == picture->figure.name ? picture->caption : f.title);
  if (!picture) md += "No snapshot in the run file (snapshots = -1): no picture of the specimen.\n\n";
  md += md_skipped(res.skipped);

  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
