// The table of report kinds, one row per plugin, and the steps every report
// shares: reading the inputs, finding gnuplot, preparing the folder.
#include <filesystem>

#include "engine/core/error.hpp"
#include "reports/gnuplot.hpp"
#include "reports/material.hpp"
#include "reports/report.hpp"
#include "reports/report_parts.hpp"

namespace demlab {

const std::vector<ReportInfo>& report_kinds() {
  static const std::vector<ReportInfo> rows = {
      {"run", "one run: E', nu', E, nu, peak stress, elastic limit; stress-strain, lateral strain, bonds, energies", 1,
       &report::write_run_report},
      {"material", "the compression and tension runs of one material (seeds may differ): E', nu', E, nu, sigma_c, sigma_t, "
                   "sigma_c/sigma_t, elastic limits, mean +- sd; both curves on one figure", 1, &report::write_material_report},
      {"relations", "a set of runs that varies micro parameters: every run's properties, the micro-macro relations fitted, "
                    "the analytic relations checked", 1, &report::write_relations_report},
      {"compare", "two sets of runs side by side: properties (mean, spread, difference) and relations overlaid", 2,
       &report::write_compare_report},
      {"cutting", "one tool-cutting run (tests_lab/tool_cutting_2d.lua): cutting force, tool temperature, wear and heat against distance",
       1, &report::write_cutting_report},
      {"brazilian", "one Brazilian test (tests_lab/brazilian_*d.lua): force-displacement, sigma_t,BTS = 2F/(pi D t), "
       "the expansion across the loading line, bonds broken by mode",
       1, &report::write_brazilian_report},
      {"envelope", "the strength envelope of one material (tests_lab/studies/envelope_*d.lua): sigma_1 at the peak and the "
       "residual against sigma_3 of uniaxial, confined and tensile runs; Mohr-Coulomb (c, phi) and Hoek-Brown (sigma_ci, m_i) "
       "fitted, with R^2", 1, &report::write_envelope_report},
      {"seed", "a 2D relation atlas (a sweep's run files) against the monograph's micro-macro study: its figures 23-35, "
       "38-41 and 42-55 redrawn with the seed's lines, and the seed's stated numbers beside demlab's, flagged beyond 10 %",
       1, &report::write_seed_report},
  };
  return rows;
}

const ReportInfo& find_report(const std::string& name) {
  std::string known;
  for (const ReportInfo& r : report_kinds()) {
    if (name == r.name) return r;
    known += (known.empty() ? "" : ", ") + std::string(r.name);
  }
  input_error("unknown report kind '", name, "' (known: ", known, ")");
}

namespace {
// The protocols with a report of their own: a run of one is reported by its test's name.
bool has_own_report(const RunRecord& r) {
  auto test = r.text.find("test");
  return test != r.text.end() && (test->second == "cutting" || test->second == "brazilian");
}

// Runs of one material among which a compression was confined: the set
// exists to draw the material's strength against σ3.
bool is_envelope_set(const RunSet& set) {
  bool confined = false;
  for (const RunRecord& r : set.runs) {
    if (!material_difference(set.runs.front(), r).empty()) return false;
    confined = confined || r.meta_or_nan("confinement") > 0;
  }
  return confined;
}
}  // namespace

std::string default_report_kind(const RunSet& set) {
  if (set.runs.size() + set.skipped.size() == 1)
    return !set.runs.empty() && has_own_report(set.runs[0]) ? set.runs[0].text.at("test") : "run";
  if (set.runs.size() >= 2 && is_envelope_set(set)) return "envelope";
  for (const RunRecord& r : set.runs)
    if (has_own_report(r) || !material_difference(set.runs.front(), r).empty()) return "relations";
  return "material";
}

RunSet load_run_set(const std::string& label, const std::vector<std::string>& paths) {
  RunSet set;
  set.label = label;
  for (const std::string& path : paths) {
    try {
      RunRecord run = read_run_file(path);
      if (run.source.empty()) run.source = path;
      if (!run.complete()) {
        auto er = run.text.find("error");
        set.skipped.push_back({path, "incomplete run" + (er != run.text.end() && !er->second.empty() ? ": " + er->second : std::string())});
        continue;
      }
      set.runs.push_back(std::move(run));
    } catch (const std::exception& e) {
      set.skipped.push_back({path, e.what()});
    }
  }
  return set;
}

ReportResult write_report(const std::string& kind, ReportRequest request) {
  const ReportInfo& info = find_report(kind);
  if (static_cast<int>(request.sets.size()) != info.sets)
    input_error("report kind '", kind, "' takes ", info.sets, " set(s) of runs, got ", request.sets.size());
  if (request.out_dir.empty()) input_error("report: no output folder given (--out DIR)");
  if (request.options.gnuplot.empty()) request.options.gnuplot = find_gnuplot();
  std::error_code ec;
  std::filesystem::create_directories(request.out_dir, ec);
  if (ec) input_error("report: cannot create the output folder '", request.out_dir, "': ", ec.message());
  // A stale index.md/summary.json from an earlier report would make a failed one look complete.
  for (const char* f : {"index.md", "summary.json"}) std::filesystem::remove(std::filesystem::path(request.out_dir) / f);
  return info.write(request);
}

}  // namespace demlab
