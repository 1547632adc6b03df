// demlab calibrate MATERIAL [--dim 2|3] [--out DIR]: micro parameters for a
// material's macro targets, by virtual compression and tension tests.
#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/protocol_check.hpp"
#include "engine/core/error.hpp"
#include "lua/lua_state.hpp"
#include "materials/material_file.hpp"
#include "study/calibrate.hpp"

namespace demlab::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;

// A path, or a name looked up in the materials folder, as `demlab run
// --material` resolves it; "default" is the embedded default.
MaterialFile load_material(const std::string& what) {
  const std::string path = lua::material_path(what);
  return path.empty() ? default_material() : read_material_file(path);
}

// Everything the calibration can be told wrong before its first virtual test:
// the report folder, the material and options (study's check stage) and --set
// against each test's protocol.
void check_before_work(const MaterialFile& m, const CalibrationOptions& o) {
  check_writable_dir(o.out_dir, "--out");
  const CalibrationOptions resolved = check_calibration(m, o);
  const std::vector<std::string> protocols = calibration_protocols(resolved, m.macro);
  const std::vector<VirtualTest> tests = calibration_tests(m.macro);
  for (size_t k = 0; k < tests.size(); ++k) {
    try {
      check_set_names(protocols[k], test_sets(resolved.set, tests[k]));
    } catch (const InputError& e) {  // a --set may be scoped to one test: say which test refused it
      input_error("the ", test_name(tests[k]), " test: ", e.what(), " (", protocols[k], ")");
    }
  }
}

void print_summary(const CalibrationResult& res) {
  std::cerr << "\n  model: " << res.model << " (" << res.model_reason << ")\n";
  for (const TargetResult& r : res.targets)
    if (std::isfinite(r.mean))
      std::cerr << "  " << r.key << ": target " << r.target << ", achieved " << r.mean << " ± " << r.sd
                << (r.within ? "  (within tolerance)" : "  (MISSED)") << "\n";
    else
      std::cerr << "  " << r.key << ": target " << r.target << ", not measured  (MISSED)\n";
  for (const auto& msg : res.messages) std::cerr << "  note: " << msg << "\n";
  std::cerr << "calibration: " << res.virtual_tests << " virtual tests in " << res.seconds << " s; chosen: iteration "
            << res.chosen_iteration << " of " << res.steps.size() << "\n";
  std::cerr << (res.iterated ? "calibrated material: " : "first guess (not calibrated): ") << res.material_path << " ("
            << res.uncalibrated << ")\n";
  for (const auto& w : res.warnings) std::cerr << "demlab calibrate: warning: " << w << "\n";
  std::cout << (fs::path(res.report_dir) / "index.md").string() << "\n";
}

std::string missed_targets(const CalibrationResult& res) {
  std::string missed;
  for (const TargetResult& r : res.targets)
    if (!r.within) missed += (missed.empty() ? "" : ", ") + r.key;
  return missed;
}

}  // namespace

int calibrate_main(int argc, char** argv, const CalibrateCommand& command) {
  std::string material = command.default_material;
  std::string extension;
  CalibrationOptions o;
  CommandLine cl(command.name, command.usage);
  cl.add()("dim", po::value(&o.dim)->default_value(2), "2 or 3")(
      "out,o", po::value(&o.out_dir), "report folder (default: <material>_calibration_<dim>d)");
  cl.sets(&o.set, "protocol parameter name=value for every virtual test, or test:name=value for one (compression, "
                  "tension, brazilian, confined; e.g. brazilian:n=4500) (repeatable)");
  cl.add()("max-tests", po::value(&o.max_tests)->default_value(36), "virtual-test budget (2 to 4 per seed per iteration, by the targets; a Brazilian test beside sigma_t once per seed)")(
      "seeds", po::value(&o.seeds)->default_value(3), "packing seeds each iteration runs on; their mean is matched");
  cl.seed(&o.seed, "first packing seed");
  o.jobs = CommandLine::local_cores();
  cl.jobs(&o.jobs, "virtual tests at once, compression and tension (default: the local cores)");
  cl.add()("tol-E", po::value(&o.tol_E)->default_value(0.03, "0.03"), "relative tolerance on E")(
      "tol-nu", po::value(&o.tol_nu)->default_value(0.02, "0.02"), "absolute tolerance on nu")(
      "tol-sigma", po::value(&o.tol_sigma)->default_value(0.05, "0.05"), "relative tolerance on sigma_c and sigma_t")(
      "compression", po::value(&o.compression_protocol), "compression protocol (default tests_lab/uniaxial_compression_<dim>d.lua)")(
      "tension", po::value(&o.tension_protocol), "tension protocol (default tests_lab/uniaxial_tension_<dim>d.lua)")(
      "brazilian", po::value(&o.brazilian_protocol),
      "Brazilian protocol, run when the material gives sigma_t_brazilian (default tests_lab/brazilian_<dim>d.lua)")(
      "confined", po::value(&o.confined_protocol),
      "confined compression protocol, run when the material gives friction_angle or hoek_brown_mi "
      "(default tests_lab/triaxial_<dim>d.lua)")(
      "confinement-ratio", po::value(&o.confinement_ratio)->default_value(0.1, "0.1"),
      "the confined test's sigma_3 over the target sigma_c")(
      "tol-phi", po::value(&o.tol_phi)->default_value(2.0, "2"), "absolute tolerance on friction_angle [deg]")(
      "tol-mi", po::value(&o.tol_mi)->default_value(0.1, "0.1"), "relative tolerance on hoek_brown_mi")(
      "relations", po::value(&o.relation_table)->default_value("auto"),
      "first guess: 'auto' (the shipped materials/relations_<dim>d.csv, if any), a sweep's results.csv, "
      "or 'none' (the material's own parameters)")(
      "extension", po::value(&extension)->default_value("auto"),
      "the law's strength extension (moment-carrying bonds for cimne_bonded): 'auto' switches it on when the "
      "target sigma_c/sigma_t is beyond the plain law's reach (and not beyond the extension's table too) or the "
      "material sets it, 'on', 'off'")(
      "quiet,q", po::bool_switch(&o.quiet), "no iteration lines");
  cl.positional("material", &material);
  if (!cl.parse(argc, argv)) return kExitOk;
  for (auto [name, v] : {std::pair{"--tol-E", o.tol_E}, {"--tol-nu", o.tol_nu}, {"--tol-sigma", o.tol_sigma}})
    if (!(v > 0 && v < 1)) input_error(name, " = ", v, ", expected in (0, 1)");
  if (o.relation_table == "none") o.relation_table.clear();
  o.extension = parse_extension_mode(extension);
  const MaterialFile m = load_material(material);
  check_before_work(m, o);
  const CalibrationResult res = calibrate(m, o);
  write_calibration_report(res, m, o);
  print_summary(res);
  const std::string missed = missed_targets(res);
  if (!missed.empty() && command.missed_is_failure)
    throw TargetMissed("missed target(s) " + missed + "; " + (fs::path(res.report_dir) / "index.md").string() +
                       " says by how much");
  return kExitOk;
}

int cmd_calibrate(int argc, char** argv) {
  return calibrate_main(
      argc, argv,
      {"calibrate",
       "demlab calibrate [MATERIAL] [options]\n\n"
       "Finds micro parameters whose virtual compression and tension tests reproduce the material's\n"
       "macro targets (E, nu, sigma_c, sigma_t), writes them as a new material file and a report.\n"
       "A material's sigma_t_brazilian is matched by the Brazilian test (instead of, or beside, sigma_t);\n"
       "its friction_angle (or hoek_brown_mi) by the contact friction, from a confined compression test\n"
       "at sigma_3 = --confinement-ratio x sigma_c beside the uniaxial one.\n"
       "MATERIAL is a material file, a name from materials/, or 'default' (the embedded default).\n"
       "Exits 4 when a target is missed (demlab --help: Exit status).",
       "", true});
}

}  // namespace demlab::cli
