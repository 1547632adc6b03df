#pragma once
// The specimen file of the side-by-side benchmark against LIGGGHTS and YADE
// (issue 7, bench/vs/; `demlab bench --vs`, cli/cmd_bench_vs.cpp). The comparison is only fair if every
// code starts from the same particles with the same parameters, so demlab
// prepares each problem once and writes one plain-text specimen file
// (parameters, positions and radii, and for the bonded block the bond list);
// bench/vs/run.py hands that file to every code and builds the table.
//
//   demlab bench --vs prepare --problem packing|block [--particles N] [--seed S] --out FILE
//   demlab bench --vs run --input FILE [--steps N] [--threads T]
//   demlab bench --vs copy --input FILE --out FILE   (read then write: the round trip, for the tests)
//
// File format (every number written with 17 significant digits, so a file
// read and written again is byte-identical):
//   # comment lines
//   format demlab-vs-1
//   problem packing
//   param <name> <value>        the parameters every code must use (SI units)
//   info <name> <value>         what prepare measured (not used by the runs)
//   particles <N>               then N lines "x y z r"
//   bonds <M>                   then M lines "i j" (0-based particle lines)
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace demlab::bench {

struct VsSpecimen {
  std::string problem;                                   // "packing" or "block"
  std::vector<std::pair<std::string, double>> params;    // in file order
  std::vector<std::pair<std::string, double>> info;
  std::vector<Eigen::Vector3d> x;                        // centres [m]
  std::vector<double> r;                                 // radii [m]
  std::vector<std::pair<int, int>> bonds;                // particle indices, i < j

  double param(const std::string& name) const;           // InputError naming the file's missing key
  void set_param(const std::string& name, double v);
  void set_info(const std::string& name, double v);
  std::string source = "(memory)";                       // the file read, for messages
};

void write_vs_specimen(const std::string& path, const VsSpecimen& s);
VsSpecimen read_vs_specimen(const std::string& path);    // InputError with the path and line on bad input

}  // namespace demlab::bench
