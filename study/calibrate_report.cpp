// The calibration report: index.md (targets, achieved mean ± spread, the
// chosen iteration, the iteration table, the figures), summary.json under
// stable keys, and three figures: the chosen iteration's compression and
// tension curves, each against its targets with their tolerance bands, and
// the error of each target over the iterations in units of its tolerance.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "engine/core/version.hpp"
#include "engine/io/run_file.hpp"
#include "reports/envelope.hpp"
#include "reports/gnuplot.hpp"
#include "study/calibrate.hpp"
#include "study/format.hpp"
#include "study/calibration_names.hpp"
#include "study/micro_groups.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::string g4(double v) { return format_g(v, 4); }

// One look per target, the same in every figure: the target's line, its
// band and its convergence curve share a colour; the lines differ in dash too.
struct TargetLook {
  const char* key;
  const char* label;   // as the figures write it
  const char* colour;  // gnuplot rgb
  int dash;            // gnuplot dt
  double Macro::*value;
};
const TargetLook kLooks[] = {{"E", "E", "#1b7837", 3, &Macro::E},
                             {"nu", "ν", "#762a83", 5, &Macro::nu},
                             {"sigma_c", "σ_c", "#b2182b", 2, &Macro::sigma_c},
                             {"sigma_t", "σ_t", "#2166ac", 4, &Macro::sigma_t},
                             {"sigma_t_brazilian", "σ_t,BTS", "#35978f", 7, &Macro::sigma_t_brazilian},
                             {"E_tension", "E in tension", "#8c510a", 6, &Macro::E_tension},
                             {"friction_angle", "φ", "#e08214", 8, &Macro::friction_angle},
                             {"hoek_brown_mi", "m_i", "#542788", 9, &Macro::hoek_brown_mi}};

const TargetLook& look_of(const std::string& key) {
  for (const TargetLook& l : kLooks)
    if (key == l.key) return l;
  simulation_error("calibration report: no figure style for target '", key, "'");
}

std::string line_style(const TargetLook& l) {
  return "lines lw 2 dt " + std::to_string(l.dash) + " lc rgb '" + l.colour + "'";
}
std::string band_style(const TargetLook& l) {
  return std::string("filledcurves closed fs transparent solid 0.18 noborder lc rgb '") + l.colour + "'";
}
bool relative(const TargetResult& r) { return r.key != "nu" && r.key != "friction_angle"; }

// A closed polygon, drawn filled: the band of a tolerance.
PlotSeries polygon(const std::string& title, std::vector<double> x, std::vector<double> y, const std::string& style) {
  x.push_back(x.front());
  y.push_back(y.front());
  return {title, std::move(x), std::move(y), style};
}

std::string tolerance_text(const TargetResult& r) {
  return relative(r) ? "± " + g4(100 * r.tolerance) + " %" : "± " + g4(r.tolerance);
}

// What one test's figure plots: its run, the columns and the targets it is held against.
struct TestPlot {
  const char* test;                 // compression, tension, brazilian
  std::string Macro::*run;
  const char *x_column, *y_column;  // |y| [Pa] against |x| × x_scale
  double x_scale;
  const char *xlabel, *ylabel;
  const char *strength, *modulus;   // target keys; "" none
};
const TestPlot kCompressionPlot{"compression", &Macro::compression_run, "strain_axial", "stress_axial", 100.0,
                                "axial strain |ε_{ax}| [%]", "axial stress |σ_{ax}| [MPa]", "sigma_c", "E"};
const TestPlot kTensionPlot{"tension", &Macro::tension_run, "strain_axial", "stress_axial", 100.0,
                            "axial strain |ε_{ax}| [%]", "axial stress |σ_{ax}| [MPa]", "sigma_t", "E_tension"};
// σ_BTS = 2F/(πDt) against the platen closing; no modulus line (the disc's
// force–closing slope is no Young's modulus).
const TestPlot kBrazilianPlot{"brazilian", &Macro::brazilian_run, "displacement", "stress_bts", 1e6,
                              "platen displacement δ [µm]", "σ_{BTS} = 2F/(πDt) [MPa]", "sigma_t_brazilian", ""};

// The confined test's σ1 against the axial strain; its target is the envelope's (envelope_figure).
const TestPlot kConfinedPlot{"confined", &Macro::confined_run, "strain_axial", "stress_axial", 100.0,
                             "axial strain |ε_{ax}| [%]", "axial stress σ_1 [MPa]", "", ""};

// |y| [MPa] against |x| × x_scale of a run, or empty if unreadable.
PlotSeries curve(const std::string& run, const TestPlot& p, const std::string& title, const std::string& style) {
  PlotSeries s{title, {}, {}, style};
  try {
    const RunRecord r = read_run_file(run);
    const auto& e = r.column(p.x_column);
    const auto& sig = r.column(p.y_column);
    for (size_t k = 0; k < e.size(); ++k) {
      s.x.push_back(std::abs(e[k]) * p.x_scale);
      s.y.push_back(std::abs(sig[k]) / 1e6);
    }
  } catch (const std::exception&) {
  }
  return s;
}

// The spread of a target over the seeds in units of its tolerance (relative for E and σ).
double spread_over_tolerance(const TargetResult& r) {
  return (relative(r) ? r.sd / std::abs(r.target) : r.sd) / r.tolerance;
}

const TargetResult* find_target(const CalibrationResult& res, const std::string& key) {
  for (const TargetResult& r : res.targets)
    if (r.key == key) return &r;
  return nullptr;
}

// The confined test's peak and the two-point envelope's parameters.
void add_confined(nlohmann::ordered_json& j, const Macro& m) {
  j["sigma_1_confined"] = m.sigma_1_confined;
  j["sigma_3_confined"] = m.sigma_3_confined;
  j["friction_angle"] = m.friction_angle;
  j["hoek_brown_mi"] = m.hoek_brown_mi;
}

double finite_max(const std::vector<double>& v, double start) {
  for (double x : v)
    if (std::isfinite(x)) start = std::max(start, x);
  return start;
}

// The chosen iteration's curves of one test (compression or tension) on
// every seed, with the test's strength target as a line inside its band
// and the modulus target as a line from the origin inside its wedge. The
// axes are set to hold the curves and the bands whole, so no target sits
// on the frame.
Figure test_figure(const CalibrationResult& res, const CalibrationOptions& o, const TestPlot& plot) {
  Figure f;
  const std::string test = plot.test;
  const bool brazilian = &plot == &kBrazilianPlot, confined = &plot == &kConfinedPlot;
  f.name = brazilian ? "stress_displacement_brazilian" : "stress_strain_" + test;
  f.title = "chosen iteration " + std::to_string(res.chosen_iteration) +
            (brazilian  ? ": Brazilian test against the targets"
             : confined ? ": confined compression at σ_3 = " + g4(o.confinement_ratio) + " × the target σ_c"
                        : ": uniaxial " + test + " against the targets");
  f.xlabel = plot.xlabel;
  f.ylabel = plot.ylabel;
  double x_max = 0, y_max = 0;
  for (size_t k = 0; k < res.final_runs.size(); ++k) {
    const Macro& m = res.final_runs[k];
    PlotSeries c = curve(m.*plot.run, plot, test + " (seed " + std::to_string(o.seed + k) + ")",
                         "lines lw 1.5 lc rgb '#333333' dt " + std::to_string(1 + k % 5));
    x_max = finite_max(c.x, x_max);
    y_max = finite_max(c.y, y_max);
    f.series.push_back(std::move(c));
  }
  const TargetResult* strength = *plot.strength ? find_target(res, plot.strength) : nullptr;
  const TargetResult* modulus = *plot.modulus ? find_target(res, plot.modulus) : nullptr;
  if (strength) y_max = std::max(y_max, strength->target * (1 + strength->tolerance) / 1e6);
  if (modulus && x_max == 0 && strength) x_max = 1.5 * strength->target / modulus->target * 100.0;
  if (x_max == 0) x_max = 1.0;
  x_max *= 1.05;
  y_max *= 1.12;
  if (strength) {
    const TargetLook& l = look_of(strength->key);
    const double s = strength->target / 1e6, lo = s * (1 - strength->tolerance), hi = s * (1 + strength->tolerance);
    f.series.push_back(polygon("target " + std::string(l.label) + " " + tolerance_text(*strength), {0, x_max, x_max, 0},
                               {lo, lo, hi, hi}, band_style(l)));
    f.series.push_back({"target " + std::string(l.label) + " = " + g4(s) + " MPa", {0, x_max}, {s, s}, line_style(l)});
  }
  if (modulus) {
    // The modulus line runs to where it leaves the plot, its wedge with it.
    // 2D runs are plane strain: their curves rise with E′ = E/(1 − ν²), ν the target's.
    const TargetLook& l = look_of(modulus->key);
    const TargetResult* nu = find_target(res, "nu");
    const bool plane_strain = o.dim == 2 && nu;
    const double modulus_of_curve = plane_strain ? modulus->target / (1 - nu->target * nu->target) : modulus->target;
    const std::string name = plane_strain ? std::string(l.label) + "′" : std::string(l.label);
    const double slope = modulus_of_curve / 1e6 / 100.0;  // MPa per %
    const double x_end = std::min(x_max, y_max / slope);
    const double lo = slope * (1 - modulus->tolerance), hi = slope * (1 + modulus->tolerance);
    const double x_lo = std::min(x_max, y_max / lo), x_hi = std::min(x_max, y_max / hi);
    std::vector<double> wx{0, x_lo}, wy{0, lo * x_lo};
    if (x_lo == x_max && x_hi < x_max) wx.push_back(x_max), wy.push_back(y_max);  // the corner between the two edges
    wx.push_back(x_hi);
    wy.push_back(hi * x_hi);
    f.series.push_back(polygon("target " + name + " " + tolerance_text(*modulus), wx, wy, band_style(l)));
    f.series.push_back({"target " + name + (plane_strain ? " = E/(1 − ν²)" : "") + " = " + g4(modulus_of_curve / 1e9) +
                            " GPa",
                        {0, x_end}, {0, slope * x_end}, line_style(l)});
  }
  f.extra = {"set xrange [0:" + g4(x_max) + "]", "set yrange [0:" + g4(y_max) + "]"};
  f.key = "outside right top";
  f.width = 1000;
  return f;
}

// A target's error over the iterations divided by its tolerance, so that
// every target reads on one axis and ±1 is the band of each: the mean over
// the seeds joined by a line, each seed an open symbol (the spread), the
// chosen iteration a vertical line. The axis is linear inside ±1 and
// logarithmic beyond (asinh), so a first guess off by 80 % does not squash
// the iterations that matter.
double normalised_error(const TargetResult& r, double value) {
  return (relative(r) ? value / r.target - 1 : value - r.target) / r.tolerance;
}

Figure convergence_figure(const CalibrationResult& res) {
  Figure f;
  f.name = "convergence";
  f.title = "error of each target per iteration, in units of its tolerance (open symbols: one packing seed each)";
  f.xlabel = "iteration";
  f.ylabel = "error / tolerance (E, σ, m_i relative; ν, φ absolute)";
  f.key = "outside right top";
  f.width = 1000;
  int last = 0;
  for (const CalibrationStep& s : res.steps) last = std::max(last, s.iteration);
  double y_max = 3;
  std::vector<PlotSeries> lines, seeds;
  for (const TargetResult& r : res.targets) {
    const TargetLook& l = look_of(r.key);
    PlotSeries mean{std::string(l.label) + " (mean over seeds)", {}, {}, "linespoints lw 2 pt 7 ps 1.2 lc rgb '" +
                                                                     std::string(l.colour) + "' dt " + std::to_string(l.dash)};
    PlotSeries each{"", {}, {},  // no legend entry: the title says what open symbols are
                    "points pt 6 ps 0.9 lc rgb '" + std::string(l.colour) + "'"};
    for (const CalibrationStep& s : res.steps) {
      // not ok: the iteration failed; not finite: its test did not run (a reported-only target)
      if (!s.measured.ok || !std::isfinite(s.measured.*l.value)) continue;
      mean.x.push_back(s.iteration);
      mean.y.push_back(normalised_error(r, s.measured.*l.value));
      for (const Macro& m : s.seeds) {
        if (!m.ok || !std::isfinite(m.*l.value)) continue;
        each.x.push_back(s.iteration);
        each.y.push_back(normalised_error(r, m.*l.value));
      }
    }
    for (double y : mean.y) y_max = std::max(y_max, std::abs(y));
    for (double y : each.y) y_max = std::max(y_max, std::abs(y));
    lines.push_back(std::move(mean));
    if (!each.x.empty()) seeds.push_back(std::move(each));
  }
  y_max *= 1.2;
  const double x0 = -0.5, x1 = last + 0.5;
  f.series.push_back(polygon("within tolerance (±1)", {x0, x1, x1, x0}, {-1, -1, 1, 1},
                             "filledcurves closed fs transparent solid 0.25 noborder lc rgb '#999999'"));
  if (res.chosen_iteration >= 0)
    f.series.push_back({"chosen: iteration " + std::to_string(res.chosen_iteration),
                        {double(res.chosen_iteration), double(res.chosen_iteration)}, {-y_max, y_max},
                        "lines lw 2 dt 2 lc rgb 'black'"});
  for (auto& s : lines) f.series.push_back(std::move(s));
  for (auto& s : seeds) f.series.push_back(std::move(s));
  std::string tics = "set ytics (\"0\" 0";
  for (double t : {1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 1e4, 1e5})
    if (t <= y_max) tics += ", \"" + g4(t) + "\" " + g4(t) + ", \"-" + g4(t) + "\" -" + g4(t);
  f.extra = {"set nonlinear y via asinh(y) inverse sinh(y)", "set yrange [-" + g4(y_max) + ":" + g4(y_max) + "]",
             tics + ")", "set xrange [" + g4(x0) + ":" + g4(x1) + "]", "set xtics 1"};
  return f;
}

// The chosen iteration's two-point envelope on every seed, (0, σc) and
// (σ3, σ1 at the confined peak), against the target's: the Mohr–Coulomb
// line through the target σc at the target φ, or the Hoek–Brown curve of
// the target m_i with σci the target σc.
Figure envelope_figure(const CalibrationResult& res, const MaterialFile& material) {
  Figure f;
  f.name = "envelope";
  f.title = "chosen iteration " + std::to_string(res.chosen_iteration) + ": the peaks against the target envelope (" +
            (res.friction_primary == "friction_angle" ? "Mohr–Coulomb φ" : "Hoek–Brown m_i") + ")";
  f.xlabel = "confining stress σ_3 [MPa]";
  f.ylabel = "σ_1 at the peak [MPa]";
  f.key = "top left";
  double s3_max = 0;
  for (size_t k = 0; k < res.final_runs.size(); ++k) {
    const Macro& m = res.final_runs[k];
    s3_max = std::max(s3_max, m.sigma_3_confined / 1e6);
    f.series.push_back({"seed " + std::to_string(k + 1) + " (φ = " + format_g(m.friction_angle, 3) + "°, m_i = " +
                            format_g(m.hoek_brown_mi, 3) + ")",
                        {0.0, m.sigma_3_confined / 1e6}, {m.sigma_c / 1e6, m.sigma_1_confined / 1e6},
                        "linespoints lw 1.5 pt 7 ps 1.3 lc rgb '#333333' dt " + std::to_string(1 + k % 5)});
  }
  const MacroTargets& t = material.macro;
  const bool by_phi = res.friction_primary == "friction_angle";
  PlotSeries target{by_phi ? "target: Mohr–Coulomb, φ = " + g4(t.friction_angle) + "°"
                           : "target: Hoek–Brown, m_i = " + g4(t.hoek_brown_mi) + ", σ_ci = σ_c",
                    {}, {}, line_style(look_of(res.friction_primary))};
  const int n = 40;
  for (int i = 0; i <= n; ++i) {
    const double s3 = 1.25 * s3_max * i / n * 1e6;
    const double s1 = by_phi ? t.sigma_c + mohr_coulomb_q(t.friction_angle * M_PI / 180.0) * s3
                             : s3 + t.sigma_c * std::sqrt(t.hoek_brown_mi * s3 / t.sigma_c + 1.0);
    target.x.push_back(s3 / 1e6);
    target.y.push_back(s1 / 1e6);
  }
  f.series.push_back(std::move(target));
  return f;
}

}  // namespace

void write_calibration_report(const CalibrationResult& res, const MaterialFile& material, const CalibrationOptions& o) {
  const fs::path dir = res.report_dir;
  fs::create_directories(dir);
  std::vector<std::string> figures;
  std::string gnuplot;
  try {
    gnuplot = find_gnuplot();
  } catch (const ToolError&) {
  }
  if (!gnuplot.empty()) {
    std::vector<Figure> all = {test_figure(res, o, kCompressionPlot)};
    // a test's figure when the calibration ran it
    const Macro* any = res.final_runs.empty() ? nullptr : &res.final_runs.front();
    if (!any || !any->tension_run.empty()) all.push_back(test_figure(res, o, kTensionPlot));
    if (any && !any->brazilian_run.empty()) all.push_back(test_figure(res, o, kBrazilianPlot));
    // a confined test without an envelope (it failed) has no curve to draw: its friction targets are "not measured"
    const bool envelope = std::all_of(res.final_runs.begin(), res.final_runs.end(),
                                      [](const Macro& m) { return m.confined_error.empty(); });
    if (any && !any->confined_run.empty() && envelope) {
      all.push_back(test_figure(res, o, kConfinedPlot));
      all.push_back(envelope_figure(res, material));
    }
    all.push_back(convergence_figure(res));
    for (const Figure& f : all) {
      draw(f, dir.string(), gnuplot);
      figures.push_back(f.name + ".png");
    }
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
  j["chosen_iteration"] = res.chosen_iteration;
  j["iterated"] = res.iterated;
  j["calibrated_material_file"] = res.material_path;
  j["uncalibrated"] = res.uncalibrated;
  // Filled apart and then moved in: an ordered_json is a vector of its keys,
  // so a reference to one member dangles once the next is added.
  nlohmann::ordered_json targets = nlohmann::ordered_json::object(), achieved = targets, errors = targets,
                         within = targets, spread = targets;
  for (const TargetResult& r : res.targets) {
    targets[r.key] = r.target;
    achieved[r.key] = {{"mean", r.mean}, {"sd", r.sd}};
    errors[r.key] = r.key == "nu" ? r.error / r.target : r.error;
    within[r.key] = r.within;
    spread[r.key] = spread_over_tolerance(r);
  }
  j["targets"] = std::move(targets);
  j["achieved"] = std::move(achieved);
  j["relative_errors"] = std::move(errors);
  j["within_tolerance"] = std::move(within);
  j["seed_spread_over_tolerance"] = std::move(spread);
  j["absolute_error_nu"] = res.targets.size() > 1 ? res.targets[1].error : NAN;
  j["tolerances"] = {{"E", o.tol_E}, {"nu_absolute", o.tol_nu}, {"sigma", o.tol_sigma}};
  const bool friction = !res.friction_primary.empty();
  if (friction) {
    j["tolerances"]["friction_angle_absolute_deg"] = o.tol_phi;
    j["tolerances"]["hoek_brown_mi"] = o.tol_mi;
  }
  const LawParams& p = o.dim == 3 ? res.calibrated.params_3d : res.calibrated.params;
  j["micro_parameters"] = p;
  j["micro_groups"] = micro_groups_of(law_schema(material.law), p, material.reference_radius);
  j["reference_radius"] = material.reference_radius;
  const bool bts = find_target(res, "sigma_t_brazilian") != nullptr;
  nlohmann::ordered_json its = nlohmann::ordered_json::array();
  for (const auto& s : res.steps) {
    nlohmann::ordered_json seeds = nlohmann::ordered_json::array();
    for (const Macro& m : s.seeds) {
      seeds.push_back({{"ok", m.ok}, {"E", m.E}, {"nu", m.nu}, {"sigma_c", m.sigma_c}, {"sigma_t", m.sigma_t}});
      if (bts) seeds.back()["sigma_t_brazilian"] = m.sigma_t_brazilian;
      if (friction) add_confined(seeds.back(), m);
    }
    its.push_back({{"iteration", s.iteration}, {"params", s.params}, {"ok", s.measured.ok}, {"E", s.measured.E},
                   {"nu", s.measured.nu}, {"sigma_c", s.measured.sigma_c}, {"sigma_t", s.measured.sigma_t}});
    if (bts) its.back()["sigma_t_brazilian"] = s.measured.sigma_t_brazilian;
    if (friction) add_confined(its.back(), s.measured);
    its.back()["seeds"] = std::move(seeds);
  }
  j["iterations"] = std::move(its);
  // Only for materials that give the new targets, so older summaries keep their keys.
  if (bts) j["tensile_primary"] = res.tensile_primary;
  if (friction) {
    j["friction_primary"] = res.friction_primary;
    j["confinement_ratio"] = o.confinement_ratio;
  }
  j["messages"] = res.messages;
  j["warnings"] = res.warnings;
  {
    std::ofstream out(dir / "summary.json");
    out << j.dump(2) << "\n";
  }

  std::ofstream md(dir / "index.md");
  md << "# Calibration of " << material.name << " (" << o.dim << "D)\n\n";
  for (const auto& w : res.warnings) md << "**Warning: " << w << ".**\n\n";
  md << (res.converged ? "All targets were met within tolerance" : "**Not every target was met**") << " after "
     << res.steps.size() << " iteration" << (res.steps.size() == 1 ? "" : "s") << "; " << res.virtual_tests
     << " virtual tests in " << g4(res.seconds) << " s. ";
  if (res.chosen_iteration >= 0)
    md << "**Chosen: iteration " << res.chosen_iteration << "** of " << res.steps.size()
       << " (the smallest worst error/tolerance over the targets in reach); its parameters are in `"
       << fs::path(res.material_path).filename().string() << "`"
       << (res.iterated ? "" : ", which holds the first guess, not calibrated parameters") << ". ";
  md << "Other dimension: " << res.uncalibrated << ".\n\n";
  md << "Model: " << res.model << " — " << res.model_reason << ". First guess: " << res.first_guess << ".\n\n";
  for (const auto& m : res.messages) md << "- " << m << "\n";
  md << "\n## Targets and achieved values (iteration " << res.chosen_iteration << ", mean ± sd over "
     << res.final_runs.size() << " packing seeds)\n\n";
  md << "| property | target | achieved | error | tolerance | within | seed spread (sd) / tolerance |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const TargetResult& r : res.targets) {
    const bool abs_err = !relative(r);
    if (!std::isfinite(r.mean)) {  // a confined test that failed on every seed
      md << "| " << r.key << " | " << g4(r.target) << " | not measured | | " << (abs_err ? g4(r.tolerance) : g4(100 * r.tolerance) + " %")
         << " | **no** | |\n";
      continue;
    }
    md << "| " << r.key << " | " << g4(r.target) << " | " << g4(r.mean) << " ± " << g4(r.sd) << " | "
       << (abs_err ? g4(r.error) : g4(100 * r.error) + " %") << " | " << (abs_err ? g4(r.tolerance) : g4(100 * r.tolerance) + " %")
       << " | " << (r.within ? "yes" : "**no**") << " | " << g4(spread_over_tolerance(r)) << " |\n";
  }
  if (bts)
    md << "\nTensile strength: R_n is stepped by `" << res.tensile_primary << "` ("
       << (res.tensile_primary == "sigma_t" ? "the direct tension test; the Brazilian σt,BTS = 2F_max/(πDt), which "
                                              "steps nothing, is measured once, on the chosen iteration's packings, "
                                              "and reported beside it"
                                            : "the Brazilian test, σt,BTS = 2F_max/(πDt); no direct tension test is run")
       << ").\n";
  if (friction)
    md << "\nFriction: μ is stepped by `" << res.friction_primary << "`, the envelope through the uniaxial peak and "
          "one confined peak at σ3 = " << g4(o.confinement_ratio) << " × the target σc (Mohr–Coulomb φ from the slope "
          "q = (σ1 − σc)/σ3, Hoek–Brown m_i = ((σ1 − σ3)²/σc² − 1) σc/σ3; reports/envelope.hpp). A two-point envelope: "
          "the envelope study (docs/reports.md) fits more confinements.\n";
  if (const TargetResult* nu = find_target(res, "nu"); nu && res.final_runs.size() > 1) {
    const double se = nu->sd / std::sqrt(static_cast<double>(res.final_runs.size()));
    md << "\nν over the seeds: sd " << g4(nu->sd) << " against the tolerance " << g4(nu->tolerance) << " ("
       << g4(spread_over_tolerance(*nu)) << " × the tolerance; the mean's standard error sd/√" << res.final_runs.size()
       << " = " << g4(se) << ")"
       << (nu->sd > nu->tolerance ? ": one packing alone can miss ν by more than the tolerance, so the mean over the "
                                    "seeds is what is matched; more --seeds narrow it"
                                  : ": one packing stays within the tolerance")
       << ".\n";
  }
  md << "\nUnits: E, σ in Pa. 2D runs are plane strain; E and ν are converted from E′, ν′ "
        "(docs/calibration.md, \"Reading the report\").\n";
  md << "\n## Calibrated micro parameters (at reference radius " << g4(material.reference_radius) << " m)\n\n| parameter | value |\n|---|---|\n";
  for (const auto& [k, v] : p) md << "| " << k << " | " << g4(v) << " |\n";
  md << "\n## Iterations\n\n| it | knc | K_T/K_nc | R_T/R_n | rn | E | ν | σc | σt |" << (bts ? " σt,BTS |" : "")
     << (friction ? " μ | σ1 at σ3 | φ [deg] | m_i |" : "") << "\n|---|---|---|---|---|---|---|---|---|" << (bts ? "---|" : "")
     << (friction ? "---|---|---|---|" : "") << "\n";
  const CalibrationNames n = calibration_names(material.law);
  for (const auto& s : res.steps) {
    md << "| " << (s.iteration == res.chosen_iteration ? "**" + std::to_string(s.iteration) + " (chosen)**" : std::to_string(s.iteration))
       << " | " << g4(s.params.at(n.knc)) << " | " << g4(n.kt_knc(s.params)) << " | "
       << g4(n.rt_rn(s.params)) << " | " << g4(s.params.at(n.rn)) << " | ";
    if (s.measured.ok)
      md << g4(s.measured.E) << " | " << g4(s.measured.nu) << " | " << g4(s.measured.sigma_c) << " | " << g4(s.measured.sigma_t)
         << (bts ? " | " + (std::isfinite(s.measured.sigma_t_brazilian) ? g4(s.measured.sigma_t_brazilian) : "not run") : "")
         << (friction ? " | " + g4(s.params.at(res.friction_parameter)) + " | " + g4(s.measured.sigma_1_confined) + " at " +
                            g4(s.measured.sigma_3_confined) + " | " + g4(s.measured.friction_angle) + " | " +
                            g4(s.measured.hoek_brown_mi)
                      : "")
         << " |\n";
    else
      md << "failed: " << s.measured.error << " | | | |" << (bts ? " |" : "") << (friction ? " | | | |" : "") << "\n";
  }
  md << "\n## Figures\n\n";
  if (figures.empty()) md << "(gnuplot was not found: no figures; install gnuplot-nox)\n";
  for (const auto& f : figures) md << "![" << f << "](" << f << ")\n\n";
}

}  // namespace demlab
