// demlab sweep STUDY.lua [--out DIR] [--jobs N]: a stochastic study over the
// micro groups (monograph §4.7). Under `mpirun -n N` (when built with
// DEMLAB_MPI) each rank takes every N-th sample and rank 0 gathers the rows.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <thread>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/protocol_check.hpp"
#include "engine/core/error.hpp"
#include "study/study_file.hpp"
#include "reports/report.hpp"
#include "study/sweep.hpp"

#ifdef DEMLAB_MPI
#include <mpi.h>
#endif

namespace demlab::cli {
namespace {

namespace po = boost::program_options;

// Every rank's rows to rank 0, in sample order there.
SweepTable gather(const std::vector<std::string>& columns, std::vector<SampleRow> mine, int ranks) {
  SweepTable table{columns, std::move(mine)};
#ifdef DEMLAB_MPI
  if (ranks > 1) {
    const int width = static_cast<int>(columns.size());
    std::vector<double> flat;
    for (const SampleRow& r : table.rows) flat.insert(flat.end(), r.values.begin(), r.values.end());
    int count = static_cast<int>(flat.size()), rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    std::vector<int> counts(ranks), offsets(ranks);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<double> all;
    if (rank == 0) {
      int total = 0;
      for (int r = 0; r < ranks; ++r) {
        offsets[r] = total;
        total += counts[r];
      }
      all.resize(total);
    }
    MPI_Gatherv(flat.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                MPI_COMM_WORLD);
    table.rows.clear();
    for (size_t k = 0; rank == 0 && k + width <= all.size(); k += width) {
      SampleRow row;
      row.sample = static_cast<int>(all[k]);
      row.packing = static_cast<int>(all[k + 1]);
      row.values.assign(all.begin() + k, all.begin() + k + width);
      table.rows.push_back(std::move(row));
    }
  }
#else
  (void)ranks;
#endif
  std::sort(table.rows.begin(), table.rows.end(),
            [](auto& a, auto& b) { return std::pair(a.sample, a.packing) < std::pair(b.sample, b.packing); });
  return table;
}

// The sum of every rank's `count`, on every rank.
int total_over_ranks(int count, int ranks) {
#ifdef DEMLAB_MPI
  if (ranks > 1) {
    int total = 0;
    MPI_Allreduce(&count, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    return total;
  }
#endif
  (void)ranks;
  return count;
}

// One report of `kind` over every run of the sweep, in <out>/report_<kind>.
void report_over_all_runs(const Study& study, const SweepPaths& paths, const SweepTable& table, const std::string& kind) {
  std::vector<std::string> runs;
  for (const SampleRow& r : table.rows)
    for (const StudyProtocol& p : study.protocols) runs.push_back(paths.run(r.sample, p.label, r.packing));
  ReportRequest req;
  req.out_dir = (std::filesystem::path(paths.out) / ("report_" + kind)).string();
  req.sets.push_back(load_run_set(study.name, runs));
  const ReportResult res = write_report(kind, std::move(req));
  std::cerr << "sweep '" << study.name << "': " << kind << " report on " << res.runs_used << " runs (" << res.skipped.size()
            << " left out)\n";
  std::cout << res.index << "\n";
}

// The study's report: the relations (micro–macro relations fitted over the
// samples) on every protocol's run files, one report per protocol in
// <out>/report_<label>, and with report = "seed" the seed comparison over
// every run in <out>/report_seed; or one envelope report over every run in
// <out>/report_envelope.
void study_report(const Study& study, const SweepOptions& o, const SweepTable& table) {
  const SweepPaths paths = sweep_paths(study, o);
  if (o.no_report) return;
  if (study.report == StudyReport::envelope) {
    report_over_all_runs(study, paths, table, "envelope");
    return;
  }
  for (const StudyProtocol& p : study.protocols) {
    std::vector<std::string> runs;
    for (const SampleRow& r : table.rows) runs.push_back(paths.run(r.sample, p.label, r.packing));
    ReportRequest req;
    req.out_dir = (std::filesystem::path(paths.out) / ("report_" + p.label)).string();
    req.sets.push_back(load_run_set(p.label, runs));
    const ReportResult res = write_report("relations", std::move(req));
    std::cerr << "sweep '" << study.name << "': relations report for '" << p.label << "' on " << res.runs_used
              << " runs (" << res.skipped.size() << " left out)\n";
    std::cout << res.index << "\n";
  }
  if (study.report == StudyReport::seed) report_over_all_runs(study, paths, table, "seed");
}

// Before any run: every protocol knows the names the study sets, and runs in
// the sweep's dimension — a 3D protocol in a 2D sweep reads the material's 3D
// parameters, which the samples do not vary: every run would be the same
// material under the plan's varied columns.
void check_protocols(const Study& study, const SweepOptions& o) {
  const int dim = sweep_dim(study, o);
  if (study.report == StudyReport::seed && dim != 2)
    input_error("study file '", study.file, "': report = 'seed' compares a 2D atlas with the monograph's discs, but the "
                "sweep is ", dim, "D; use report = 'relations' (give the 3D runs beside the 2D ones to "
                "`demlab report --kind seed` for figures 38-41)");
  for (const StudyProtocol& p : study.protocols) {
    std::map<std::string, std::string> sets = study.set;
    for (const auto& [key, value] : p.set) sets[key] = value;  // the protocol's own win, as in the runs
    check_set_names(p.path, sets);
    const double runs_in = declared_number(p.path, sets, "dim");
    if ((runs_in == 2 || runs_in == 3) && runs_in != dim)
      input_error("study file '", study.file, "': protocol '", p.label, "' (", p.path, ") runs in ", runs_in,
                  "D but the sweep is ", dim, "D, so the samples' micro parameters would go to the material's ", dim,
                  "D set, which it does not read; set dim = ", runs_in, " in the study's set or pass --dim ", runs_in);
  }
}

int sweep(int argc, char** argv, int rank, int ranks) {
  std::string study_path;
  SweepOptions o;
  CommandLine cl("sweep",
                 "demlab sweep STUDY.lua [options]\n\n"
                 "Runs every protocol of a study on each sample of its plan (random, stratified or Latin hypercube\n"
                 "over the micro groups; without vary, the material itself on one seed per sample), keeps each\n"
                 "sample's run files, and gathers one results table\n"
                 "(results.csv, results.h5). A killed sweep resumes: complete run files are not run again, nor the\n"
                 "complete runs of an earlier table given to --resume-from (when the run files are gone).\n"
                 "Under mpirun (when built with MPI) ranks share the samples and rank 0 writes the table.");
  cl.add()("out,o", po::value(&o.out_dir), "output folder (default: <study name>_sweep)")(
      "material", po::value(&o.material), "material file to study instead of the study file's own (or the embedded default)");
  // Under mpirun the ranks are the parallelism: one run at a time each, unless told.
  o.jobs = ranks > 1 ? 1 : CommandLine::local_cores();
  std::map<std::string, std::string> sets;
  cl.sets(&sets, "protocol parameter name=value for every run, over the study's set (a protocol's own set still wins; "
                 "repeatable; a changed value needs another --out, as complete runs are kept)");
  cl.jobs(&o.jobs, "virtual tests run at once on this machine, per rank (default: the local cores; 1 under mpirun)");
  cl.add()("dim", po::value(&o.dim)->default_value(0), "2 or 3 (default: the study's set.dim, else 2)")(
      "quiet,q", po::bool_switch(&o.quiet), "no progress lines")(
      "no-report", po::bool_switch(&o.no_report), "write the results table only, no report (relations, or the study's report)")(
      "resume-from", po::value(&o.resume_from),
      "an earlier results.csv of this study: its complete runs are kept in the table, not run again")(
      "stop-after", po::value(&o.stop_after_minutes)->default_value(0.0),
      "minutes after which no run starts (0: no limit); the table then marks the runs not started "
      "complete = 0, no report is drawn, and the exit status is 3")(
      "dry-run", po::bool_switch(&o.dry_run),
      "check the study (and a --resume-from table), say how many runs are to do, and stop: nothing is run or written");
  cl.positional("study", &study_path);
  // --help on rank 0 only: every rank parses, one prints
  if (rank != 0) std::cout.setstate(std::ios::failbit);
  const bool go = cl.parse(argc, argv);
  std::cout.clear();
  if (!go) return kExitOk;
  if (study_path.empty()) input_error("no study file given (usage: demlab sweep STUDY.lua [--out DIR] [--jobs N])");
  check_writable_dir(o.out_dir, "--out");
  o.rank = rank;
  o.ranks = ranks;
  o.quiet = o.quiet || rank != 0;
  Study study = read_study_file(study_path);
  for (const auto& [key, value] : sets) study.set[key] = value;
  check_protocols(study, o);
  std::vector<std::string> columns;
  if (!(o.stop_after_minutes >= 0)) input_error("--stop-after = ", o.stop_after_minutes, ", expected minutes >= 0");
  SweepShare share = run_sweep_share(study, o, columns);
  if (o.dry_run) return kExitOk;  // its line said what there is to do
  const int not_started = total_over_ranks(share.runs_not_started, ranks);
  SweepTable table = gather(columns, std::move(share.rows), ranks);
  if (rank != 0) return not_started ? kExitIncomplete : kExitOk;
  const auto files = write_sweep_table(table, study, o);
  int ok = 0;
  const auto ok_col = std::find(columns.begin(), columns.end(), study.protocols.front().label + ".ok") - columns.begin();
  for (const SampleRow& r : table.rows) ok += r.values[ok_col] == 1.0;
  std::cerr << "sweep '" << study.name << "': " << table.rows.size() / study.seeds << " samples";
  if (study.seeds > 1) std::cerr << " on " << study.seeds << " packings each";
  std::cerr << ", " << ok << " runs with a result for '" << study.protocols.front().label << "' of " << table.rows.size()
            << "\n";
  for (const auto& f : files) std::cout << f << "\n";
  if (not_started) {
    std::cerr << "sweep '" << study.name << "': stopped after " << o.stop_after_minutes << " min with " << not_started
              << " runs not started: no report; rerun the same command (with --resume-from " << files.front()
              << " where the run files are gone) to continue\n";
    return kExitIncomplete;
  }
  study_report(study, o, table);
  return kExitOk;
}

}  // namespace

int cmd_sweep(int argc, char** argv) {
#ifdef DEMLAB_MPI
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int code = kExitOk;
  try {
    code = sweep(argc, argv, rank, ranks);
  } catch (const std::exception& e) {
    // Alone (no mpirun): finish MPI cleanly and let main report it, without
    // Open MPI's MPI_ABORT banner. With other ranks, they must be stopped.
    if (ranks == 1) {
      MPI_Finalize();
      throw;
    }
    MPI_Abort(MPI_COMM_WORLD, report_failure("sweep (rank " + std::to_string(rank) + ")", e));
  }
  MPI_Finalize();
  return code;
#else
  return sweep(argc, argv, 0, 1);
#endif
}

}  // namespace demlab::cli
