#pragma once
// A sweep's results table (study/sweep.cpp writes OUT/results.csv) read back
// as the runs' extracted properties, so that a report over properties alone
// (`demlab report TABLE.csv --kind seed`) covers every run the table holds:
// an atlas grown across working sessions keeps its results in its table,
// while its run files are those of the last session only.
//
// Each protocol block of the table ("<label>.ok", "<label>.E", ...) gives one
// run per row whose <label>.ok is 1; the other rows are counted, not read
// (their tests had no linear part, as run files that `extract` refuses). The
// run's test is its label when that is "compression" or "tension", else the
// sign of its strain at the peak. Micro parameters are the columns named as
// the law's parameters; the specimen seed is `specimen_seed`.
#include <cmath>
#include <string>
#include <vector>

#include "reports/extract.hpp"

namespace demlab {

struct ResultsTableOptions {
  int dim = 2;                         // the table does not say; its runs' dimension
  std::string law = "cimne_bonded";    // nor this: the contact law whose parameters the columns are
  // The particles' mean radius [m]; NaN: from the table's knc_r_rn group
  // (R = knc_r_rn R_n / K_nc, the sweep's reference radius), InputError when it has none.
  double radius = NAN;
};

struct ResultsTableRuns {
  std::vector<RunProperties> runs;
  std::vector<std::string> notes;  // per protocol: rows read, rows without a result
};

// InputError naming the file (and the line and column) for a missing file,
// no protocol block, a missing column, a cell that is not a number, an
// unknown law or a dimension other than 2 or 3.
ResultsTableRuns read_results_table(const std::string& path, const ResultsTableOptions& options = {});

// Whether `path` names a results table (it ends in ".csv") rather than a run file.
bool is_results_table(const std::string& path);

}  // namespace demlab
