#include "study/estimate.hpp"

#include <cstdio>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/version.hpp"
#include "engine/laws/registry.hpp"
#include "study/calibrate.hpp"
#include "study/calibration_names.hpp"
#include "study/format.hpp"

namespace demlab {
namespace {

std::string fmt(double v, int digits = 4) { return format_g(v, digits); }

bool is_relation_param(const CalibrationNames& n, const std::string& p) {
  return p == n.knc || p == n.knt || p == n.kt || p == n.rn || p == n.rt;
}

// The parameters outside the relations from the default material or the
// law's defaults, with where each came from; the relation table's fixed
// values go over them once the table is known (fixed_from_table).
LawParams start_params(const EstimateRequest& r, std::map<std::string, std::string>& origin) {
  const LawSchema& schema = law_schema(r.law);
  const CalibrationNames n = calibration_names(r.law);
  const MaterialFile def = default_material();
  const LawParams& from = r.dim == 3 && !def.params_3d.empty() ? def.params_3d : def.params;
  LawParams p;
  for (const ParamSpec& s : schema.params) {
    if (is_relation_param(n, s.name)) continue;
    if (def.law == r.law && from.count(s.name)) {
      p[s.name] = from.at(s.name);
      origin[s.name] = "the default material's";
    } else if (!s.required()) {
      origin[s.name] = "the law's default";
    }
  }
  return p;
}

void fixed_from_table(const RelationTable& t, LawParams& p, std::map<std::string, std::string>& origin) {
  for (const auto& [name, v] : t.fixed) {
    if (origin.count(name) && origin.at(name) == "the extension's") continue;  // the model's choice stands
    p[name] = v;
    origin[name] = "the relation table's";
  }
}

// A required parameter of the law that nothing gave.
void need_complete(const EstimateRequest& r, const LawParams& p, const std::string& table) {
  const CalibrationNames n = calibration_names(r.law);
  for (const ParamSpec& s : law_schema(r.law).params)
    if (s.required() && !is_relation_param(n, s.name) && !p.count(s.name))
      input_error("contact law '", r.law, "' needs '", s.name, "', which neither the relation table '", table,
                  "' (a column held at one value) nor the default material gives");
}

std::string clamp_warnings_nu(const Estimate& e) {
  const FirstGuess& g = e.guess;
  return "target nu = " + fmt(e.request.nu) + " lies outside the relations' range (nu " + fmt(g.nu_lo, 3) + " to " +
         fmt(g.nu_hi, 3) + " over K_T/K_nc " + fmt(std::exp(e.table.x_lo), 3) + " to " + fmt(std::exp(e.table.x_hi), 3) +
         "): clamped to K_T/K_nc = " + fmt(g.kt_knc) + ", where the relations give nu = " + fmt(g.nu_fit, 3) +
         "; the estimate does not extrapolate";
}

std::string clamp_warnings_ratio(const Estimate& e) {
  const FirstGuess& g = e.guess;
  return "target sigma_c/sigma_t = " + fmt(e.request.sigma_c / e.request.sigma_t) +
         " lies outside the relations' range at this K_T/K_nc (" + fmt(g.ratio_lo, 3) + " to " + fmt(g.ratio_hi, 3) +
         " over R_T/R_n " + fmt(std::exp(e.table.y_lo), 3) + " to " + fmt(std::exp(e.table.y_hi), 3) +
         "): clamped to R_T/R_n = " + fmt(g.rt_rn) + ", where the relations give sigma_c/sigma_t = " +
         fmt(g.ratio_fit, 3) + " (sigma_t is met, sigma_c then misses by " +
         fmt(100 * (g.ratio_fit / (e.request.sigma_c / e.request.sigma_t) - 1), 3) + " %)";
}

}  // namespace

EstimateRequest check_estimate(const EstimateRequest& in) {
  EstimateRequest r = in;
  const MaterialFile def = default_material();
  if (r.law.empty()) r.law = def.law;
  if (!std::isfinite(r.radius)) r.radius = def.reference_radius;
  if (!std::isfinite(r.density)) r.density = def.density;
  if (!(std::isfinite(r.E) && r.E > 0)) input_error("--E = ", r.E, " Pa, expected a finite Young's modulus > 0");
  if (!(r.nu > -1.0 && r.nu < 0.5)) input_error("--nu = ", r.nu, ", expected a Poisson's ratio in (-1, 0.5)");
  if (std::isfinite(r.sigma_c) != std::isfinite(r.sigma_t))
    input_error(std::isfinite(r.sigma_c) ? "--sigma-c" : "--sigma-t", " given without ",
                std::isfinite(r.sigma_c) ? "--sigma-t" : "--sigma-c",
                ": the strengths are estimated together (R_T/R_n from sigma_c/sigma_t), give both or neither");
  if (std::isfinite(r.sigma_c)) {
    if (!(r.sigma_t > 0)) input_error("--sigma-t = ", r.sigma_t, " Pa, expected > 0");
    if (!(r.sigma_c > r.sigma_t))
      input_error("--sigma-c = ", r.sigma_c, " Pa is not above --sigma-t = ", r.sigma_t,
                  " Pa; bonded DEM reproduces brittle materials with sigma_t < sigma_c");
  } else if (!std::isnan(r.sigma_c) || !std::isnan(r.sigma_t)) {
    input_error("--sigma-c/--sigma-t: expected finite strengths [Pa]");
  }
  if (r.dim != 2 && r.dim != 3) input_error("--dim = ", r.dim, ", expected 2 or 3");
  if (!(std::isfinite(r.radius) && r.radius > 0)) input_error("--radius = ", r.radius, " m, expected > 0");
  if (!(std::isfinite(r.density) && r.density > 0)) input_error("--density = ", r.density, " kg/m3, expected > 0");
  if (r.name.empty()) input_error("--name: expected a material name");
  const LawSchema& schema = law_schema(r.law);  // InputError listing the known laws
  if (!(r.dim == 2 ? schema.dim2 : schema.dim3))
    input_error("contact law '", r.law, "' has no ", r.dim, "D form");
  try {
    calibration_names(r.law);
  } catch (const InputError& e) {
    input_error("--law ", r.law, ": ", e.what());
  }
  return r;
}

Estimate estimate(const EstimateRequest& request) {
  Estimate e;
  e.request = check_estimate(request);
  const EstimateRequest& r = e.request;
  e.strengths = std::isfinite(r.sigma_c);
  LawParams start = start_params(r, e.origin);
  // The shipped tables were swept on the embedded default material: their
  // relations hold at its reference radius, and the estimate is scaled from it.
  const double R_table = default_material().reference_radius;
  const double ratio = e.strengths ? r.sigma_c / r.sigma_t : NAN;
  // Without strength targets nothing asks for the extension: the plain law's elastic relations, unless forced.
  const bool elastic_only = !e.strengths && r.extension == ExtensionMode::automatic;
  e.model = choose_strength_model(law_schema(r.law), start, ratio, elastic_only ? ExtensionMode::off : r.extension,
                                  strength_reach(r.dim, R_table, r.law), CalibrationOptions{}.tol_sigma);
  if (elastic_only) e.model.reason = "no sigma_c/sigma_t target asks for the strength extension";
  for (const auto& [name, v] : e.model.params)
    if (!start.count(name) || start.at(name) != v) e.origin[name] = "the extension's";
  start = e.model.params;
  const std::string path = relation_table_path(r.relations, r.dim, e.model.extended);
  if (path.empty())
    input_error("no relation table ships for ", r.dim, "D with the ", e.model.name, " (materials/",
                e.model.extended ? "relations_moment_" : "relations_", r.dim,
                "d.csv): give --relations FILE, a sweep's results.csv (docs/calibration.md)");
  e.table = load_relation_table(path, R_table, r.law);
  fixed_from_table(e.table, start, e.origin);
  need_complete(r, start, path);
  const CalibrationNames n = calibration_names(r.law);
  const double knc_knt = std::isfinite(e.table.knc_knt) ? e.table.knc_knt : 1.0;
  start[n.knc] = knc_knt, start[n.knt] = 1.0;  // the ratio first_guess keeps

  MaterialFile targets;
  targets.law = r.law;
  targets.reference_radius = R_table;
  targets.macro.E = r.E;
  targets.macro.nu = r.nu;
  targets.macro.sigma_c = r.sigma_c;
  targets.macro.sigma_t = r.sigma_t;
  e.guess = first_guess(e.table, targets, start);
  // The law's own similarity (eq. 58–63) takes the guess to the radius asked for.
  e.params = scaled_to_radius(law_schema(r.law), e.guess.params, r.dim, r.radius / R_table);
  if (!e.strengths) e.params.erase(n.rn), e.params.erase(n.rt);
  e.seed = seed_table1(r.dim, r.E, r.nu, r.sigma_c, r.sigma_t, r.radius);
  if (e.model.extended && e.table.extension.empty())
    e.warnings.push_back("the model is the " + e.model.name + " but the relation table " + path +
                         " was not swept over the extension: its relations are of another law, and the estimate "
                         "will miss by what the extension changes (the shipped relations_moment_" +
                         std::to_string(r.dim) + "d.csv was)");
  if (e.guess.clamped_kt) e.warnings.push_back(clamp_warnings_nu(e));
  if (e.guess.clamped_rt) e.warnings.push_back(clamp_warnings_ratio(e));
  if (e.guess.clamped_mu)
    e.warnings.push_back("mu = " + fmt(start.at("mu")) + " lies outside the relation table's mu (" + fmt(e.table.mu_lo, 3) +
                         " to " + fmt(e.table.mu_hi, 3) + "): the relations were taken at its edge");
  if (e.guess.clamped_rn)
    e.warnings.push_back("sigma_t = " + fmt(r.sigma_t) + " Pa at this E needs K_nc R/R_n beyond the relation table's (" +
                         fmt(std::exp(e.table.z_lo), 3) + " to " + fmt(std::exp(e.table.z_hi), 3) +
                         "): R_n is taken at its edge, and sigma_t will miss");
  return e;
}

MaterialFile estimated_material(const Estimate& e) {
  const EstimateRequest& r = e.request;
  if (!e.strengths)
    input_error("a material file needs the strength targets: give --sigma-c and --sigma-t with -o (calibrate and "
                "the protocols scale by them)");
  MaterialFile m;
  m.name = r.name;
  m.description = "micro parameters estimated by demlab estimate from E, nu, sigma_c and sigma_t";
  m.density = r.density;
  m.law = r.law;
  m.reference_radius = r.radius;
  m.macro.E = r.E;
  m.macro.nu = r.nu;
  m.macro.sigma_c = r.sigma_c;
  m.macro.sigma_t = r.sigma_t;
  m.source = "targets given on the command line of demlab estimate";
  std::string other;
  if (r.dim == 2) {
    m.params = e.params;
  } else {
    m.params_3d = e.params;
    EstimateRequest r2 = r;
    r2.dim = 2;
    r2.relations = "auto";
    const Estimate e2 = estimate(r2);
    m.params = e2.params;
    other = "; params (2D) estimated the same way from " + e2.table.path;
  }
  std::ostringstream notes;
  notes << "NOT CALIBRATED: the estimate of demlab " << kVersion << " (" << kGitRevision << ") in " << r.dim
        << "D from the relation table " << e.table.path << " (" << e.table.size() << ", " << e.model.name
        << "): K_T/K_nc = " << fmt(e.guess.kt_knc) << (e.guess.clamped_kt ? " (clamped)" : "")
        << ", R_T/R_n = " << fmt(e.guess.rt_rn) << (e.guess.clamped_rt ? " (clamped)" : "") << other
        << "; demlab calibrate takes it from here";
  m.notes = notes.str();
  return m;
}

std::string estimate_text(const Estimate& e) {
  const EstimateRequest& r = e.request;
  const FirstGuess& g = e.guess;
  const LawSchema& schema = law_schema(r.law);
  const CalibrationNames n = calibration_names(r.law);
  std::ostringstream o;
  o << "targets: E = " << fmt(r.E) << " Pa, nu = " << fmt(r.nu);
  if (e.strengths) o << ", sigma_c = " << fmt(r.sigma_c) << " Pa, sigma_t = " << fmt(r.sigma_t) << " Pa";
  o << " (" << r.dim << "D, contact law " << r.law << ", reference radius " << fmt(r.radius) << " m)\n";
  o << "model: " << e.model.name << " (" << e.model.reason << ")\n";
  o << "relations: " << e.table.path << " (" << e.table.size() << ")\n";
  o << "range of validity: K_T/K_nc " << fmt(std::exp(e.table.x_lo), 3) << " to " << fmt(std::exp(e.table.x_hi), 3)
    << " (nu " << fmt(g.nu_lo, 3) << " to " << fmt(g.nu_hi, 3) << " by the fitted relation), R_T/R_n "
    << fmt(std::exp(e.table.y_lo), 3) << " to " << fmt(std::exp(e.table.y_hi), 3);
  if (e.strengths) o << " (sigma_c/sigma_t " << fmt(g.ratio_lo, 3) << " to " << fmt(g.ratio_hi, 3) << " at this K_T/K_nc)";
  o << "\n";
  o << "at the estimate the relations give: nu = " << fmt(g.nu_fit, 3);
  if (e.strengths) o << ", sigma_c/sigma_t = " << fmt(g.ratio_fit, 3);
  o << (g.clamped_kt || g.clamped_rt ? "  (CLAMPED: see the warning)" : "") << "\n\n";

  const SeedTable1& s = e.seed;
  if (!s.applies) o << "  (the monograph's closed forms do not apply: " << s.why_not << ")\n";
  o << "  parameter  unit      relations     monograph (Table 1, eq. 97, 99)\n";
  auto row = [&](const std::string& name, const std::string& relations, const std::string& seed) {
    char line[256];
    const ParamSpec* p = schema.find(name);
    std::snprintf(line, sizeof line, "  %-9s  %-8s  %-12s  %s\n", name.c_str(), p ? si_unit(p->kind, r.dim) : "",
                  relations.c_str(), seed.c_str());
    o << line;
  };
  auto value = [&](const std::string& name) { return e.params.count(name) ? fmt(e.params.at(name)) : "-"; };
  const std::string seed_na = "-";
  row(n.knc, value(n.knc), s.applies ? fmt(s.knc) + "  E/K_nc = " + fmt(SeedTable1::kEknc0) + " - " + fmt(SeedTable1::kEkncSlope, 5) + " nu (fig. 34)" : seed_na);
  row(n.knt, value(n.knt),
      s.applies ? fmt(s.knt) + "  K_nt = K_nc (Table 1)" +
                      (std::isfinite(s.knt_eq99) ? "; eq. 99: " + fmt(s.knt_eq99) + " = K_nc/(1 - sigma_t/sigma_c)" : "")
                : seed_na);
  row(n.kt, value(n.kt), s.applies ? fmt(s.kt) + "  K_T/K_nc = " + fmt(SeedTable1::kKtKnc, 5) + " (2 nu - 1)^4 (fig. 35)" : seed_na);
  if (e.strengths) {
    row(n.rn, value(n.rn), s.applies ? fmt(s.rn_eq97) + "  eq. 97: R_n = (1 - 2 nu) sigma_c R K_nc/E" : seed_na);
    row(n.rt, value(n.rt), s.applies ? "-  (eq. 104 needs a_0 of the shear strength tau = (1 - a_0) sigma_c)" : seed_na);
  } else {
    row(n.rn, "-", "(needs --sigma-c and --sigma-t)");
    row(n.rt, "-", "(needs --sigma-c and --sigma-t)");
  }
  for (const auto& [name, v] : e.params)
    if (!is_relation_param(n, name)) row(name, fmt(v), "(" + (e.origin.count(name) ? e.origin.at(name) : "") + ")");
  o << "\n  K_T/K_nc = " << fmt(g.kt_knc) << (g.clamped_kt ? " (clamped)" : "");
  if (e.strengths) o << ", R_T/R_n = " << fmt(g.rt_rn) << (g.clamped_rt ? " (clamped)" : "");
  o << "; the law's other parameters at its defaults\n";
  return o.str();
}

}  // namespace demlab
