#pragma once
// A run file as CSV, for tools that read tables (a spreadsheet, pandas,
// gnuplot): `demlab export RUN.h5 --csv DIR` (cli/cmd_export.cpp).
//   series.csv  one column per series, in series_order; the header cell is
//               "name [unit]" ("name" alone when no unit is declared); a
//               sample not taken (NaN) is the cell NaN
//   meta.csv    key,value,unit: every root attribute by its full name
//               (param.knc, meta.dt, dim, law, ...), numbers and texts, in
//               name order; unit is empty for texts and undeclared units
// Numbers are written with 17 significant digits, so they read back to the
// same double. Cells holding a comma, a quote or a line break are quoted
// (RFC 4180), as the protocol and material sources are.
#include <string>

#include "engine/io/run_file.hpp"

namespace demlab {

// Throws InputError naming the file when it cannot be written.
void write_series_csv(const RunRecord& run, const std::string& path);
void write_meta_csv(const RunRecord& run, const std::string& path);

// One CSV cell: quoted when it holds a comma, a quote, CR or LF.
std::string csv_cell(const std::string& text);

}  // namespace demlab
