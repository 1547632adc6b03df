// demlab export: a run file's content in another format.
//   demlab export RUN.h5 --csv DIR
// writes DIR/series.csv and DIR/meta.csv (engine/io/run_csv.hpp). A damaged
// run file, a missing --csv or a folder that cannot be written is exit 2,
// before anything is written.
#include <filesystem>
#include <iostream>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "engine/core/error.hpp"
#include "engine/io/run_csv.hpp"
#include "engine/io/run_file.hpp"

namespace demlab::cli {

int cmd_export(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string input, csv;
  CommandLine cl("export",
                 "demlab export RUN.h5 --csv DIR\n\n"
                 "Writes a run file's series and root attributes as CSV: DIR/series.csv (one column per series,\n"
                 "headed \"name [unit]\") and DIR/meta.csv (key, value, unit). docs/run-file.md describes both.");
  cl.add()("csv", po::value(&csv), "output folder (created) for series.csv and meta.csv");
  cl.positional("input", &input);
  if (!cl.parse(argc, argv)) return kExitOk;
  if (input.empty()) input_error("no run file given (see demlab export --help)");
  if (csv.empty()) input_error("--csv DIR is required: the folder series.csv and meta.csv are written to");
  check_writable_dir(csv, "--csv");
  const RunRecord run = read_run_file(input);  // a damaged file stops here, before the folder is made
  std::error_code ec;
  std::filesystem::create_directories(csv, ec);
  if (ec) input_error("--csv '", csv, "': cannot create the folder: ", ec.message());
  const std::string series = (std::filesystem::path(csv) / "series.csv").string();
  const std::string meta = (std::filesystem::path(csv) / "meta.csv").string();
  write_series_csv(run, series);
  write_meta_csv(run, meta);
  std::cout << "demlab export: " << run.series_order.size() << " series of " << run.rows() << " rows to " << series
            << ", " << run.number.size() + run.text.size() << " attributes to " << meta << "\n";
  return kExitOk;
}

}  // namespace demlab::cli
