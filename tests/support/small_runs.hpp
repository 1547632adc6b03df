#pragma once
// Small run records shaped like the shipped protocols' (tests_lab/): a 2D and
// a 3D uniaxial run (the standard series, micro parameters, metas, the
// protocol and material sources as text over 4 KiB, a snapshot with fields)
// and a 2D cutting run (its own series, a long wear_removals text, thermal
// fields). Written by the run-file corruption test and the fuzz seeds
// (tests/fuzz/make_run_seeds.cpp), so both start from the file structure the
// report stage meets, at a few tens of KiB.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/run_file.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab::test {

inline std::string long_text(const std::string& line, int lines) {
  std::string out;
  for (int i = 0; i < lines; ++i) out += line + " -- line " + std::to_string(i) + "\n";
  return out;
}

inline Snapshot small_snapshot(int dim, int n, long step, bool thermal) {
  Snapshot s;
  s.dim = dim;
  s.step = step;
  s.time = 1e-6 * static_cast<double>(step);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < dim; ++d) s.x.push_back(1e-3 * (i % 7) + 2e-3 * d + 1e-4 * i);
    for (int d = 0; d < dim; ++d) s.v.push_back(1e-2 * std::sin(i + d));
    s.r.push_back(4e-4 + 1e-5 * (i % 5));
    s.fields["id"].push_back(i);
    s.fields["material"].push_back(i % 2);
    if (thermal) {
      s.fields["temperature"].push_back(293.0 + 0.1 * i);
      s.fields["wear"].push_back(1e-9 * i);
      s.fields["tool"].push_back(i < n / 4 ? 1 : 0);
    }
  }
  return s;
}

inline RunRecord small_uniaxial_run(int dim) {
  testing::SyntheticCurve c;
  c.dim = dim;
  c.records_to_limit = 30;
  RunRecord r = testing::make_synthetic_run(c);
  r.source.clear();
  r.text["protocol"] = dim == 2 ? "uniaxial_compression_2d" : "uniaxial_compression_3d";
  r.text["protocol_source"] = long_text("local lab = require 'demlab.lab'  -- the protocol's text", 120);
  r.text["material"] = "granite_ldb";
  r.set_text("material_source", long_text("granite, calibrated in 2D", 40));
  r.set_text("shape", "prism");
  r.set_meta("density", 2650, "kg/m^3");
  r.set_meta("dt", 1.5e-7, "s");
  r.set_meta("velocity", 0.05);
  r.set_meta("thickness", 1e-3);
  r.set_meta("target_E", 50e9);
  r.set_meta("porosity", 0.16);
  r.snapshots.push_back(small_snapshot(dim, 40, 0, false));
  r.snapshots.push_back(small_snapshot(dim, 40, 5000, false));
  r.snapshots.back().broken = {{3, 4, 0, 1200}, {10, 17, 1, 3100}, {22, 9, 0, 4999}};  // /snapshots/1/broken
  return r;
}

inline RunRecord small_cutting_run() {
  RunRecord r;
  r.text["status"] = "complete";
  r.text["error"] = "";
  r.text["test"] = "cutting";
  r.text["protocol"] = "tool_cutting_2d";
  r.text["protocol_source"] = long_text("local cutting = require 'demlab.cutting'", 100);
  r.text["law"] = "cimne_bonded";
  r.number["dim"] = 2;
  r.number["seed"] = 1;
  r.set_param("knc", 2e10);
  r.set_param("rn", 1e4);
  r.set_meta("velocity", 1.0);
  r.set_meta("depth", 1e-3);
  r.set_meta("thickness", 1e-3);
  r.set_meta("engage_distance", 2e-3);
  r.set_meta("initial_temperature", 293);
  r.set_meta("mean_force_x", std::nan(""));
  r.set_text("wear_removals", long_text("3 1200 0.0012 1e-06 0.0004 612.5", 80));
  for (int i = 0; i < 60; ++i)
    r.add_row({{"distance", 1e-4 * i},      {"time", 1e-4 * i},          {"force_x", -10.0 * i},
               {"force_y", 3.0 * i},         {"tool_temperature_mean", 293 + i}, {"tool_temperature_max", 300 + 2 * i},
               {"wear_total", 1e-9 * i * i}, {"tool_removed", i / 20},     {"heat_generated", 0.1 * i},
               {"heat_to_walls", 0.01 * i},  {"heat_lost", 0.001 * i},     {"bonds_intact", 500 - i}});
  r.series_units = {{"distance", "m"}, {"force_x", "N"}, {"force_y", "N"}, {"tool_temperature_mean", "K"},
                    {"tool_temperature_max", "K"}, {"wear_total", "m"}, {"heat_generated", "J"}};
  r.snapshots.push_back(small_snapshot(2, 40, 0, true));
  return r;
}

// {name, record}: the three kinds of run file.
inline std::vector<std::pair<std::string, RunRecord>> small_runs() {
  return {{"uniaxial_2d", small_uniaxial_run(2)}, {"uniaxial_3d", small_uniaxial_run(3)}, {"cutting_2d", small_cutting_run()}};
}

}  // namespace demlab::test
