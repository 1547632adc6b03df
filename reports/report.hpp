#pragma once
// Report plugins: each kind of report (one run, a set of runs, two sets
// compared) is a row in an explicit table (reports/registry.cpp), found by
// name like the contact laws, and writes one folder:
//   index.md      read first: tables of extracted properties and fitted
//                 coefficients, the figures inline, what was skipped and why
//   summary.json  the same numbers under stable keys (E_prime, nu_prime, E,
//                 nu, sigma_c, sigma_t, fits.<id>.coefficients.<name>, ...)
//   NAME.png      gnuplot figures, with NAME.gp and NAME.dat beside them
// A report is built from RunRecords in memory, so a protocol, a sweep or a
// test can report without a file; load_run_set() is the file side and turns
// each unreadable or incomplete file into a SkippedRun instead of stopping.
// index.md and summary.json are removed first and written last (each by
// rename), so a folder whose report failed half-way never looks complete.
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"
#include "reports/extract.hpp"

namespace demlab {

struct SkippedRun {
  std::string path;
  std::string reason;
};

struct RunSet {
  std::string label;                // "A", "B", or a name given by the user
  std::vector<RunRecord> runs;      // the readable runs, in the order given
  std::vector<SkippedRun> skipped;  // inputs left out, with the reason
  // Runs read from sweeps' results tables (reports/results_table.hpp): their
  // properties only, no series; the kinds that need no series take them (seed).
  std::vector<RunProperties> tabled;
  std::vector<std::string> tabled_notes;  // per table and protocol: rows read, rows without a result
};

// Reads each path with read_run_file; a file that cannot be read or is not a
// complete run becomes a SkippedRun (never an exception).
RunSet load_run_set(const std::string& label, const std::vector<std::string>& paths);

struct ReportOptions {
  int width = 900, height = 600;  // PNG size [px]
  ExtractOptions extract;
  std::string gnuplot;            // path; found on PATH when empty
};

struct ReportRequest {
  std::string out_dir;
  std::vector<RunSet> sets;
  ReportOptions options;
};

struct ReportResult {
  std::string index;                // path of index.md
  std::string summary;              // path of summary.json
  std::vector<std::string> figures; // PNG paths
  std::vector<SkippedRun> skipped;  // inputs and runs left out (read or extraction failures)
  std::size_t runs_used = 0;
};

struct ReportInfo {
  const char* name;
  const char* help;
  int sets;  // number of run sets it takes
  ReportResult (*write)(const ReportRequest&);
};

// The rows of the table: run, material, relations, compare, cutting, brazilian, envelope.
const std::vector<ReportInfo>& report_kinds();
// Throws InputError listing the known kinds when the name is unknown.
const ReportInfo& find_report(const std::string& name);

// The kind for one set given without --kind: "run" for one input ("cutting"
// or "brazilian" for a run of those protocols), "material" when the readable runs are
// one material (reports/material.hpp: dimension, law and micro parameters at
// the reference radius agree; seeds may differ) — "envelope" when such runs
// include a confined compression (meta.confinement > 0) — "relations" otherwise.
std::string default_report_kind(const RunSet& set);

// Finds the kind, checks the number of sets, finds gnuplot (ToolError when
// absent, before anything is written), prepares the folder and runs the
// plugin.
ReportResult write_report(const std::string& kind, ReportRequest request);

}  // namespace demlab
