// demlab estimate --E E --nu NU [--sigma-c S --sigma-t S] [--dim 2|3] [-o FILE]:
// micro parameters from the fitted relations, at once, beside the
// monograph's closed forms (study/estimate.hpp).
#include <filesystem>
#include <iostream>

#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "engine/core/error.hpp"
#include "materials/material_write.hpp"
#include "study/estimate.hpp"

namespace demlab::cli {

namespace po = boost::program_options;
namespace fs = std::filesystem;

int cmd_estimate(int argc, char** argv) {
  EstimateRequest r;
  std::string out, extension;
  CommandLine cl("estimate",
                 "demlab estimate --E PA --nu NU [--sigma-c PA --sigma-t PA] [--dim 2|3] [-o MATERIAL.json] [options]\n\n"
                 "Micro parameters for a material's E and nu (and, given both, sigma_c and sigma_t) at once,\n"
                 "without a virtual test: the monograph's Table 1 as a command and calibrate's first guess.\n"
                 "It inverts the relations fitted over a relation table (the shipped materials/relations_<dim>d.csv,\n"
                 "or the moment-bond table when the target sigma_c/sigma_t needs the strength extension, as\n"
                 "calibrate chooses) and prints the monograph's closed forms beside them (Table 1, eq. 97, 99; 2D).\n"
                 "A target outside the table's range is clamped to its edge, with a warning (exit 0).\n"
                 "With -o it writes a material file that demlab run and demlab calibrate read.\n"
                 "Exits 2 on bad input, before any work (demlab --help: Exit status).");
  cl.add()("E", po::value(&r.E), "target Young's modulus [Pa]")(
      "nu", po::value(&r.nu), "target Poisson's ratio, in (-1, 0.5)")(
      "sigma-c", po::value(&r.sigma_c), "target uniaxial compressive strength [Pa] (with --sigma-t)")(
      "sigma-t", po::value(&r.sigma_t), "target direct tensile strength [Pa], below sigma_c (with --sigma-c)")(
      "dim", po::value(&r.dim)->default_value(2), "2 or 3")(
      "relations", po::value(&r.relations)->default_value("auto"),
      "'auto' (the shipped materials/relations_<dim>d.csv, or relations_moment_<dim>d.csv with the extension) "
      "or a sweep's results.csv (of a sweep on the default material)")(
      "law", po::value(&r.law), "contact law (default: the default material's, cimne_bonded)")(
      "extension", po::value(&extension)->default_value("auto"),
      "the law's strength extension as calibrate chooses it: 'auto' (on when the target sigma_c/sigma_t is beyond "
      "the plain law's reach and not beyond the extension's table too), 'on', 'off'")(
      "radius", po::value(&r.radius), "reference radius of the parameters [m] (default: the default material's, 0.001)")(
      "density", po::value(&r.density), "density for the material file [kg/m3] (default: the default material's, 2650)")(
      "name", po::value(&r.name)->default_value("estimate"), "the material file's name")(
      "out,o", po::value(&out), "write the estimate as a material file (needs --sigma-c and --sigma-t)");
  if (!cl.parse(argc, argv)) return kExitOk;
  for (const char* required : {"E", "nu"})
    if (!cl.given(required)) input_error("--", required, " is required (see demlab estimate --help)");
  r.extension = parse_extension_mode(extension);
  check_estimate(r);
  if (!out.empty()) {
    check_writable_dir(fs::path(out).parent_path().string(), "-o");
    if (!std::isfinite(r.sigma_c))
      input_error("-o ", out, ": a material file needs the strength targets, give --sigma-c and --sigma-t "
                  "(calibrate and the protocols scale by them)");
  }
  const Estimate e = estimate(r);
  const MaterialFile m = out.empty() ? MaterialFile{} : estimated_material(e);
  std::cout << estimate_text(e);
  for (const std::string& w : e.warnings) std::cerr << "demlab estimate: warning: " << w << "\n";
  if (!out.empty()) {
    if (const fs::path dir = fs::path(out).parent_path(); !dir.empty()) fs::create_directories(dir);
    write_material_file(out, m);
    std::cout << "material file: " << out << "\n";
  }
  return kExitOk;
}

}  // namespace demlab::cli
