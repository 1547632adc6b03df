#include "study/sweep.hpp"
#include "engine/laws/registry.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "engine/core/error.hpp"
#include "study/csv_cells.hpp"
#include "study/format.hpp"
#include "engine/io/run_file.hpp"
#include "materials/material_file.hpp"
#include "materials/material_write.hpp"
#include "reports/extract.hpp"
#include "study/jobs.hpp"
#include "study/micro_groups.hpp"
#include "study/sampling.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* const kMacro[] = {"ok", "E_prime", "nu_prime", "E", "nu", "peak", "strain_at_peak", "elastic_limit_stress"};
// The packing each run was prepared on (lua/demlab/compaction.lua, bonding.lua).
const char* const kPacking[] = {"porosity", "coordination", "bond_coordination"};
// Then whether the run file was complete: what --resume-from keeps.
constexpr const char* kComplete = "complete";
constexpr size_t kRunColumns = std::size(kMacro) + std::size(kPacking) + 1;

std::string sample_tag(int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "s%05d", k);
  return buf;
}

std::string run_tag(int k, int packing) { return sample_tag(k) + (packing > 0 ? "_p" + std::to_string(packing) : ""); }

bool run_is_complete(const std::string& path) {
  if (!fs::exists(path)) return false;
  try {
    return read_run_file(path).complete();
  } catch (const std::exception&) {
    return false;  // unreadable (killed mid-write is impossible: writes are atomic) — run again
  }
}

// Round-trip exact by default (the results table); fewer digits for progress lines.
std::string fmt(double v, int digits = 17) { return format_g(v, digits); }

// A run's columns: kMacro (ok = 0 and NaN without a result), then kPacking.
// A run whose curve has no linear part keeps ok = 0 but its peak, strain at
// the peak and elastic limit: its strength is measured all the same.
// `tag` names the run in the message when it has no result ("": quiet).
std::vector<double> run_result(const std::string& path, const std::string& tag) {
  std::vector<double> m(kRunColumns, kNaN);
  m[0] = 0.0;
  m[kRunColumns - 1] = 0.0;
  auto strengths = [&m](const RunProperties& props) {
    m[5] = props.peak_stress, m[6] = props.strain_at_peak;
    m[7] = props.has_elastic_limit ? props.elastic_limit_stress : kNaN;
  };
  try {
    const RunRecord rec = read_run_file(path);
    m[kRunColumns - 1] = rec.complete() ? 1.0 : 0.0;
    for (size_t i = 0; i < std::size(kPacking); ++i) m[std::size(kMacro) + i] = rec.meta_or_nan(kPacking[i]);
    const std::string* test = rec.find_text("test");
    if (test && *test == "brazilian") {
      // no axial strain to extract from: the peak column holds its strength, σt,BTS
      m[0] = 1.0;
      m[5] = rec.meta_or_nan("sigma_t_bts");
      return m;
    }
    try {
      const RunProperties props = extract(rec);
      m[0] = 1.0, m[1] = props.E_prime, m[2] = props.nu_prime, m[3] = props.E, m[4] = props.nu;
      strengths(props);
    } catch (const std::exception& e) {
      ExtractOptions peak_only;
      peak_only.strength_only = true;
      std::string kept = " (its peak is kept)";
      try {
        strengths(extract(rec, peak_only));
      } catch (const std::exception&) {  // no peak either: the row stays NaN
        kept.clear();
      }
      if (!tag.empty()) std::cerr << "  " << tag << ": no result: " << e.what() << kept << "\n";
    }
  } catch (const std::exception& e) {
    if (!tag.empty()) std::cerr << "  " << tag << ": no result: " << e.what() << "\n";
  }
  return m;
}

bool same_value(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// The runs an earlier results table of this study holds complete, by (sample,
// packing, protocol label): their columns, as that table has them. The table
// must have this sweep's columns, and each row the plan's sample, packing,
// specimen seed, groups and micro parameters (`prefix`), exactly: 17 digits
// round-trip, so a row of another study, seed or material is refused.
using EarlierRuns = std::map<std::tuple<int, int, std::string>, std::vector<double>>;
EarlierRuns read_earlier_runs(const std::string& path, const std::vector<std::string>& columns, const Study& study,
                              const std::function<std::vector<double>(int, int)>& prefix) {
  std::ifstream in(path);
  if (!in) input_error("--resume-from '", path, "': cannot read it");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split_csv_line(line);
  for (size_t c = 0; c < std::max(header.size(), columns.size()); ++c)
    if (c >= header.size() || c >= columns.size() || header[c] != columns[c])
      input_error("--resume-from '", path, "': column ", c + 1, " is '", c < header.size() ? header[c] : "",
                  "', this sweep's table has '", c < columns.size() ? columns[c] : "",
                  "' there: not a results.csv of this study (or of an older demlab, without the runs' complete column)");
  EarlierRuns runs;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    if (cells.size() != columns.size())
      input_error("--resume-from '", path, "' line ", number, ": ", cells.size(), " values, expected ", columns.size());
    std::vector<double> v(cells.size());
    for (size_t c = 0; c < cells.size(); ++c)
      v[c] = csv_number(cells[c], cat("--resume-from '", path, "' line ", number, ", column '", columns[c], "'"));
    const int k = static_cast<int>(v[0]), j = static_cast<int>(v[1]);
    if (v[0] != k || v[1] != j || k < 0 || k >= study.samples || j < 0 || j >= study.seeds)
      input_error("--resume-from '", path, "' line ", number, ": sample ", cells[0], ", packing ", cells[1],
                  ", expected a sample below ", study.samples, " and a packing below ", study.seeds);
    const std::vector<double> plan = prefix(k, j);
    for (size_t c = 0; c < plan.size(); ++c)
      if (!same_value(v[c], plan[c]))
        input_error("--resume-from '", path, "' line ", number, ", column '", columns[c], "': ", cells[c],
                    ", but this study's plan has ", fmt(plan[c]), " (another study, seed or material?)");
    for (size_t p = 0; p < study.protocols.size(); ++p) {
      const size_t first = plan.size() + p * kRunColumns;
      if (v[first + kRunColumns - 1] != 1.0) continue;
      runs[{k, j, study.protocols[p].label}] = std::vector<double>(v.begin() + first, v.begin() + first + kRunColumns);
    }
  }
  return runs;
}

}  // namespace

int sweep_dim(const Study& study, const SweepOptions& o) {
  if (o.dim == 2 || o.dim == 3) return o.dim;
  auto it = study.set.find("dim");
  if (it == study.set.end()) return 2;
  if (it->second == "2") return 2;
  if (it->second == "3") return 3;
  input_error("study file '", study.file, "': set.dim = ", it->second, ", expected 2 or 3");
}

std::string SweepPaths::material(int k) const { return (fs::path(out) / "materials" / (sample_tag(k) + ".json")).string(); }
std::string SweepPaths::run(int k, const std::string& label, int packing) const {
  return (fs::path(out) / "runs" / (run_tag(k, packing) + "_" + label + ".h5")).string();
}
std::string SweepPaths::log(int k, const std::string& label, int packing) const {
  return (fs::path(out) / "logs" / (run_tag(k, packing) + "_" + label + ".log")).string();
}

double sample_strength_scale(const LawSchema& law, const LawParams& base, const LawParams& sample) {
  const ParamSpec* rn = law.with_role(ParamRole::tensile_strength);
  if (!rn || !base.count(rn->name) || !sample.count(rn->name) || !(base.at(rn->name) > 0)) return 1.0;
  return sample.at(rn->name) / base.at(rn->name);
}

SweepPaths sweep_paths(const Study& study, const SweepOptions& o) {
  SweepPaths p;
  p.out = o.out_dir.empty() ? study.name + "_sweep" : o.out_dir;
  return p;
}

SweepShare run_sweep_share(const Study& study, const SweepOptions& o, std::vector<std::string>& columns) {
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks) input_error("sweep: rank ", o.rank, " of ", o.ranks);
  const int dim = sweep_dim(study, o);
  const std::string& material = o.material.empty() ? study.material : o.material;
  const MaterialFile base = material.empty() ? default_material() : read_material_file(material);
  const LawSchema& law = law_schema(base.law);
  const LawParams& base_params = dim == 3 && !base.params_3d.empty() ? base.params_3d : base.params;
  // Nothing varied: every sample is the material itself (on its own seed), with an empty plan row.
  const auto plan = study.factors.empty() ? std::vector<std::vector<double>>(study.samples)
                                          : sample_plan(study.factors, study.samples, study.method, study.seed);
  const SweepPaths paths = sweep_paths(study, o);

  columns = {"sample", "packing", "specimen_seed"};
  for (const Factor& f : study.factors) columns.push_back(f.name);
  // The micro parameters of each sample, but for those varied raw: their factor column holds them.
  std::vector<std::string> param_columns;
  for (const ParamSpec& p : law.params) {
    bool varied = false;
    for (const Factor& f : study.factors) varied = varied || f.name == p.name;
    if (!varied) param_columns.push_back(p.name);
  }
  for (const std::string& p : param_columns) columns.push_back(p);
  for (const StudyProtocol& p : study.protocols) {
    for (const char* m : kMacro) columns.push_back(p.label + "." + m);
    for (const char* m : kPacking) columns.push_back(p.label + "." + m);
    columns.push_back(p.label + "." + kComplete);
  }

  // Every sample's micro parameters, and the start of each of its rows.
  std::vector<LawParams> params(study.samples);
  for (int k = 0; k < study.samples; ++k) {
    std::map<std::string, double> groups;
    for (size_t f = 0; f < study.factors.size(); ++f) groups[study.factors[f].name] = plan[k][f];
    params[k] = apply_micro_groups(law, base_params, base.reference_radius, groups);
  }
  auto row_prefix = [&](int k, int j) {
    std::vector<double> v = {static_cast<double>(k), static_cast<double>(j),
                             static_cast<double>(study.specimen_seed_of(k, j))};
    v.insert(v.end(), plan[k].begin(), plan[k].end());
    for (const std::string& p : param_columns) v.push_back(params[k].count(p) ? params[k].at(p) : kNaN);
    return v;
  };
  const EarlierRuns earlier = o.resume_from.empty() ? EarlierRuns{} : read_earlier_runs(o.resume_from, columns, study, row_prefix);
  // The runs taken from the earlier table (their run files are not here, or
  // not complete), and those the start limit left: by (sample, packing, label).
  std::set<std::tuple<int, int, std::string>> kept_runs, not_started;

  if (!o.dry_run)
    for (const char* sub : {"materials", "runs", "logs"}) fs::create_directories(fs::path(paths.out) / sub);
  if (o.rank == 0 && !o.dry_run) {
    std::ofstream plan_csv(fs::path(paths.out) / "plan.csv");
    plan_csv << "sample";
    for (const Factor& f : study.factors) plan_csv << "," << f.name;
    plan_csv << "\n";
    for (int k = 0; k < study.samples; ++k) {
      plan_csv << k;
      for (double v : plan[k]) plan_csv << "," << fmt(v);
      plan_csv << "\n";
    }
  }

  // This rank's samples, their materials and the runs still to do.
  std::vector<int> mine;
  std::vector<Job> jobs;
  struct RunOf {
    int sample, packing;
    std::string label;
  };
  std::vector<RunOf> job_of;
  const std::string exe = self_executable();
  int skipped = 0;
  for (int k = o.rank; k < study.samples; k += o.ranks) {
    mine.push_back(k);
    MaterialFile m = base;
    if (!study.factors.empty()) m.name = base.name + "_" + sample_tag(k);
    (dim == 3 && !base.params_3d.empty() ? m.params_3d : m.params) = params[k];
    m.notes = "sample " + std::to_string(k) + " of study '" + study.name + "' (" + study.file + ")";
    if (!o.dry_run) write_material_file(paths.material(k), m);
    const double scale = sample_strength_scale(law, base_params, params[k]);
    for (int j = 0; j < study.seeds; ++j)
      for (const StudyProtocol& p : study.protocols) {
        const std::string run = paths.run(k, p.label, j);
        const bool here = run_is_complete(run);
        if (!here && earlier.count({k, j, p.label})) {
          kept_runs.insert({k, j, p.label});
          continue;
        }
        if (here) {
          ++skipped;
          continue;
        }
        Job job;
        job.argv = {exe, "run", p.path, "--material", paths.material(k), "--seed",
                    std::to_string(study.specimen_seed_of(k, j)), "--out", run};
        std::map<std::string, std::string> set = study.set;
        if (scale != 1.0 && !set.count("strength_scale")) set["strength_scale"] = fmt(scale);
        // the samples differ in their material only: compact each packing once
        if (!set.count("packing_cache")) set["packing_cache"] = (fs::path(paths.out) / "packings").string();
        for (const auto& [key, value] : p.set) set[key] = value;  // the protocol's own win
        for (const auto& [key, value] : set) {
          job.argv.push_back("--set");
          job.argv.push_back(key + "=" + value);
        }
        job.log_path = paths.log(k, p.label, j);
        job.lock_path = run + ".lock";
        jobs.push_back(job);
        job_of.push_back({k, j, p.label});
      }
  }
  if (!o.quiet) {
    std::cerr << "sweep '" << study.name << "': rank " << o.rank << "/" << o.ranks << ", " << mine.size()
              << " samples, " << jobs.size() << " runs to do, " << skipped << " already complete, ";
    if (!o.resume_from.empty()) std::cerr << kept_runs.size() << " kept from " << o.resume_from << ", ";
    std::cerr << o.jobs << " at a time";
    if (o.stop_after_minutes > 0) std::cerr << ", none started after " << fmt(o.stop_after_minutes, 4) << " min";
    std::cerr << "\n";
  }
  SweepShare share;
  if (o.dry_run) {
    share.runs_not_started = static_cast<int>(jobs.size());
    return share;
  }
  int done = 0;
  const auto results = run_jobs(
      jobs, o.jobs,
      [&](const JobResult& r) {
        ++done;
        if (o.quiet) return;
        std::cerr << "  [" << done << "/" << jobs.size() << "] "
                  << run_tag(job_of[r.index].sample, job_of[r.index].packing) << " " << job_of[r.index].label;
        if (r.locked)
          std::cerr << " not started: process " << r.locker_pid << " is still writing it (" << jobs[r.index].lock_path
                    << ")\n";
        else
          std::cerr << (r.exit_code == 0 ? " done"
                                         : " FAILED (exit " + std::to_string(r.exit_code) + ", see " +
                                               jobs[r.index].log_path + ")")
                    << " in " << fmt(r.seconds, 3) << " s\n";
      },
      o.stop_after_minutes * 60.0);
  for (const JobResult& r : results)  // quiet about them below: the closing line counts them
    if (r.not_started) not_started.insert({job_of[r.index].sample, job_of[r.index].packing, job_of[r.index].label});
  share.runs_not_started = static_cast<int>(not_started.size());

  for (int k : mine)
    for (int j = 0; j < study.seeds; ++j) {
      SampleRow row;
      row.sample = k, row.packing = j;
      row.values = row_prefix(k, j);
      for (const StudyProtocol& p : study.protocols) {
        const bool quiet = o.quiet || not_started.count({k, j, p.label});
        const auto m = kept_runs.count({k, j, p.label})
                           ? earlier.at({k, j, p.label})
                           : run_result(paths.run(k, p.label, j), quiet ? "" : run_tag(k, j) + " " + p.label);
        row.values.insert(row.values.end(), m.begin(), m.end());
      }
      share.rows.push_back(std::move(row));
    }
  return share;
}

std::vector<std::string> write_sweep_table(const SweepTable& table, const Study& study, const SweepOptions& o) {
  const SweepPaths paths = sweep_paths(study, o);
  const std::string csv = (fs::path(paths.out) / "results.csv").string();
  const std::string h5 = (fs::path(paths.out) / "results.h5").string();
  {
    std::ofstream out(csv + ".tmp");
    for (size_t c = 0; c < table.columns.size(); ++c) out << (c ? "," : "") << table.columns[c];
    out << "\n";
    for (const SampleRow& r : table.rows) {
      for (size_t c = 0; c < r.values.size(); ++c) out << (c ? "," : "") << fmt(r.values[c]);
      out << "\n";
    }
    if (!out) input_error("sweep: cannot write '", csv, "'");
  }
  fs::rename(csv + ".tmp", csv);
  RunRecord rec;
  rec.text["status"] = "complete";
  rec.text["error"] = "";
  rec.text["protocol"] = "sweep";
  rec.set_text("study", study.name);
  rec.set_text("study_file", study.file);
  rec.set_text("method", to_string(study.method));
  rec.number["seed"] = static_cast<double>(study.seed);
  rec.set_meta("specimen_seed", static_cast<double>(study.specimen_seed));
  rec.set_meta("samples", study.samples);
  rec.set_meta("seeds", study.seeds);
  rec.number["dim"] = sweep_dim(study, o);
  for (size_t c = 0; c < table.columns.size(); ++c) {
    rec.series_order.push_back(table.columns[c]);
    auto& col = rec.series[table.columns[c]];
    for (const SampleRow& r : table.rows) col.push_back(r.values[c]);
  }
  write_run_file(h5, rec);
  return {csv, h5};
}

}  // namespace demlab
