// The `relations` report: a set of runs that varies micro parameters (a
// sweep, a study, a folder of run files), every run's macro properties, the
// micro–macro relations fitted over them and the monograph's analytic
// relations held against them, flagged beyond their stated validity. A set of
// one material has nothing to fit: it is the `material` report's.
#include <algorithm>
#include <filesystem>

#include "engine/core/error.hpp"
#include "reports/material.hpp"
#include "reports/report_parts.hpp"

namespace demlab::report {

std::string relation_file_name(const std::string& id) {
  std::string s = id;
  std::replace(s.begin(), s.end(), '.', '_');
  return "rel_" + s;
}

ReportResult write_relations_report(const ReportRequest& req) {
  const RunSet& set = req.sets.at(0);
  ReportResult res;
  res.skipped = set.skipped;
  std::vector<const RunRecord*> used;
  const std::vector<RunProperties> props = extract_usable(set, req.options.extract, res.skipped, &used);
  res.runs_used = props.size();
  const RelationStudy study = study_relations(props);
  // A set of one material has no micro-macro relation to fit (the default kind gives it the material report).
  bool varies = false;
  for (const RunRecord* r : used) varies = varies || !material_difference(*used.front(), *r).empty();
  const int w = req.options.width, h = req.options.height;

  std::vector<Figure> figures;
  std::vector<const RunRecord*> comp, tens;
  for (std::size_t i = 0; i < props.size(); ++i) (props[i].test == TestKind::compression ? comp : tens).push_back(used[i]);
  if (!comp.empty()) figures.push_back(curves_figure("curves_compression", "Stress–strain, compression runs", comp, {}, w, h));
  if (!tens.empty()) figures.push_back(curves_figure("curves_tension", "Stress–strain, tension runs", tens, {}, w, h));
  for (const Relation& r : study.relations)
    if (r.drawn()) figures.push_back(relation_figure(relation_file_name(r.id), r, w, h));
  if (auto parity = parity_figure("analytic_parity", study.analytic, w, h)) figures.push_back(*parity);
  res.figures = draw_all(figures, req.out_dir, req.options.gnuplot);

  nlohmann::json j;
  j["kind"] = "relations";
  j["label"] = set.label;
  j["varies_micro_parameters"] = varies;
  j["sign_convention"] = "tension positive; sigma_c and sigma_t are magnitudes";
  j["conventions"] = {{"E_nu", "true constants: plane-strain converted in 2D, measured directly in 3D"},
                      {"K_n", "knc for compression runs, knt for tension runs"},
                      {"groups", study.dim == 2 ? "E/K_n, sigma R/R_n" : "E R/K_n, sigma R^2/R_n (3D: one more factor R)"}};
  nlohmann::json runs = nlohmann::json::array();
  for (const RunProperties& p : props) runs.push_back(run_json(p));
  j["runs"] = runs;
  j["skipped"] = skipped_json(res.skipped);
  const nlohmann::json sj = study_json(study);
  for (auto it = sj.begin(); it != sj.end(); ++it) j[it.key()] = it.value();
  nlohmann::json figs = nlohmann::json::array();
  for (const Figure& f : figures) figs.push_back(f.name + ".png");
  j["figures"] = figs;

  std::string md;
  md += "# Relations report" + (set.label.empty() ? std::string() : ": " + set.label) + "\n\n";
  md += cat("- ", props.size(), " run(s) used (", study.compression_runs, " compression, ", study.tension_runs, " tension, ",
            study.pairs, " compression/tension pair(s) with the same micro parameters), ", res.skipped.size(),
            " input(s) skipped\n- dimension: ", study.dim, "D; E and ν are ",
            study.dim == 2 ? "plane-strain converted (ν = ν'/(1+ν'), E = E'(1−ν²))" : "measured directly",
            "\n- K_n is K_nc for compression runs and K_nt for tension runs; groups ",
            study.dim == 2 ? "E/K_n and σ R/R_n" : "E R/K_n and σ R²/R_n (3D: one more factor of the mean radius R)",
            "\n- each relation is fitted over all runs of its test as given: a relation is only meaningful when the "
            "other groups are held fixed across the set\n- a relation with fewer than ", kMinFitPoints,
            " points is neither fitted nor drawn\n- sign convention: tension positive; strengths are magnitudes\n\n");
  if (!varies)
    md += "**No micro parameter varies over this set** (one law, one set of micro parameters at the reference radius): "
          "there is no micro–macro relation to fit. `demlab report --kind material` summarises such a set as one "
          "material.\n\n";
  md += md_skipped(res.skipped);
  md += "## Runs\n\n" + md_runs_table(props) + "\n";
  md += "## Fitted relations\n\n" + md_fits_table(study.relations) + "\n";
  md += "Residuals of every fit are in summary.json (`fits.<relation>.residuals`, in the order of `fits.<relation>.sources`).\n\n";
  md += "## Analytic relations of the monograph (§4.6.4, §4.10)\n\n";
  md += "Simulated side first; error = |analytic − simulated| / |simulated|. Relations marked (ν → 0) are the limit forms "
        "the monograph derives for a vanishing Poisson ratio; eq. 104 leaves the scalar a_o open, so it is fitted here.\n\n";
  md += md_analytic_table(study.analytic) + "\n";
  if (!study.influence.empty()) {
    md += cat("## Which group drives which output\n\nSpearman's rank correlation ρ over the ", study.pairs,
              " compression/tension pairs of each output (columns) with each micro group that varies over the set (rows): "
              "±1 a monotone rise or fall, near 0 no trend. With several groups varied at once (a Latin hypercube) the "
              "largest |ρ| in a column names the group that drives that output; the law's optional parameters (its "
              "strength extensions, the interaction range) are "
              "also drawn against every output below.\n\n");
    md += md_influence_table(study.influence) + "\n";
  }
  md += md_notes(study.notes);
  md += md_figures(figures);

  finish_report(res, req.out_dir, j, md);
  return res;
}

}  // namespace demlab::report
