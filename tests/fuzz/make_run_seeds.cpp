// Writes the seed corpus of fuzz_run_file: small run files as demlab writes
// them (series, text and number attributes, 2D and 3D snapshots with
// velocities and fields), so the fuzzer starts from real HDF5 structure;
// among them the three kinds of tests/reports/run_file_corruption_test.cpp.
#include <cstdio>
#include <filesystem>

#include "engine/io/run_file.hpp"
#include "tests/support/small_runs.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_run_seeds DIR\n");
    return 2;
  }
  using namespace demlab;
  std::filesystem::create_directories(argv[1]);
  const std::string dir = argv[1];
  RunRecord a;
  a.text["status"] = "complete";
  a.text["error"] = "";
  a.text["protocol"] = "seed";
  a.number["dim"] = 2;
  a.number["seed"] = 1;
  a.number["param.knc"] = 1e10;
  for (int i = 0; i < 4; ++i) a.add_row({{"time", i * 1e-3}, {"strain_axial", -1e-4 * i}, {"stress_axial", -1e6 * i}});
  write_run_file(dir + "/series_only.h5", a);

  RunRecord b = a;
  b.text["status"] = "incomplete";
  b.text["error"] = "step 3: particle 1 diverged";
  for (int dim : {2, 3}) {
    Snapshot s;
    s.dim = dim;
    s.step = 10 * dim;
    s.time = 1e-3 * dim;
    for (int i = 0; i < 3 * dim; ++i) s.x.push_back(0.1 * i);
    s.v = s.x;
    s.r = {1e-3, 2e-3, 1.5e-3};
    s.fields["temperature"] = {293.0, 294.0, 295.0};
    b.snapshots.push_back(s);
  }
  write_run_file(dir + "/snapshots.h5", b);

  RunRecord c;
  c.text["status"] = "complete";
  write_run_file(dir + "/empty.h5", c);
  for (const auto& [name, run] : test::small_runs()) write_run_file(dir + "/" + name + ".h5", run);
  return 0;
}
