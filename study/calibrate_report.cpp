// The calibration report: index.md (targets, achieved mean ± spread, the
// iteration table, the figures), summary.json under stable keys, and two
// figures: the final stress–strain curves against the targets, and the
// error of each target over the iterations.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "engine/core/version.hpp"
#include "engine/io/run_file.hpp"
#include "reports/gnuplot.hpp"
#include "study/calibrate.hpp"
#include "study/format.hpp"
#include "study/calibration_names.hpp"
#include "study/micro_groups.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::string g4(double v) { return format_g(v, 4); }

// |σ| against |ε| of a run, in MPa and per cent, or empty if unreadable.
PlotSeries curve(const std::string& run, const std::string& title, const std::string& style) {
  PlotSeries s{title, {}, {}, style};
  try {
    const RunRecord r = read_run_file(run);
    const auto& e = r.column("strain_axial");
    const auto& sig = r.column("stress_axial");
    for (size_t k = 0; k < e.size(); ++k) {
      s.x.push_back(std::abs(e[k]) * 100.0);
      s.y.push_back(std::abs(sig[k]) / 1e6);
    }
  } catch (const std::exception&) {
  }
  return s;
}

}  // namespace

void write_calibration_report(const CalibrationResult& res, const MaterialFile& material, const CalibrationOptions& o) {
  const fs::path dir = res.report_dir;
  fs::create_directories(dir);
  const MacroTargets& t = material.macro;
  std::vector<std::string> figures;
  std::string gnuplot;
  try {
    gnuplot = find_gnuplot();
  } catch (const ToolError&) {
  }
  if (!gnuplot.empty()) {
    Figure ss;
    ss.name = "stress_strain";
    ss.title = "final virtual tests against the targets";
    ss.xlabel = "axial strain |ε_{ax}| [%]";
    ss.ylabel = "axial stress |σ_{ax}| [MPa]";
    double e_max = 0;
    for (size_t k = 0; k < res.final_runs.size(); ++k) {
      const std::string seed = " (seed " + std::to_string(o.seed + k) + ")";
      ss.series.push_back(curve(res.final_runs[k].compression_run, "compression" + seed, "lines lw 2"));
      ss.series.push_back(curve(res.final_runs[k].tension_run, "tension" + seed, "lines lw 2 dt 2"));
      for (const auto& s : ss.series)
        for (double x : s.x) e_max = std::max(e_max, x);
    }
    ss.series.push_back({"target σ_c", {0, e_max}, {t.sigma_c / 1e6, t.sigma_c / 1e6}, "lines lc rgb 'black' dt 3"});
    ss.series.push_back({"target σ_t", {0, e_max}, {t.sigma_t / 1e6, t.sigma_t / 1e6}, "lines lc rgb 'gray40' dt 3"});
    const double e_lin = std::min(e_max, t.sigma_c / t.E * 100.0);
    ss.series.push_back({"target E", {0, e_lin}, {0, t.E * e_lin / 100.0 / 1e6}, "lines lc rgb 'red' dt 4"});
    draw(ss, dir.string(), gnuplot);
    figures.push_back("stress_strain.png");

    Figure conv;
    conv.name = "convergence";
    conv.title = "calibration: error of each target per iteration";
    conv.xlabel = "iteration";
    conv.ylabel = "error [relative; ν absolute]";
    conv.key = "top right";
    PlotSeries eE{"E", {}, {}, "linespoints pt 7"}, enu{"ν", {}, {}, "linespoints pt 5"},
        ec{"σ_c", {}, {}, "linespoints pt 9"}, et{"σ_t", {}, {}, "linespoints pt 11"};
    for (const auto& s : res.steps) {
      if (!s.measured.ok) continue;
      eE.x.push_back(s.iteration);
      eE.y.push_back(s.measured.E / t.E - 1);
      enu.x.push_back(s.iteration);
      enu.y.push_back(s.measured.nu - t.nu);
      ec.x.push_back(s.iteration);
      ec.y.push_back(s.measured.sigma_c / t.sigma_c - 1);
      et.x.push_back(s.iteration);
      et.y.push_back(s.measured.sigma_t / t.sigma_t - 1);
    }
    conv.series = {eE, enu, ec, et};
    conv.extra = {"set xtics 1", "set grid"};
    draw(conv, dir.string(), gnuplot);
    figures.push_back("convergence.png");
  }

  nlohmann::ordered_json j;
  j["material"] = material.name;
  j["material_file"] = material.file;
  j["dim"] = o.dim;
  j["program_version"] = kVersion;
  j["git_revision"] = kGitRevision;
  j["seed"] = o.seed;
  j["seeds"] = o.seeds;
  j["virtual_tests"] = res.virtual_tests;
  j["first_guess"] = res.first_guess;
  j["model"] = res.model;
  j["model_reason"] = res.model_reason;
  j["seconds"] = res.seconds;
  j["converged"] = res.converged;
  j["calibrated_material_file"] = res.material_path;
  // Filled apart and then moved in: an ordered_json is a vector of its keys,
  // so a reference to one member dangles once the next is added.
  nlohmann::ordered_json targets = nlohmann::ordered_json::object(), achieved = targets, errors = targets,
                         within = targets;
  for (const TargetResult& r : res.targets) {
    targets[r.key] = r.target;
    achieved[r.key] = {{"mean", r.mean}, {"sd", r.sd}};
    errors[r.key] = r.key == "nu" ? r.error / r.target : r.error;
    within[r.key] = r.within;
  }
  j["targets"] = std::move(targets);
  j["achieved"] = std::move(achieved);
  j["relative_errors"] = std::move(errors);
  j["within_tolerance"] = std::move(within);
  j["absolute_error_nu"] = res.targets.size() > 1 ? res.targets[1].error : NAN;
  j["tolerances"] = {{"E", o.tol_E}, {"nu_absolute", o.tol_nu}, {"sigma", o.tol_sigma}};
  const LawParams& p = o.dim == 3 ? res.calibrated.params_3d : res.calibrated.params;
  j["micro_parameters"] = p;
  j["micro_groups"] = micro_groups_of(law_schema(material.law), p, material.reference_radius);
  j["reference_radius"] = material.reference_radius;
  auto& its = j["iterations"] = nlohmann::ordered_json::array();
  for (const auto& s : res.steps)
    its.push_back({{"iteration", s.iteration}, {"params", s.params}, {"ok", s.measured.ok}, {"E", s.measured.E},
                   {"nu", s.measured.nu}, {"sigma_c", s.measured.sigma_c}, {"sigma_t", s.measured.sigma_t}});
  j["messages"] = res.messages;
  {
    std::ofstream out(dir / "summary.json");
    out << j.dump(2) << "\n";
  }

  std::ofstream md(dir / "index.md");
  md << "# Calibration of " << material.name << " (" << o.dim << "D)\n\n";
  md << (res.converged ? "All targets were met within tolerance" : "**Not every target was met**") << " after "
     << res.steps.size() << " iterations; " << res.virtual_tests << " virtual tests in " << g4(res.seconds) << " s. "
     << "Calibrated material file: `" << fs::path(res.material_path).filename().string() << "`.\n\n";
  md << "Model: " << res.model << " — " << res.model_reason << ". First guess: " << res.first_guess << ".\n\n";
  for (const auto& m : res.messages) md << "- " << m << "\n";
  md << "\n## Targets and achieved values (mean ± sd over " << res.final_runs.size() << " packing seeds)\n\n";
  md << "| property | target | achieved | error | tolerance | within |\n|---|---|---|---|---|---|\n";
  for (const TargetResult& r : res.targets) {
    const bool abs_err = r.key == "nu";
    md << "| " << r.key << " | " << g4(r.target) << " | " << g4(r.mean) << " ± " << g4(r.sd) << " | "
       << (abs_err ? g4(r.error) : g4(100 * r.error) + " %") << " | " << (abs_err ? g4(r.tolerance) : g4(100 * r.tolerance) + " %")
       << " | " << (r.within ? "yes" : "**no**") << " |\n";
  }
  md << "\nUnits: E, σ in Pa. 2D runs are plane strain, converted to E, ν (DESIGN.md §4).\n";
  md << "\n## Calibrated micro parameters (at reference radius " << g4(material.reference_radius) << " m)\n\n| parameter | value |\n|---|---|\n";
  for (const auto& [k, v] : p) md << "| " << k << " | " << g4(v) << " |\n";
  md << "\n## Iterations\n\n| it | knc | K_T/K_nc | R_T/R_n | rn | E | ν | σc | σt |\n|---|---|---|---|---|---|---|---|---|\n";
  const CalibrationNames n = calibration_names(material.law);
  for (const auto& s : res.steps) {
    md << "| " << s.iteration << " | " << g4(s.params.at(n.knc)) << " | " << g4(n.kt_knc(s.params)) << " | "
       << g4(n.rt_rn(s.params)) << " | " << g4(s.params.at(n.rn)) << " | ";
    if (s.measured.ok)
      md << g4(s.measured.E) << " | " << g4(s.measured.nu) << " | " << g4(s.measured.sigma_c) << " | " << g4(s.measured.sigma_t) << " |\n";
    else
      md << "failed: " << s.measured.error << " | | | |\n";
  }
  md << "\n## Figures\n\n";
  if (figures.empty()) md << "(gnuplot was not found: no figures; install gnuplot-nox)\n";
  for (const auto& f : figures) md << "![" << f << "](" << f << ")\n\n";
}

}  // namespace demlab
