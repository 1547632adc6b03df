// demlab report: run files in, a report folder out (reports/report.hpp).
//   demlab report RUN.h5 [RUN.h5 ...] [--kind NAME] --out DIR
// Without --kind the runs themselves choose (default_report_kind): one run,
// one material (compression and tension runs, several seeds; envelope when a
// compression among them was confined), or a set that varies micro parameters (relations).
// A folder given as an input stands for the *.h5 files in it (a sweep's
// output); a .csv input is a sweep's results table, whose runs the seed
// report reads without their run files (reports/results_table.hpp).
// Unreadable, incomplete or unextractable inputs are reported on stderr and
// in the report, and skipped; the report fails only when no usable run is
// left (or gnuplot is missing, or the folder cannot be written).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "engine/core/error.hpp"
#include "reports/gnuplot.hpp"
#include "reports/report.hpp"
#include "reports/results_table.hpp"

namespace demlab::cli {
namespace {

namespace fs = std::filesystem;

// Expands folders into their *.h5 files, sorted so reports are reproducible.
std::vector<std::string> expand(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (!fs::is_directory(in, ec)) {
      out.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(in, ec))
      if (e.is_regular_file() && e.path().extension() == ".h5") found.push_back(e.path().string());
    if (found.empty()) input_error("input folder '", in, "' holds no .h5 run files");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

ExtractOptions::Window window_of(const std::string& window) {
  if (window == "auto") return ExtractOptions::Window::automatic;
  if (window == "bonds") return ExtractOptions::Window::before_failure;
  if (window == "stress") return ExtractOptions::Window::stress;
  input_error("--window '", window, "': expected auto, bonds or stress");
}

void print_kinds(std::ostream& os) {
  section(os, "Report kinds");
  for (const ReportInfo& r : report_kinds())
    os << "  " << r.name << std::string(11 - std::string(r.name).size(), ' ') << r.help << "\n";
}

}  // namespace

int cmd_report(int argc, char** argv) {
  namespace po = boost::program_options;
  std::vector<std::string> inputs, against;
  std::string kind, out, label_a, label_b, window = "auto", table_law;
  std::vector<int> table_dims;
  double table_radius = NAN;
  ReportOptions options;
  CommandLine cl("report",
                 "demlab report RUN.h5 [RUN.h5 ...] [--kind NAME] --out DIR\n"
                 "demlab report RESULTS.csv [RUN.h5 ...] [--kind seed] [--dim 2|3] --out DIR\n\n"
                 "Extracts macro properties from run files and draws a report (a folder as input stands\n"
                 "for its *.h5 files). A sweep's results.csv stands for the runs it holds, for the seed\n"
                 "report: an atlas resumed across sessions keeps all its results there.");
  cl.add()("kind", po::value(&kind), "report kind (see below); default: run for one input (cutting or "
                                     "brazilian for such a run), material for several runs of one material (same law and micro "
                                     "parameters; seeds may differ), envelope when such runs include a confined compression, relations for a set "
                                     "that varies micro parameters, "
                                     "compare when --against is given")
      ("out,o", po::value(&out), "output folder (created; index.md, summary.json and the figures go there)")
      ("against", po::value(&against)->multitoken(), "the second set of run files, for --kind compare")
      ("label", po::value(&label_a), "name of the (first) set in the report")
      ("label-against", po::value(&label_b), "name of the second set")
      ("window", po::value(&window)->default_value("auto"),
       "linear part for E' and nu': auto (before the first significant bond failure, else 10-50 % of the peak), "
       "bonds, or stress")
      ("min-r2", po::value(&options.extract.min_r2)->default_value(0.9, "0.9"),
       "least R² of the stress-strain fit for a linear part to count as linear")
      ("dim", po::value(&table_dims), "the dimension of a results table's runs (2 or 3; default 2); repeated, one "
                                      "per table in the order given (a 2D and a 3D atlas: --dim 2 --dim 3)")
      ("law", po::value(&table_law), "the contact law a results table's parameter columns belong to (default "
                                     "cimne_bonded)")
      ("radius", po::value(&table_radius), "the mean particle radius of a results table's runs [m] (default: from its "
                                           "knc_r_rn column, the sweep's reference radius)")
      ("width", po::value(&options.width)->default_value(900), "figure width [px]")
      ("height", po::value(&options.height)->default_value(600), "figure height [px]");
  cl.positional("input", &inputs, -1);
  if (!cl.parse(argc, argv)) {
    print_kinds(std::cout);
    return kExitOk;
  }
  if (inputs.empty()) input_error("no run file given (see demlab report --help)");
  if (out.empty()) input_error("--out DIR is required: the folder the report is written to");
  check_writable_dir(out, "--out");
  if (options.width < 100 || options.height < 100)
    input_error("--width/--height ", options.width, "x", options.height, ": expected at least 100x100 px");
  options.extract.window = window_of(window);
  const std::vector<std::string> files_against = expand(against);
  std::vector<std::string> files, tables;
  for (const std::string& f : expand(inputs)) (is_results_table(f) ? tables : files).push_back(f);
  if (tables.empty() && (!table_dims.empty() || !table_law.empty() || std::isfinite(table_radius)))
    input_error("--dim, --law and --radius describe a results table's runs: give a sweep's results.csv");
  if (table_dims.size() > 1 && table_dims.size() != tables.size())
    input_error("--dim given ", table_dims.size(), " times for ", tables.size(), " results table(s): give it once for "
                "all, or once per table in their order");
  if (!tables.empty()) {
    if (kind.empty()) kind = "seed";
    if (kind != "seed")
      input_error("--kind ", kind, ": a results table ('", tables.front(), "') holds properties, not series; it "
                  "serves --kind seed, the other kinds need the run files");
  }
  if (!kind.empty()) {
    const ReportInfo& info = find_report(kind);  // an unknown kind fails before any file is read
    if (info.sets == 2 && against.empty()) input_error("--kind ", kind, " needs a second set: --against RUN.h5 ...");
    if (info.sets == 1 && !against.empty()) input_error("--against is for --kind compare, not '", kind, "'");
  }
  options.gnuplot = find_gnuplot();  // missing gnuplot fails before any file is read

  ReportRequest req;
  req.out_dir = out;
  req.options = options;
  req.sets.push_back(load_run_set(label_a, files));
  ResultsTableOptions table_options;
  if (!table_law.empty()) table_options.law = table_law;
  table_options.radius = table_radius;
  for (size_t k = 0; k < tables.size(); ++k) {
    if (!table_dims.empty()) table_options.dim = table_dims[table_dims.size() == 1 ? 0 : k];
    const std::string& t = tables[k];
    ResultsTableRuns tr = read_results_table(t, table_options);
    RunSet& set = req.sets.back();
    set.tabled.insert(set.tabled.end(), tr.runs.begin(), tr.runs.end());
    set.tabled_notes.insert(set.tabled_notes.end(), tr.notes.begin(), tr.notes.end());
  }
  // Without --kind the files say: compare with --against, else default_report_kind (reports/report.hpp).
  if (kind.empty()) kind = against.empty() ? default_report_kind(req.sets[0]) : "compare";
  const ReportInfo& info = find_report(kind);
  if (info.sets == 2) req.sets.push_back(load_run_set(label_b, files_against));
  const ReportResult res = write_report(kind, req);
  for (const SkippedRun& s : res.skipped) std::cerr << "demlab report: skipped " << s.path << ": " << s.reason << "\n";
  std::cout << "demlab report: " << kind << " report of " << res.runs_used << " run(s)"
            << (res.skipped.empty() ? "" : ", " + std::to_string(res.skipped.size()) + " input(s) skipped") << ", "
            << res.figures.size() << " figure(s): " << res.index << "\n";
  return kExitOk;
}

}  // namespace demlab::cli
