#pragma once
// The pieces report plugins are made of, shared so that every report draws
// the same figure of the same thing the same way and writes numbers under
// the same keys: the figures of one run and of a relation, the JSON of a run
// and of a fit, Markdown tables, and the all-or-nothing file writes.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"
#include "reports/extract.hpp"
#include "reports/fit.hpp"
#include "reports/gnuplot.hpp"
#include "reports/relations.hpp"
#include "reports/report.hpp"

namespace demlab::report {

// Numbers for tables: 4 significant digits, "–" for NaN; stresses with a unit.
std::string num(double v, int digits = 4);
std::string stress(double pa);

// JSON number or null (JSON has no NaN).
nlohmann::json jnum(double v);
nlohmann::json run_json(const RunProperties& p);
nlohmann::json fit_json(const Fit& f);
nlohmann::json study_json(const RelationStudy& s);
nlohmann::json skipped_json(const std::vector<SkippedRun>& skipped);

// Figures of one run (NAME_PREFIX + "stress_strain", ...). A figure whose
// series are absent from the run is not returned.
std::vector<Figure> run_figures(const RunRecord& run, const RunProperties& p, const std::string& prefix, int w, int h);
// All runs' loading curves on one figure, folded onto the loading direction.
Figure curves_figure(const std::string& name, const std::string& title, const std::vector<const RunRecord*>& runs,
                     const std::vector<std::string>& styles, int w, int h);
// A relation's data, its fit sampled along x, and the analytic overlays.
Figure relation_figure(const std::string& name, const Relation& rel, int w, int h);
// Analytic against simulated for every evaluated equation, with y = x.
std::optional<Figure> parity_figure(const std::string& name, const std::vector<AnalyticCheck>& checks, int w, int h);
// The fitted curve at n points over [lo, hi].
PlotSeries fit_series(const Fit& f, double lo, double hi, const std::string& title, const std::string& style);

// File stem of a relation's figure: "rel_" + id with '.' → '_'.
std::string relation_file_name(const std::string& id);

// A text attribute of a run file ("material", "protocol", ...), "–" when absent or empty.
std::string attr_or_dash(const RunRecord& run, const char* key);
// Why the protocol's loading stopped (text.stop: "softened", "strain_limit", ...), "–" when not recorded.
std::string stop_reason(const RunRecord& run);
// v × s, element by element (a series in the unit of a figure's axis).
std::vector<double> scaled(const std::vector<double>& v, double s);
// The one run of a set that a protocol's own report takes (kind "cutting",
// test "cutting", ...): InputError when the set holds more or none usable, or
// when the run's test is another or a series in `required` is missing. The
// set's skipped runs are copied into res.
const RunRecord& single_run_of_test(const RunSet& set, ReportResult& res, const std::string& test,
                                    const std::string& protocols, const std::vector<const char*>& required);
// Markdown.
std::string md_runs_table(const std::vector<RunProperties>& runs);
std::string md_fits_table(const std::vector<Relation>& relations);
std::string md_analytic_table(const std::vector<AnalyticCheck>& checks);
// Spearman ρ of each output (columns) against each varied group (rows).
std::string md_influence_table(const std::vector<GroupInfluence>& influence);
std::string md_skipped(const std::vector<SkippedRun>& skipped);
std::string md_figure(const std::string& png, const std::string& caption);
// "## Notes" with one item per note ("" without notes); "## Figures" with every figure under its title.
std::string md_notes(const std::vector<std::string>& notes);
std::string md_figures(const std::vector<Figure>& figures);

// Draws the figures into dir, returns the PNG paths.
std::vector<std::string> draw_all(const std::vector<Figure>& figures, const std::string& dir, const std::string& gnuplot);
// Writes through "<path>.tmp" and a rename.
void write_atomic(const std::string& path, const std::string& text);
// The last step of every plugin: summary.json, then index.md (the file a
// reader opens first, so it appears only once the report is whole), their
// paths set in res.
void finish_report(ReportResult& res, const std::string& out_dir, const nlohmann::json& summary,
                   const std::string& index_md);
// Extracts every run of a set; a run that fails extraction is skipped with the reason.
std::vector<RunProperties> extract_set(const RunSet& set, const ExtractOptions& opt, std::vector<SkippedRun>& skipped,
                                       std::vector<const RunRecord*>* used = nullptr);

// extract_set, then InputError listing every skipped input with its reason when none is usable.
std::vector<RunProperties> extract_usable(const RunSet& set, const ExtractOptions& opt, std::vector<SkippedRun>& skipped,
                                          std::vector<const RunRecord*>* used = nullptr);
// That InputError: none of the set's inputs is usable, each skipped one with its reason.
[[noreturn]] void no_usable_run(const RunSet& set, const std::vector<SkippedRun>& skipped);

// The plugins (rows of the table in reports/registry.cpp).
ReportResult write_run_report(const ReportRequest& request);
ReportResult write_relations_report(const ReportRequest& request);
ReportResult write_material_report(const ReportRequest& request);
ReportResult write_compare_report(const ReportRequest& request);
ReportResult write_cutting_report(const ReportRequest& request);
ReportResult write_brazilian_report(const ReportRequest& request);
ReportResult write_envelope_report(const ReportRequest& request);
ReportResult write_seed_report(const ReportRequest& request);

}  // namespace demlab::report
