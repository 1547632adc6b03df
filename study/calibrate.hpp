#pragma once
// `demlab calibrate`: micro parameters whose virtual compression and tension
// tests reproduce a material's macro targets (E, ν, σc, σt; optionally E in
// tension), by the route of the monograph's chapter II made iterative.
//
// It rests on two exact similarities of the bonded model under quasi-static
// loading: scaling every stiffness by s scales E by s and leaves ν and the
// strengths unchanged (to first order in the brittle regime); scaling both
// bond strengths by s scales σc and σt by s. So each iteration
//   - rescales K_nc by E_target/E (K_T and K_nt follow their ratios),
//   - rescales R_n by σt_target/σt (R_T follows R_T/R_n),
//   - takes one secant step on log(K_T/K_nc) for ν (ν falls as K_T/K_nc grows,
//     eq. 105–107), and one on log(R_T/R_n) for log(σc/σt),
// each step clamped to a factor of 4, until all targets are within
// tolerance or the virtual-test budget is spent. The final parameters are
// then tested on several packing seeds and reported with mean and spread.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/laws/contact_law.hpp"
#include "materials/material_file.hpp"
#include "study/strength_model.hpp"

namespace demlab {

struct CalibrationOptions {
  int dim = 2;
  std::string out_dir;                      // report folder; default <material>_calibration_<dim>d
  std::string compression_protocol;         // default tests_lab/uniaxial_compression_<dim>d.lua
  std::string tension_protocol;             // default tests_lab/uniaxial_tension_<dim>d.lua
  std::map<std::string, std::string> set;   // --set for every virtual test (specimen size, …)
  int max_tests = 36;                       // virtual tests in the iteration (one run each)
  int seeds = 3;                            // packings each iteration is measured on (their mean is matched)
  uint64_t seed = 1;                        // first packing seed
  int jobs = 2;                             // runs at once
  double tol_E = 0.03, tol_nu = 0.02, tol_sigma = 0.05;  // relative, absolute, relative
  bool quiet = false;
  // First guess: "auto" the shipped materials/relations_<dim>d.csv when one
  // ships, a results.csv path, or "" for the material file's own parameters.
  std::string relation_table = "auto";
  std::string demlab_exe;                   // the program that runs the tests; default: this one
  // The law's strength extension: on when the targets need it (study/strength_model.hpp), or forced.
  ExtensionMode extension = ExtensionMode::automatic;
};

struct Macro {
  double E = 0, nu = 0, sigma_c = 0, sigma_t = 0, E_tension = 0;
  bool ok = false;
  std::string error;
  std::string compression_run, tension_run;
};

struct CalibrationStep {
  int iteration = 0;
  LawParams params;
  Macro measured;            // mean over the packing seeds
  std::vector<Macro> seeds;  // one per seed
};

struct TargetResult {
  std::string key;        // E, nu, sigma_c, sigma_t
  double target = 0, mean = 0, sd = 0;
  double error = 0;       // relative (E, σ) or absolute (ν) error of the mean
  double tolerance = 0;
  bool within = false;
};

struct CalibrationResult {
  MaterialFile calibrated;
  std::vector<CalibrationStep> steps;
  std::vector<Macro> final_runs;         // the chosen iteration's runs, one per seed
  std::vector<TargetResult> targets;
  int virtual_tests = 0;
  double seconds = 0;
  bool converged = false;                // the iteration met every tolerance
  std::vector<std::string> messages;     // unreachable targets, budget spent, …
  std::string material_path, report_dir;
  std::string first_guess;               // where the first parameters came from (a relation table or the material)
  std::string model, model_reason;       // the law's form calibrated (plain or extended) and why
};

// The check stage, before any work: InputError for targets that are missing
// or not physical (ν ≥ 0.5, E ≤ 0, σt ≥ σc), options out of range, missing
// protocols or first-guess parameters. Returns the options with their
// defaults filled in (the protocols of the dimension), so a caller can check
// more (cli/cmd_calibrate.cpp checks --set against the protocols).
CalibrationOptions check_calibration(const MaterialFile& material, const CalibrationOptions& options);

// check_calibration, then the first guess, the iteration, the choice of the
// best iterate and the calibrated material file (study/calibrate.cpp).
CalibrationResult calibrate(const MaterialFile& material, const CalibrationOptions& options);

// Writes index.md, summary.json and the figures of a calibration into result.report_dir.
void write_calibration_report(const CalibrationResult& result, const MaterialFile& material,
                              const CalibrationOptions& options);

}  // namespace demlab
