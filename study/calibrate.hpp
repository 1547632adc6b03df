#pragma once
// `demlab calibrate`: micro parameters whose virtual compression and tension
// tests reproduce a material's macro targets (E, ν, σc, σt; optionally E in
// tension), by the route of the monograph's chapter II made iterative. The
// tensile strength is matched by the direct tension test, the Brazilian test
// or both, as the material gives sigma_t, sigma_t_brazilian or both
// (study/calibration_targets.hpp says which test each target needs).
//
// It rests on two exact similarities of the bonded model under quasi-static
// loading: scaling every stiffness by s scales E by s and leaves ν and the
// strengths unchanged (to first order in the brittle regime); scaling both
// bond strengths by s scales σc and σt by s. So each iteration
//   - rescales K_nc by E_target/E (K_T and K_nt follow their ratios),
//   - rescales R_n by σt_target/σt (R_T follows R_T/R_n), σt the primary
//     tensile target (MacroTargets::tensile_strength: the direct one when
//     both are given, the other reported beside it),
//   - takes one secant step on log(K_T/K_nc) for ν (ν falls as K_T/K_nc grows,
//     eq. 105–107), and one on log(R_T/R_n) for log(σc/σt),
//   - when the material gives friction_angle or hoek_brown_mi, one secant
//     step on log μ for it, measured by a confined compression test beside
//     the uniaxial one (the contact friction sets the envelope's slope and
//     leaves E, ν and the strengths nearly alone: bench/RESULTS.md),
// each step clamped to a factor of 2, until no target can improve (the
// stop rules of stop_reason() in study/calibrate.cpp: every target in reach
// met, the next step repeating a measured iterate, every miss inside the
// seeds' noise) or the virtual-test budget is spent. Every iteration is
// measured on several packing seeds; the best iteration is chosen and
// reported with the mean and spread over its seeds.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engine/laws/contact_law.hpp"
#include "materials/material_file.hpp"
#include "study/calibration_targets.hpp"
#include "study/strength_model.hpp"

namespace demlab {

struct CalibrationOptions {
  int dim = 2;
  std::string out_dir;                      // report folder; default <material>_calibration_<dim>d
  std::string compression_protocol;         // default tests_lab/uniaxial_compression_<dim>d.lua
  std::string tension_protocol;             // default tests_lab/uniaxial_tension_<dim>d.lua
  std::string brazilian_protocol;           // default tests_lab/brazilian_<dim>d.lua (when sigma_t_brazilian is a target)
  std::string confined_protocol;            // default tests_lab/triaxial_<dim>d.lua (when friction_angle or hoek_brown_mi is)
  // The confined test's σ3 over the target σc (its confinement_ratio): one
  // point of the envelope beside the uniaxial peak, inside the range where
  // rock's envelope is close to straight (ISRM triaxial tests start there).
  double confinement_ratio = 0.1;
  std::map<std::string, std::string> set;   // --set for every virtual test (specimen size, …); see test_sets
  int max_tests = 36;                       // virtual tests in the iteration (one run each)
  int seeds = 3;                            // packings each iteration is measured on (their mean is matched)
  uint64_t seed = 1;                        // first packing seed
  int jobs = 2;                             // runs at once
  double tol_E = 0.03, tol_nu = 0.02, tol_sigma = 0.05;  // relative, absolute, relative
  double tol_phi = 2.0, tol_mi = 0.1;       // absolute [deg], relative
  bool quiet = false;
  // First guess: "auto" the shipped materials/relations_<dim>d.csv when one
  // ships, a results.csv path, or "" for the material file's own parameters.
  std::string relation_table = "auto";
  std::string demlab_exe;                   // the program that runs the tests; default: this one
  // The law's strength extension: on when the targets need it (study/strength_model.hpp), or forced.
  ExtensionMode extension = ExtensionMode::automatic;
};

// One packing's measurements; a test not run leaves its values 0 and its run "".
struct Macro {
  double E = 0, nu = 0, sigma_c = 0, sigma_t = 0, E_tension = 0;
  bool ok = false;
  std::string error;
  std::string compression_run, tension_run;
  double sigma_t_brazilian = 0;  // σt,BTS of the Brazilian run (its meta.sigma_t_bts); NaN: not run (see reports_only)
  std::string brazilian_run;
  // The confined run's peak σ1 at its σ3 (meta.confinement), both positive,
  // and the envelope through it and the uniaxial peak (reports/envelope.hpp).
  double sigma_1_confined = 0, sigma_3_confined = 0;
  double friction_angle = 0;  // [deg]
  double hoek_brown_mi = 0;
  std::string confined_run;
  // Why the confined test gave no envelope ("" when it did): it failed (a
  // specimen too weak for the target's sigma_3), or sigma_1 - sigma_3 < sigma_c.
  // The friction targets are then not measured; the others stand.
  std::string confined_error;
};

struct CalibrationStep {
  int iteration = 0;
  LawParams params;
  Macro measured;            // mean over the packing seeds
  std::vector<Macro> seeds;  // one per seed
};

struct TargetResult {
  std::string key;        // E, nu, sigma_c, sigma_t, sigma_t_brazilian, E_tension, friction_angle, hoek_brown_mi
  double target = 0, mean = 0, sd = 0;
  double error = 0;       // relative (E, σ, m_i) or absolute (ν, φ) error of the mean
  double tolerance = 0;
  bool within = false;
};

struct CalibrationResult {
  MaterialFile calibrated;
  std::vector<CalibrationStep> steps;
  std::vector<Macro> final_runs;         // the chosen iteration's runs, one per seed
  std::vector<TargetResult> targets;
  std::string tensile_primary;           // the tensile target R_n was stepped by (sigma_t or sigma_t_brazilian)
  std::string friction_primary;          // the target μ was stepped by (friction_angle or hoek_brown_mi), "" for none
  std::string friction_parameter;        // the law's name of μ, when friction_primary is given
  int virtual_tests = 0;
  double seconds = 0;
  bool converged = false;                // the iteration met every tolerance
  int chosen_iteration = -1;             // the iteration whose parameters were written
  bool iterated = false;                 // a step was taken from the first guess, or the first guess met the targets
  std::vector<std::string> messages;     // unreachable targets, budget spent, why the search stopped, …
  std::vector<std::string> warnings;     // what makes the calibrated file less than it says (a budget that allowed no iteration)
  std::string uncalibrated;              // the parameters of the other dimension: how the calibrated file treats them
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

// The protocol files a calibration of these targets runs (options resolved
// by check_calibration), in job order.
std::vector<std::string> calibration_protocols(const CalibrationOptions& resolved, const MacroTargets& targets);

// The --set one virtual test runs with: the plain entries, and those scoped
// to it as "<test>:name" (test_name: compression, tension, brazilian,
// confined), which win over a plain one of the same name. A Brazilian disc
// larger than the uniaxial specimens is `brazilian:n=4500`.
std::map<std::string, std::string> test_sets(const std::map<std::string, std::string>& set, VirtualTest test);

// What one virtual test of these parameters runs with: test_sets, and in 2D
// a Brazilian disc of 4,500 discs (D/d ≈ 66) when the parameters switch on a
// strength extension and no --set gives its n (study/calibrate.cpp says why).
std::map<std::string, std::string> virtual_test_sets(const CalibrationOptions& resolved, const std::string& law,
                                                     const LawParams& params, VirtualTest test);

// check_calibration, then the first guess, the iteration, the choice of the
// best iterate and the calibrated material file (study/calibrate.cpp).
CalibrationResult calibrate(const MaterialFile& material, const CalibrationOptions& options);

// The virtual tests `tests` of one parameter set: one Macro per packing
// seed, in seed order, holding what those tests measure (the rest stays as
// Macro's defaults). calibrate() runs `demlab run` on their protocols; a test
// of the search logic passes a model of the material instead.
using VirtualTests = std::function<std::vector<Macro>(const LawParams& params, const std::string& tag,
                                                      const std::vector<VirtualTest>& tests)>;
CalibrationResult calibrate(const MaterialFile& material, const CalibrationOptions& options, const VirtualTests& tests);

// "  [3/6] seed 2 tension done in 12 s, ETA 25 s": the progress line of one
// finished virtual test inside an iteration; the ETA is the iteration's
// elapsed time per finished test times the tests still to finish.
std::string iteration_progress(int done, int total, const std::string& what, double seconds, double elapsed);

// Writes index.md, summary.json and the figures of a calibration into result.report_dir.
void write_calibration_report(const CalibrationResult& result, const MaterialFile& material,
                              const CalibrationOptions& options);

}  // namespace demlab
