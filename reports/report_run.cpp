// The `run` report: one run's macro properties and its four figures.
#include <filesystem>

#include "engine/core/error.hpp"
#include "reports/report_parts.hpp"
#include "reports/specimen.hpp"

namespace demlab::report {
ReportResult write_run_report(const ReportRequest& req) {
  const RunSet& set = req.sets.at(0);
  ReportResult res;
  res.skipped = set.skipped;
  if (set.runs.size() + set.skipped.size() > 1)
    input_error("report kind 'run' takes one run file, got ", set.runs.size() + set.skipped.size(),
                " (use --kind relations for a set)");
  std::vector<const RunRecord*> used;
  const std::vector<RunProperties> props = extract_set(set, req.options.extract, res.skipped, &used);
  if (props.empty()) no_usable_run(set, res.skipped);
  const RunProperties& p = props[0];
  const RunRecord& run = *used[0];
  res.runs_used = 1;

  auto figures = run_figures(run, p, "", req.options.width, req.options.height);
  // The specimen after the test, from the last snapshot (docs/running.md "Seeing the specimen").
  const auto picture = specimen_picture(run, "specimen", req.options.width, req.options.height);
  if (picture) figures.push_back(picture->figure);
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  nlohmann::json j = run_json(p);
  j["kind"] = "run";
  j["sign_convention"] = "tension positive; sigma_c and sigma_t are magnitudes";
  j["law"] = attr_or_dash(run, "law");
  j["material"] = attr_or_dash(run, "material");
  j["protocol"] = attr_or_dash(run, "protocol");
  j["program_version"] = attr_or_dash(run, "program_version");
  j["git_revision"] = attr_or_dash(run, "git_revision");
  j["seed"] = jnum(run.number.count("seed") ? run.number.at("seed") : NAN);
  j["skipped"] = skipped_json(res.skipped);
  nlohmann::json figs = nlohmann::json::array();
  for (const Figure& f : figures) figs.push_back(f.name + ".png");
  j["figures"] = figs;
  if (picture) j["specimen"] = {{"figure", "specimen.png"}, {"broken_tension_drawn", picture->tension},
                                {"broken_shear_drawn", picture->shear}};

  std::string md;
  md += "# Run report: " + std::filesystem::path(p.source).filename().string() + "\n\n";
  md += cat("- run file: `", p.source, "`\n- test: ", test_name(p.test), p.test_inferred ? " (inferred from the strain sign)" : "",
            ", ", p.dim, "D\n- protocol: ", attr_or_dash(run, "protocol"), "; material: ", attr_or_dash(run, "material"), "; law: ",
            attr_or_dash(run, "law"), "; seed: ", run.number.count("seed") ? num(run.number.at("seed"), 12) : std::string("–"),
            "\n- written by demlab ", attr_or_dash(run, "program_version"), " (", attr_or_dash(run, "git_revision"), ") at ",
            attr_or_dash(run, "created"), "\n- sign convention: tension positive; strengths are magnitudes\n\n");
  md += "## Macro properties\n\n| property | value |\n|---|---|\n";
  md += "| E' (apparent" + std::string(p.dim == 2 ? ", plane strain" : "") + ") | " + stress(p.E_prime) + " |\n";
  md += "| ν' | " + num(p.nu_prime) + " |\n";
  md += "| E | " + stress(p.E) + " |\n| ν | " + num(p.nu) + " |\n";
  md += "| conversion | " + p.conversion + " |\n";
  md += std::string("| ") + (p.test == TestKind::compression ? "σc" : "σt") + " (peak) | " + stress(p.peak_stress) + " |\n";
  md += "| axial strain at peak | " + num(p.strain_at_peak) + " |\n";
  md += "| elastic limit (first significant bond failure) | " +
        (p.has_elastic_limit ? stress(p.elastic_limit_stress) + " at strain " + num(p.elastic_limit_strain)
                             : std::string("none recorded")) + " |\n";
  md += "| initial bonds | " + num(p.bonds_initial, 8) + " |\n\n";
  md += "## Fits on the linear part\n\n";
  md += cat("Window: records ", p.window_first, " to ", p.window_last - 1, " (", p.window_method, ").\n\n");
  // The lateral fit's slope is −ν': print the property, not the slope, so a reader sees ν' = 0.25, not −0.25.
  md += "| fit | result | intercept | R² |\n|---|---|---|---|\n";
  md += "| σ_ax = a + E' ε_ax | E' = " + stress(p.E_prime) + " | a = " + stress(p.stress_fit.intercept) + " | " +
        num(p.stress_fit.r2, 6) + " |\n";
  md += "| ε_lat = b − ν' ε_ax | ν' = " + num(p.nu_prime) + " | b = " + num(p.lateral_fit.intercept, 6) + " | " +
        num(p.lateral_fit.r2, 6) + " |\n\n";
  md += md_notes(p.notes);
  md += "## Figures\n\n";
  for (const Figure& f : figures) md += md_figure(f.name + ".png", picture && f.name == picture->figure.name ? picture->caption : f.title);
  if (!picture) md += "No specimen picture: the run file holds no snapshot.\n\n";
  if (!p.params.empty()) {
    md += "## Micro parameters\n\n| parameter | value |\n|---|---|\n";
    for (const auto& [k, v] : p.params) md += "| " + k + " | " + num(v, 8) + " |\n";
    md += "| mean radius [m] | " + num(p.mean_radius, 6) + " |\n\n";
  }
  md += md_skipped(res.skipped);

  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
