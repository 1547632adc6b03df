#pragma once
// `demlab sweep`: a study's sampling plan turned into virtual tests. Each
// sample gets its own material file (the study's material with the sampled
// micro groups applied at the material's reference radius), and every
// protocol of the study runs on it as a separate `demlab run` process. Run
// files that already exist and are complete are not run again, so a killed
// sweep resumes where it stopped; so does one whose run files are gone, from
// the results table it wrote (resume_from: the complete runs of that table
// are kept, not run again). The extracted macro properties of all
// samples form one results table (CSV and HDF5), in sample order, whatever
// the number of jobs or MPI ranks that produced it: one row per sample and
// packing (a study's `seeds`), with the packing's statistics beside the
// macro properties of each protocol's run.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engine/laws/law_schema.hpp"
#include "study/study_file.hpp"

namespace demlab {

struct SweepOptions {
  std::string out_dir;       // default: <study name>_sweep beside the working directory
  int jobs = 1;              // local processes at once
  int rank = 0, ranks = 1;   // MPI: this rank takes samples k with k % ranks == rank
  int dim = 0;               // 0: from the study's set.dim, else 2
  std::string material;      // cli --material: instead of the study's material ("" keeps it)
  bool quiet = false;
  bool no_report = false;     // cli: skip the relations report
  std::string resume_from;    // "" or an earlier results.csv of this study: its complete runs are kept
  double stop_after_minutes = 0.0;  // > 0: no run starts after that many minutes; the rest are left for a rerun
  bool dry_run = false;       // count the runs to do (and check resume_from) and stop: nothing run or written
};

struct SampleRow {
  int sample = 0, packing = 0;
  std::vector<double> values;  // in the order of SweepTable::columns (sample, packing, specimen_seed, ...)
};

struct SweepTable {
  std::vector<std::string> columns;
  std::vector<SampleRow> rows;  // sorted by sample, then packing
};

struct SweepPaths {
  std::string material(int sample) const;
  // Packing 0 keeps the name of a one-packing sweep (sNNNNN_label.h5), so
  // raising a study's `seeds` reuses the runs it has; packing j > 0 is
  // sNNNNN_pJ_label.h5.
  std::string run(int sample, const std::string& label, int packing = 0) const;
  std::string log(int sample, const std::string& label, int packing = 0) const;
  std::string out;
};

// The sweep's dimension: --dim, else the study's set.dim, else 2 (InputError
// for another set.dim). The samples' micro parameters go to the material's
// parameters of this dimension (params or params_3d).
int sweep_dim(const Study& study, const SweepOptions& options);

struct SweepShare {
  std::vector<SampleRow> rows;
  int runs_not_started = 0;  // left for a rerun by stop_after_minutes
};

// Plans, writes the material files and runs this rank's share; returns the
// rows of this rank's samples (extracted from their run files, or kept from
// the resume_from table). Each protocol's `complete` column says whether its
// run was there to extract: 0 for a run not started or stopped or failed.
SweepShare run_sweep_share(const Study& study, const SweepOptions& options, std::vector<std::string>& columns);

// Writes results.csv and results.h5 in the output folder; returns their paths.
std::vector<std::string> write_sweep_table(const SweepTable& table, const Study& study, const SweepOptions& options);

SweepPaths sweep_paths(const Study& study, const SweepOptions& options);

// The loading scale of a sample (the protocols' strength_scale): its tensile
// strength over the material's, R_n/R_n by the law's tensile_strength role,
// so that a sample with weaker or stronger bonds is loaded at its own
// quasi-static velocity and recorded up to its own peak; 1 for a law
// without that role.
double sample_strength_scale(const LawSchema& law, const LawParams& base, const LawParams& sample);

}  // namespace demlab
