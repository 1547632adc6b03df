#pragma once
// The macro targets a material file can give and, for each, the virtual
// tests that measure it and what calibration steps to match it: the one
// table that says which protocols `demlab calibrate` runs for a material
// (a test runs when a target the file gives needs it). A new target is a
// row here, its measurement in Macro and a step for it in the search
// (study/calibrate.cpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "materials/material_file.hpp"

namespace demlab {

// The protocols calibration can run, in the order their jobs are started
// (compression first, as before the Brazilian test was one). `confined` is
// the compression test at one confining stress (tests_lab/triaxial_<dim>d.lua
// at CalibrationOptions::confinement_ratio × the target σc): with the
// uniaxial peak, the two points of the friction targets' envelope.
enum class VirtualTest { compression, tension, brazilian, confined };
inline constexpr VirtualTest kVirtualTests[] = {VirtualTest::compression, VirtualTest::tension, VirtualTest::brazilian,
                                               VirtualTest::confined};

inline const char* test_name(VirtualTest t) {
  switch (t) {
    case VirtualTest::compression: return "compression";
    case VirtualTest::tension: return "tension";
    case VirtualTest::brazilian: return "brazilian";
    case VirtualTest::confined: return "confined";
  }
  return "?";
}

struct CalibrationTarget {
  const char* key;             // the material file's macro key
  double MacroTargets::*value;  // NaN when the file does not give it
  std::vector<VirtualTest> tests;  // the tests that measure it
  const char* steps;           // what calibration moves to match it
};

inline const std::vector<CalibrationTarget>& calibration_targets() {
  static const std::vector<CalibrationTarget> rows = {
      {"E", &MacroTargets::E, {VirtualTest::compression}, "K_nc (similarity step)"},
      {"nu", &MacroTargets::nu, {VirtualTest::compression}, "K_T/K_nc (secant step)"},
      {"sigma_c", &MacroTargets::sigma_c, {VirtualTest::compression}, "R_T/R_n (secant step on sigma_c/sigma_t)"},
      {"sigma_t", &MacroTargets::sigma_t, {VirtualTest::tension}, "R_n (similarity step) when primary"},
      {"sigma_t_brazilian", &MacroTargets::sigma_t_brazilian, {VirtualTest::brazilian},
       "R_n (similarity step) when primary"},
      {"E_tension", &MacroTargets::E_tension, {VirtualTest::tension}, "K_nt (similarity step)"},
      {"friction_angle", &MacroTargets::friction_angle, {VirtualTest::compression, VirtualTest::confined},
       "mu (secant step) when primary"},
      {"hoek_brown_mi", &MacroTargets::hoek_brown_mi, {VirtualTest::compression, VirtualTest::confined},
       "mu (secant step) when primary"},
  };
  return rows;
}

inline bool given(const MacroTargets& t, const CalibrationTarget& row) { return std::isfinite(t.*row.value); }

// The virtual tests of one packing seed for these targets, in job order.
inline std::vector<VirtualTest> calibration_tests(const MacroTargets& t) {
  std::vector<VirtualTest> out;
  for (VirtualTest test : kVirtualTests)
    for (const CalibrationTarget& row : calibration_targets())
      if (given(t, row) && std::find(row.tests.begin(), row.tests.end(), test) != row.tests.end()) {
        out.push_back(test);
        break;
      }
  return out;
}

// Whether a test only reports a target the search does not step: the
// Brazilian test beside a direct sigma_t (R_n follows the direct one). Such
// a test runs once, on the chosen iteration, not on every iteration.
inline bool reports_only(const MacroTargets& t, VirtualTest test) {
  return test == VirtualTest::brazilian && std::isfinite(t.sigma_t);
}

// The tests every iteration runs, or (reported = true) those run once on the chosen iteration.
inline std::vector<VirtualTest> calibration_tests(const MacroTargets& t, bool reported) {
  std::vector<VirtualTest> out;
  for (VirtualTest test : calibration_tests(t))
    if (reports_only(t, test) == reported) out.push_back(test);
  return out;
}

}  // namespace demlab
