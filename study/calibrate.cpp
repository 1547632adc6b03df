#include "study/calibrate.hpp"
#include "engine/laws/registry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/error.hpp"
#include "study/format.hpp"
#include "engine/core/version.hpp"
#include "engine/io/run_file.hpp"
#include "materials/material_write.hpp"
#include "reports/extract.hpp"
#include "reports/gnuplot.hpp"
#include "study/jobs.hpp"
#include "study/micro_groups.hpp"
#include "study/relation_table.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

constexpr double kMaxStep = 0.6931471805599453;  // log(2): no group moves by more than ×2 per iteration
constexpr double kKtMin = 1e-3, kKtMax = 10.0, kRtMin = 0.05, kRtMax = 50.0;

std::string fmt(double v, int digits = 4) { return format_g(v, digits); }

std::string source_dir() {
#ifdef DEMLAB_SOURCE_DIR
  return DEMLAB_SOURCE_DIR;
#else
  return ".";
#endif
}

// One secant root search on f(x) with a prior slope for the first step.
// At a few hundred particles one virtual test is noisy, so a measured slope
// is trusted only within reason: at least a quarter of the prior's
// magnitude (a flat-looking pair of noisy points would send the next step
// far off), and of the prior's sign where physics fixes it (ν falls as
// K_T/K_nc rises, eq. 107); σc/σt is not monotone in R_T/R_n over its whole
// range, so there the measured sign stands.
struct Secant {
  double prior_slope;
  bool sign_known;
  std::vector<std::pair<double, double>> history;  // (x, f)

  double next(double x, double f, double lo, double hi) {
    history.emplace_back(x, f);
    double slope = prior_slope;
    if (history.size() >= 2) {
      const auto& [x0, f0] = history[history.size() - 2];
      const double s = (f - f0) / (x - x0);
      const bool sign_ok = !sign_known || s * prior_slope > 0;
      if (std::isfinite(s) && sign_ok) slope = std::copysign(std::max(std::abs(s), 0.25 * std::abs(prior_slope)), s);
    }
    const double step = std::clamp(-f / slope, -kMaxStep, kMaxStep);
    return std::clamp(x + step, lo, hi);
  }
};

struct Runner {
  const MaterialFile& material;
  const CalibrationOptions& o;
  std::string dir;
  int tests = 0;

  // The compression and tension runs of one parameter set on every packing
  // seed, all at once (o.jobs at a time); one Macro per seed.
  std::vector<Macro> run(const LawParams& params, const std::string& tag) {
    MaterialFile m = material;
    m.name = material.name + "_" + tag;
    (o.dim == 3 ? m.params_3d : m.params) = params;
    const std::string mat = (fs::path(dir) / "materials" / (tag + ".json")).string();
    write_material_file(mat, m);
    std::vector<Macro> out(o.seeds);
    std::vector<Job> jobs;
    const std::string exe = o.demlab_exe.empty() ? self_executable() : o.demlab_exe;
    for (int s = 0; s < o.seeds; ++s) {
      const std::string stem = (fs::path(dir) / "runs" / (tag + "_seed" + std::to_string(o.seed + s))).string();
      out[s].compression_run = stem + "_compression.h5";
      out[s].tension_run = stem + "_tension.h5";
      for (const std::string* run : {&out[s].compression_run, &out[s].tension_run}) {
        Job j;
        const std::string& protocol = run == &out[s].compression_run ? o.compression_protocol : o.tension_protocol;
        j.argv = {exe, "run", protocol, "--material", mat, "--seed", std::to_string(o.seed + s), "--out", *run};
        for (const auto& [k, v] : o.set) {
          j.argv.push_back("--set");
          j.argv.push_back(k + "=" + v);
        }
        j.log_path = *run + ".log";
        jobs.push_back(j);
      }
    }
    const auto results = run_jobs(jobs, std::max(1, o.jobs));
    tests += static_cast<int>(jobs.size());
    for (int s = 0; s < o.seeds; ++s) collect(out[s], results, jobs, 2 * s);
    return out;
  }

  static void collect(Macro& out, const std::vector<JobResult>& results, const std::vector<Job>& jobs, size_t first) {
    try {
      for (size_t k = first; k < first + 2; ++k)
        if (results[k].exit_code != 0)
          input_error("virtual test failed (exit ", results[k].exit_code, "), see ", jobs[k].log_path);
      const RunProperties c = extract(read_run_file(out.compression_run));
      const RunProperties t = extract(read_run_file(out.tension_run));
      out.E = c.E;
      out.nu = c.nu;
      out.sigma_c = c.peak_stress;
      out.sigma_t = t.peak_stress;
      out.E_tension = t.E;
      out.ok = out.E > 0 && out.sigma_c > 0 && out.sigma_t > 0;
      if (!out.ok) out.error = "non-positive modulus or strength";
    } catch (const std::exception& e) {
      out.ok = false;
      out.error = e.what();
    }
  }
};

// The mean over the seeds; not ok (with the first error) if any seed failed.
Macro mean_of(const std::vector<Macro>& runs) {
  Macro m;
  m.ok = true;
  for (const Macro& r : runs) {
    if (!r.ok) {
      m.ok = false;
      m.error = r.error;
      return m;
    }
    const double w = 1.0 / runs.size();
    m.E += w * r.E, m.nu += w * r.nu, m.sigma_c += w * r.sigma_c, m.sigma_t += w * r.sigma_t;
    m.E_tension += w * r.E_tension;
  }
  return m;
}

double need_positive(double v, const char* what, const MaterialFile& m) {
  if (!(v > 0) || !std::isfinite(v))
    input_error("material '", m.name, "' (", m.file, "): macro.", what, " = ", v, ", expected a finite value > 0");
  return v;
}

// After the search had to stop: each target still out of tolerance, with
// the closest value any successful iteration reached.
void name_unreached(CalibrationResult& res, const MacroTargets& t, const CalibrationOptions& o, const std::string& why) {
  struct Target {
    const char* key;
    double target;
    double Macro::*value;
    bool relative;
    double tol;
  };
  const Target targets[] = {{"E", t.E, &Macro::E, true, o.tol_E},
                            {"nu", t.nu, &Macro::nu, false, o.tol_nu},
                            {"sigma_c", t.sigma_c, &Macro::sigma_c, true, o.tol_sigma},
                            {"sigma_t", t.sigma_t, &Macro::sigma_t, true, o.tol_sigma}};
  for (const Target& k : targets) {
    auto miss = [&](double v) { return k.relative ? std::abs(v / k.target - 1) : std::abs(v - k.target); };
    bool any = false;
    double best = 0.0;
    for (const CalibrationStep& s : res.steps)
      if (s.measured.ok && (!any || miss(s.measured.*k.value) < miss(best))) {
        best = s.measured.*k.value;
        any = true;
      }
    if (any && miss(best) > k.tol)
      res.messages.push_back("target " + std::string(k.key) + " = " + fmt(k.target) +
                             " is outside what the model reaches on this specimen: closest reachable " + k.key + " = " +
                             fmt(best) + " (" + why + ")");
  }
}

}  // namespace

CalibrationResult calibrate(const MaterialFile& material, const CalibrationOptions& o_in) {
  CalibrationOptions o = o_in;
  if (o.dim != 2 && o.dim != 3) input_error("--dim = ", o.dim, ", expected 2 or 3");
  if (material.law != "cimne_bonded")
    input_error("material '", material.name, "': calibration needs law cimne_bonded, got '", material.law, "'");
  const MacroTargets& t = material.macro;
  need_positive(t.E, "E", material);
  need_positive(t.sigma_c, "sigma_c", material);
  need_positive(t.sigma_t, "sigma_t", material);
  if (!(t.nu > -1.0 && t.nu < 0.5))
    input_error("material '", material.name, "': macro.nu = ", t.nu, ", expected in (-1, 0.5)");
  if (!(t.sigma_t < t.sigma_c))
    input_error("material '", material.name, "': macro.sigma_t = ", t.sigma_t, " Pa is not below sigma_c = ", t.sigma_c,
                " Pa; bonded DEM reproduces brittle materials with σt < σc");
  if (o.seeds < 1) input_error("--seeds = ", o.seeds, ", expected >= 1");
  if (o.max_tests < 2 * o.seeds)
    input_error("--max-tests = ", o.max_tests, ", expected >= ", 2 * o.seeds, " (one compression and one tension per seed)");
  const std::string dimtag = std::to_string(o.dim) + "d";
  if (o.compression_protocol.empty())
    o.compression_protocol = source_dir() + "/tests_lab/uniaxial_compression_" + dimtag + ".lua";
  if (o.tension_protocol.empty()) o.tension_protocol = source_dir() + "/tests_lab/uniaxial_tension_" + dimtag + ".lua";
  for (const auto& p : {o.compression_protocol, o.tension_protocol})
    if (!fs::exists(p)) input_error("calibration protocol '", p, "' does not exist");

  CalibrationResult res;
  res.report_dir = o.out_dir.empty() ? material.name + "_calibration_" + dimtag : o.out_dir;
  for (const char* sub : {"materials", "runs"}) fs::create_directories(fs::path(res.report_dir) / sub);
  const auto start = std::chrono::steady_clock::now();
  Runner runner{material, o, res.report_dir};

  LawParams p = o.dim == 3 && !material.params_3d.empty() ? material.params_3d : material.params;
  if (o.dim == 3 && material.params_3d.empty())
    input_error("material '", material.name, "' has no params_3d: give a 3D first guess to calibrate in 3D");
  for (const char* k : {"knc", "knt", "kt", "rn", "rt"})
    if (!p.count(k) || !(p.at(k) > 0)) input_error("material '", material.name, "': first guess lacks a positive '", k, "'");
  const double R = material.reference_radius;
  const double knc_knt = p.at("knc") / p.at("knt");
  const double ratio_target = std::log(t.sigma_c / t.sigma_t);
  Secant nu_search{-0.08, true, {}};        // dν/d ln(K_T/K_nc): ν falls with K_T/K_nc (eq. 107)
  Secant ratio_search{0.5, false, {}};       // d ln(σc/σt)/d ln(R_T/R_n): stronger shear bonds raise σc
  auto say = [&](const std::string& s) {
    if (!o.quiet) std::cerr << s << "\n";
  };
  const std::string table_path = o.relation_table == "auto" ? shipped_relation_table(o.dim) : o.relation_table;
  if (!table_path.empty()) {
    const RelationTable table = load_relation_table(table_path, R, material.law);
    const FirstGuess guess = first_guess(table, material, p);
    p = guess.params;
    nu_search.prior_slope = table.a[1];
    ratio_search.prior_slope = table.c[1];
    res.first_guess = table_path;
    say("first guess from the relation table " + table_path + " (" + std::to_string(table.rows) + " samples): K_T/K_nc = " +
        fmt(guess.kt_knc) + (guess.clamped_kt ? " (at the table's edge)" : "") + ", R_T/R_n = " + fmt(guess.rt_rn) +
        (guess.clamped_rt ? " (at the table's edge)" : ""));
  } else {
    res.first_guess = material.file.empty() ? "the material's parameters" : material.file;
  }
  const bool has_Et = std::isfinite(t.E_tension) && t.E_tension > 0;

  // A target found out of reach freezes its group at the bound; the others go on.
  bool nu_frozen = false, ratio_frozen = false, failed = false;
  auto within = [&](const Macro& m) {
    return m.ok && std::abs(m.E / t.E - 1) <= o.tol_E && (nu_frozen || std::abs(m.nu - t.nu) <= o.tol_nu) &&
           (ratio_frozen || std::abs(m.sigma_c / t.sigma_c - 1) <= o.tol_sigma) &&
           std::abs(m.sigma_t / t.sigma_t - 1) <= o.tol_sigma &&
           (!has_Et || std::abs(m.E_tension / t.E_tension - 1) <= o.tol_E);
  };
  say("calibrating '" + material.name + "' in " + dimtag + ": targets E = " + fmt(t.E) + " Pa, nu = " + fmt(t.nu) +
      ", sigma_c = " + fmt(t.sigma_c) + " Pa, sigma_t = " + fmt(t.sigma_t) + " Pa; each iteration on " +
      std::to_string(o.seeds) + " packing seed(s), their mean matched");
  say(" it      knc        kt/knc   rt/rn    rn          E [Pa]      nu      sigma_c     sigma_t    tests");
  const int per_iteration = 2 * o.seeds;
  for (int it = 0; runner.tests + per_iteration <= o.max_tests; ++it) {
    CalibrationStep step{it, p, {}, runner.run(p, "it" + std::to_string(it))};
    step.measured = mean_of(step.seeds);
    const Macro& m = step.measured;
    res.steps.push_back(step);
    const auto g = micro_groups_of(law_schema(material.law), p, R);
    char line[256];
    std::snprintf(line, sizeof line, "%3d  %10.4g  %7.4f  %7.4f  %10.4g  %10.4g  %6.4f  %10.4g  %10.4g  %3d", it, p.at("knc"),
                  g.at("kt_knc"), g.at("rt_rn"), p.at("rn"), m.E, m.nu, m.sigma_c, m.sigma_t, runner.tests);
    say(line);
    if (!m.ok) {
      failed = true;
      res.messages.push_back("iteration " + std::to_string(it) + ": the virtual tests gave no result: " + m.error);
      name_unreached(res, t, o, "the step to K_T/K_nc = " + fmt(g.at("kt_knc")) + ", R_T/R_n = " + fmt(g.at("rt_rn")) +
                                    " left what the protocol accepts");
      break;
    }
    if (within(m)) {
      res.converged = !nu_frozen && !ratio_frozen;
      break;
    }
    // The similarity steps, exact for E and the strengths' scale.
    const double knc = p.at("knc") * t.E / m.E;
    const double rn = p.at("rn") * t.sigma_t / m.sigma_t;
    const double x = std::log(g.at("kt_knc")), y = std::log(g.at("rt_rn"));
    double x_new = x, y_new = y;
    if (!nu_frozen) {
      x_new = nu_search.next(x, m.nu - t.nu, std::log(kKtMin), std::log(kKtMax));
      if (x_new == x && std::abs(m.nu - t.nu) > o.tol_nu) {
        res.messages.push_back("target nu = " + fmt(t.nu) + " is outside what the model reaches on this specimen: closest reachable nu = " +
                               fmt(m.nu) + " (K_T/K_nc at its bound " + fmt(std::exp(x)) + "); the other targets go on");
        nu_frozen = true;
      }
    }
    if (!ratio_frozen) {
      y_new = ratio_search.next(y, std::log(m.sigma_c / m.sigma_t) - ratio_target, std::log(kRtMin), std::log(kRtMax));
      // σc/σt plateaus in R_T/R_n: three steps without getting 10 % closer mean it no longer responds.
      const auto& h = ratio_search.history;
      bool stalled = false;
      if (h.size() >= 4) {
        double before = 1e300, recent = 1e300;
        for (size_t k = 0; k + 3 < h.size(); ++k) before = std::min(before, std::abs(h[k].second));
        for (size_t k = h.size() - 3; k < h.size(); ++k) recent = std::min(recent, std::abs(h[k].second));
        stalled = recent > 0.9 * before;
      }
      auto closest_ratio = [&] {
        double best = m.sigma_c / m.sigma_t;
        for (const auto& st : res.steps)
          if (st.measured.ok && std::abs(std::log(st.measured.sigma_c / st.measured.sigma_t) - ratio_target) <
                                    std::abs(std::log(best) - ratio_target))
            best = st.measured.sigma_c / st.measured.sigma_t;
        return best;
      };
      if ((y_new == y || stalled) && std::abs(m.sigma_c / t.sigma_c - 1) > o.tol_sigma) {
        res.messages.push_back("target sigma_c/sigma_t = " + fmt(t.sigma_c / t.sigma_t) +
                               " is outside what the model reaches: closest reachable ratio = " + fmt(closest_ratio()) +
                               (y_new == y ? " (R_T/R_n at its bound " + fmt(std::exp(y)) + ")"
                                         : " (it no longer responds to R_T/R_n: three steps, no closer)") +
                             "; sigma_c is left out, the other targets go on");
        ratio_frozen = true;
      }
    }
    p["knc"] = knc;
    p["kt"] = std::exp(x_new) * knc;
    p["knt"] = has_Et ? p.at("knt") * (knc / step.params.at("knc")) * t.E_tension / m.E_tension : knc / knc_knt;
    p["rn"] = rn;
    p["rt"] = std::exp(y_new) * rn;
  }
  const bool reachable_met = !res.steps.empty() && within(res.steps.back().measured);
  if (!reachable_met && !failed)
    res.messages.push_back("the budget of " + std::to_string(o.max_tests) + " virtual tests was spent before every " +
                           (nu_frozen || ratio_frozen ? "reachable " : "") + "target was within tolerance");

  // The best iterate, by the worst normalised error over the targets still in reach.
  const CalibrationStep* best = nullptr;
  double best_score = 1e300;
  for (const auto& s : res.steps) {
    if (!s.measured.ok) continue;
    const Macro& m = s.measured;
    double score = std::max(std::abs(m.E / t.E - 1) / o.tol_E, std::abs(m.sigma_t / t.sigma_t - 1) / o.tol_sigma);
    if (!nu_frozen) score = std::max(score, std::abs(m.nu - t.nu) / o.tol_nu);
    if (!ratio_frozen) score = std::max(score, std::abs(m.sigma_c / t.sigma_c - 1) / o.tol_sigma);
    if (score <= best_score) {
      best_score = score;
      best = &s;
    }
  }
  if (!best) {
    res.virtual_tests = runner.tests;
    simulation_error("calibration of '", material.name, "': no virtual test gave a result; ",
                     res.messages.empty() ? "" : res.messages.back());
  }
  const LawParams final_params = best->params;
  res.final_runs = best->seeds;
  res.virtual_tests = runner.tests;

  auto stats = [&](auto get, const char* key, double target, bool relative, double tol) {
    std::vector<double> v;
    for (const Macro& m : res.final_runs)
      if (m.ok) v.push_back(get(m));
    TargetResult r{key, target, 0, 0, 0, tol, false};
    if (v.empty()) return r;
    for (double x : v) r.mean += x / v.size();
    for (double x : v) r.sd += (x - r.mean) * (x - r.mean);
    r.sd = v.size() > 1 ? std::sqrt(r.sd / (v.size() - 1)) : 0.0;
    r.error = relative ? r.mean / target - 1 : r.mean - target;
    r.within = std::abs(r.error) <= tol;
    return r;
  };
  res.targets = {stats([](const Macro& m) { return m.E; }, "E", t.E, true, o.tol_E),
                 stats([](const Macro& m) { return m.nu; }, "nu", t.nu, false, o.tol_nu),
                 stats([](const Macro& m) { return m.sigma_c; }, "sigma_c", t.sigma_c, true, o.tol_sigma),
                 stats([](const Macro& m) { return m.sigma_t; }, "sigma_t", t.sigma_t, true, o.tol_sigma)};
  if (has_Et) res.targets.push_back(stats([](const Macro& m) { return m.E_tension; }, "E_tension", t.E_tension, true, o.tol_E));

  res.calibrated = material;
  res.calibrated.name = material.name + "_calibrated_" + dimtag;
  (o.dim == 3 ? res.calibrated.params_3d : res.calibrated.params) = final_params;
  std::ostringstream notes;
  notes << "calibrated by demlab " << kVersion << " (" << kGitRevision << ") in " << dimtag << " with "
        << runner.tests << " virtual tests; packing seeds " << o.seed << ".." << o.seed + o.seeds - 1 << "; achieved";
  for (const auto& r : res.targets) notes << " " << r.key << " = " << fmt(r.mean) << " ± " << fmt(r.sd, 2);
  res.calibrated.notes = notes.str();
  res.material_path = (fs::path(res.report_dir) / (res.calibrated.name + ".json")).string();
  write_material_file(res.material_path, res.calibrated);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace demlab
