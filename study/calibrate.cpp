#include "study/calibrate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/data_dir.hpp"
#include "engine/core/error.hpp"
#include "study/format.hpp"
#include "engine/core/version.hpp"
#include "engine/io/run_file.hpp"
#include "engine/laws/registry.hpp"
#include "materials/material_write.hpp"
#include "reports/envelope.hpp"
#include "reports/extract.hpp"
#include "reports/gnuplot.hpp"
#include "study/jobs.hpp"
#include "study/calibration_names.hpp"
#include "study/micro_groups.hpp"
#include "study/relation_table.hpp"
#include "study/strength_model.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

constexpr double kMaxStep = 0.6931471805599453;  // log(2): no group moves by more than ×2 per iteration
constexpr double kKtMin = 1e-3, kKtMax = 10.0, kRtMin = 0.05, kRtMax = 50.0;
constexpr double kMuMin = 0.05, kMuMax = 5.0;
// ν at or above ½ is no elastic Poisson's ratio of an isotropic solid (in 2D
// the plane-strain ν = ν′/(1 + ν′) reaches it only at ν′ = 1): see inelastic_step.
constexpr double kElasticNuBound = 0.5;
// The ratio search then stays this far (ln 1.25) below the lowest R_T/R_n that read so.
constexpr double kInelasticMargin = 0.22314355131420976;
// Added to an inelastic iterate's score in choose(): beyond any error/tolerance an elastic one can have.
constexpr double kInelasticRank = 1e12;
constexpr double kRadToDeg = 180.0 / M_PI;
// The secant searches' prior slopes without a table: dν/d ln(K_T/K_nc) (ν falls
// with K_T/K_nc, eq. 107) and d ln(σc/σt)/d ln(R_T/R_n) (stronger shear bonds raise σc).
constexpr double kNuPriorSlope = -0.08, kRatioPriorSlope = 0.5;

std::string fmt(double v, int digits = 4) { return format_g(v, digits); }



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

// The protocol file of one test (options resolved by check_calibration).
const std::string& protocol_of(const CalibrationOptions& o, VirtualTest t) {
  switch (t) {
    case VirtualTest::compression: return o.compression_protocol;
    case VirtualTest::tension: return o.tension_protocol;
    case VirtualTest::brazilian: return o.brazilian_protocol;
    case VirtualTest::confined: return o.confined_protocol;
  }
  return o.compression_protocol;
}

// With the strength extension (moment-carrying bonds) the Brazilian strength
// falls with the disc's size in particle diameters toward the direct σt
// (bench/RESULTS.md, "The Brazilian disc's size": 3.2 σt on the protocol's
// 22-diameter disc, 1.16 at 66), where the plain law's hardly moves; a lab's
// disc is some 50 grains across. So in 2D such a calibration's Brazilian test
// on the shipped protocol is on 4,500 discs (D/d ≈ 66, minutes a run) unless
// a --set gives the size. In 3D that disc would be some 40,000 spheres; the
// protocol's stays (and is warned of). virtual_test_sets applies it.
constexpr int kLabBrazilianDiscs2D = 4500;

// The virtual tests through `demlab run`: the given tests of one parameter
// set on every packing seed, all at once (o.jobs at a time), one Macro per
// seed, a progress line per finished run.
struct Runner {
  const MaterialFile& material;
  const CalibrationOptions& o;
  std::string dir;

  std::vector<Macro> operator()(const LawParams& params, const std::string& tag,
                                const std::vector<VirtualTest>& tests) const {
    MaterialFile m = material;
    m.name = material.name + "_" + tag;
    (o.dim == 3 ? m.params_3d : m.params) = params;
    const std::string mat = (fs::path(dir) / "materials" / (tag + ".json")).string();
    write_material_file(mat, m);
    std::vector<Macro> out(o.seeds);
    std::vector<Job> jobs;
    std::vector<std::string> what;  // "seed 2 tension", for the progress lines
    const std::string exe = o.demlab_exe.empty() ? self_executable() : o.demlab_exe;
    for (int s = 0; s < o.seeds; ++s) {
      const std::string seed = std::to_string(o.seed + s);
      const std::string stem = (fs::path(dir) / "runs" / (tag + "_seed" + seed)).string();
      for (size_t k = 0; k < tests.size(); ++k) {
        const std::string name = test_name(tests[k]);
        std::string& run = run_of(out[s], tests[k]);
        run = stem + "_" + name + ".h5";
        Job j;
        j.argv = {exe, "run", protocol_of(o, tests[k]), "--material", mat, "--seed", seed, "--out", run};
        // every iteration tests another material on the same packings: compact each seed once
        const std::map<std::string, std::string> sets = virtual_test_sets(o, material.law, params, tests[k]);
        if (!sets.count("packing_cache"))
          j.argv.insert(j.argv.end(), {"--set", "packing_cache=" + (fs::path(dir) / "packings").string()});
        for (const auto& [key, v] : sets) {
          j.argv.push_back("--set");
          j.argv.push_back(key + "=" + v);
        }
        if (tests[k] == VirtualTest::confined)
          j.argv.insert(j.argv.end(), {"--set", "confinement_ratio=" + format_g(o.confinement_ratio, 17)});
        j.log_path = run + ".log";
        j.lock_path = run + ".lock";
        jobs.push_back(j);
        what.push_back("seed " + seed + " " + name);
      }
    }
    // Every seed's first test before any seed's second: the first makes the
    // seed's packing, the others load it, and two tests running at once
    // never compact the same seed.
    std::vector<size_t> order;  // queue position -> index in jobs
    for (size_t k = 0; k < tests.size(); ++k)
      for (int s = 0; s < o.seeds; ++s) order.push_back(tests.size() * s + k);
    std::vector<Job> queue;
    for (size_t i : order) queue.push_back(jobs[i]);
    const auto start = std::chrono::steady_clock::now();
    int done = 0;
    const auto queued = run_jobs(queue, std::max(1, o.jobs), [&](const JobResult& r) {
      ++done;
      if (o.quiet) return;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cerr << iteration_progress(done, static_cast<int>(jobs.size()),
                                      what[order[r.index]] + (r.exit_code == 0 ? "" : " FAILED"), r.seconds, elapsed)
                << "\n";
    });
    std::vector<JobResult> results(jobs.size());
    for (size_t q = 0; q < order.size(); ++q) {
      results[order[q]] = queued[q];
      results[order[q]].index = static_cast<int>(order[q]);
    }
    for (int s = 0; s < o.seeds; ++s) collect(out[s], results, jobs, tests, tests.size() * s);
    return out;
  }

  static std::string& run_of(Macro& m, VirtualTest t) {
    switch (t) {
      case VirtualTest::compression: return m.compression_run;
      case VirtualTest::tension: return m.tension_run;
      case VirtualTest::brazilian: return m.brazilian_run;
      case VirtualTest::confined: return m.confined_run;
    }
    return m.compression_run;
  }

  // The confined peak and the envelope through it and the uniaxial peak.
  static void collect_confined(Macro& out) {
    const RunRecord run = read_run_file(out.confined_run);
    out.sigma_1_confined = extract(run).peak_stress;
    out.sigma_3_confined = run.meta_or_nan("confinement");
    out.friction_angle = kRadToDeg * mohr_coulomb_phi_two_point(out.sigma_c, out.sigma_3_confined, out.sigma_1_confined);
    out.hoek_brown_mi = hoek_brown_mi_two_point(out.sigma_c, out.sigma_3_confined, out.sigma_1_confined);
  }

  // The line a failed run's log gives its reason on ("protocol failed: ..."), or "".
  static std::string failure_reason(const std::string& log_path) {
    std::ifstream in(log_path);
    std::string line, reason;
    while (std::getline(in, line))
      if (const size_t at = line.find("protocol failed: "); at != std::string::npos) reason = line.substr(at + 17);
    return reason;
  }

  // One seed's Macro from its jobs first .. first + tests.size() (tests in job order).
  static void collect(Macro& out, const std::vector<JobResult>& results, const std::vector<Job>& jobs,
                      const std::vector<VirtualTest>& tests, size_t first) {
    const size_t count = tests.size();
    try {
      bool confined_failed = false;
      for (size_t k = first; k < first + count; ++k)
        if (results[k].locked) {
          input_error("virtual test not started: process ", results[k].locker_pid, " is still writing it (",
                      jobs[k].lock_path, "; another calibration into the same folder?)");
        } else if (results[k].exit_code != 0 && tests[k - first] == VirtualTest::confined) {
          const std::string reason = failure_reason(jobs[k].log_path);
          out.confined_error = "the confined test failed (exit " + std::to_string(results[k].exit_code) + ")" +
                               (reason.empty() ? "" : ": " + reason) + ", see " + jobs[k].log_path;
          confined_failed = true;
        } else if (results[k].exit_code != 0) {
          input_error("virtual test failed (exit ", results[k].exit_code, "), see ", jobs[k].log_path);
        }
      if (!out.compression_run.empty()) {
        const RunProperties c = extract(read_run_file(out.compression_run));
        out.E = c.E;
        out.nu = c.nu;
        out.sigma_c = c.peak_stress;
      }
      if (!out.tension_run.empty()) {
        const RunProperties t = extract(read_run_file(out.tension_run));
        out.sigma_t = t.peak_stress;
        out.E_tension = t.E;
      }
      // σt,BTS = 2 F_max/(π D t) as the protocol records it (lua/demlab/brazilian.lua)
      out.sigma_t_brazilian =
          out.brazilian_run.empty() ? NAN : read_run_file(out.brazilian_run).meta_or_nan("sigma_t_bts");
      if (!out.confined_run.empty() && !confined_failed) collect_confined(out);
      if (confined_failed || out.confined_run.empty()) out.friction_angle = out.hoek_brown_mi = NAN;  // not measured
      out.ok = (out.compression_run.empty() || (out.E > 0 && out.sigma_c > 0)) && (out.tension_run.empty() || out.sigma_t > 0) &&
               (out.brazilian_run.empty() || out.sigma_t_brazilian > 0);
      if (!out.ok) out.error = "non-positive modulus or strength";
      if (out.ok && !out.confined_run.empty() && !confined_failed &&
          !(std::isfinite(out.friction_angle) && std::isfinite(out.hoek_brown_mi)))
        out.confined_error = "the confined peak sigma_1 = " + fmt(out.sigma_1_confined) + " Pa at sigma_3 = " +
                             fmt(out.sigma_3_confined) + " Pa and sigma_c = " + fmt(out.sigma_c) +
                             " Pa admit no envelope (sigma_1 - sigma_3 below sigma_c), see " + out.confined_run;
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
    m.sigma_t_brazilian += w * r.sigma_t_brazilian;
    m.sigma_1_confined += w * r.sigma_1_confined, m.sigma_3_confined += w * r.sigma_3_confined;
    m.friction_angle += w * r.friction_angle, m.hoek_brown_mi += w * r.hoek_brown_mi;
    if (m.confined_error.empty()) m.confined_error = r.confined_error;
  }
  return m;
}

double need_positive(double v, const char* what, const MaterialFile& m) {
  if (!(v > 0) || !std::isfinite(v))
    input_error("material '", m.name, "' (", m.file, "): macro.", what, " = ", v, ", expected a finite value > 0");
  return v;
}

// A friction target: friction_angle (an absolute tolerance, in degrees) or
// hoek_brown_mi (relative). The secant on ln μ works on φ − φ_target, or on
// ln(m_i/m_i,target) (m_i spans an order of magnitude over rock types), its
// prior slope measured on the calibrated 2D granite: μ 0.5 → 1.0 moved φ
// 35.7° → 46.9° and m_i 6.24 → 9.25 (bench/RESULTS.md).
struct FrictionTarget {
  const char* key = nullptr;  // nullptr: the material gives neither
  double Macro::*value = nullptr;
  double target = 0, tol = 0;
  bool relative = false;

  explicit operator bool() const { return key != nullptr; }
  double miss(double v) const { return relative ? std::abs(v / target - 1) : std::abs(v - target); }
  double f(double v) const { return relative ? std::log(v / target) : v - target; }
  double prior_slope() const { return relative ? 0.57 : 16.2; }
};

// The primary friction target (friction_angle when given), or the other
// one, reported beside it when both are given; empty when there is none.
FrictionTarget friction_target(const MacroTargets& t, const CalibrationOptions& o, bool primary) {
  const bool phi = std::isfinite(t.friction_angle), mi = std::isfinite(t.hoek_brown_mi);
  const FrictionTarget by_phi{"friction_angle", &Macro::friction_angle, t.friction_angle, o.tol_phi, false};
  const FrictionTarget by_mi{"hoek_brown_mi", &Macro::hoek_brown_mi, t.hoek_brown_mi, o.tol_mi, true};
  if (primary) return phi ? by_phi : mi ? by_mi : FrictionTarget{};
  return phi && mi ? by_mi : FrictionTarget{};
}

// After the search had to stop: each target still out of tolerance, with
// the closest value any successful iteration reached.
void name_unreached(CalibrationResult& res, const MacroTargets& t, const CalibrationOptions& o, const std::string& why,
                    double Macro::*tensile) {
  struct Target {
    const char* key;
    double target;
    double Macro::*value;
    bool relative;
    double tol;
  };
  std::vector<Target> targets = {{"E", t.E, &Macro::E, true, o.tol_E},
                                 {"nu", t.nu, &Macro::nu, false, o.tol_nu},
                                 {"sigma_c", t.sigma_c, &Macro::sigma_c, true, o.tol_sigma},
                                 {t.tensile_key(), t.tensile_strength(), tensile, true, o.tol_sigma}};
  if (const FrictionTarget f = friction_target(t, o, true)) targets.push_back({f.key, f.target, f.value, f.relative, f.tol});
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

std::string report_dir_of(const MaterialFile& material, const CalibrationOptions& o) {
  return o.out_dir.empty() ? material.name + "_calibration_" + std::to_string(o.dim) + "d" : o.out_dir;
}

// Two parameter sets the same to this relative precision give the same
// virtual tests (a seed's packing depends on the seed and the targets only).
constexpr double kSameParams = 1e-3;

bool same_params(const LawParams& a, const LawParams& b) {
  if (a.size() != b.size()) return false;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end() || std::abs(it->second - v) > kSameParams * std::max(std::abs(v), std::abs(it->second))) return false;
  }
  return true;
}

// One calibration, its stages in the order they run: first_guess (the
// parameters to start from and the secant priors), iterate (the similarity
// and secant steps until no target can improve or the budget is spent),
// choose (the best iterate) and report (its statistics over the seeds and
// the calibrated material file). The state the stages share lives here.
class Calibration {
 public:
  Calibration(const MaterialFile& material, const CalibrationOptions& o, const VirtualTests& tests)
      : material_(material), o_(o), t_(material.macro), dimtag_(std::to_string(o.dim) + "d"),
        n_(calibration_names(material.law)), start_(std::chrono::steady_clock::now()), tests_(tests) {
    res_.report_dir = report_dir_of(material, o);
    has_Et_ = std::isfinite(t_.E_tension) && t_.E_tension > 0;
    tests_per_seed_ = static_cast<int>(calibration_tests(t_, false).size());
    reported_tests_ = calibration_tests(t_, true);
    has_bts_ = std::isfinite(t_.sigma_t_brazilian);
    // The primary tensile target steps R_n; with both given the Brazilian one is reported beside it.
    tensile_ = std::isfinite(t_.sigma_t) ? &Macro::sigma_t : &Macro::sigma_t_brazilian;
    res_.tensile_primary = t_.tensile_key();
    friction_ = friction_target(t_, o_, true);
    friction_other_ = friction_target(t_, o_, false);
    if (friction_) {
      res_.friction_primary = friction_.key;
      mu_ = law_schema(material_.law).need_role(ParamRole::friction, "the friction targets").name;
      res_.friction_parameter = mu_;
      friction_search_.prior_slope = friction_.prior_slope();
    }
  }

  CalibrationResult run() {
    first_guess();
    for (const char* sub : {"materials", "runs"}) fs::create_directories(fs::path(res_.report_dir) / sub);
    iterate();
    CalibrationStep& best = choose();
    measure_reported(best);
    warn_small_brazilian_disc(best);
    report(best);
    return std::move(res_);
  }

 private:
  void say(const std::string& s) const {
    if (!o_.quiet) std::cerr << s << "\n";
  }

  // The model (plain law or its strength extension), then the material's own
  // parameters or the shipped (or given) relation table's inversion of the targets.
  void first_guess() {
    choose_model();
    knc_knt_ = p_.at(n_.knc) / p_.at(n_.knt);
    const std::string table_path = relation_table_path(o_.relation_table, o_.dim, model_extended_);
    if (table_path.empty()) {
      res_.first_guess = material_.file.empty() ? "the material's parameters" : material_.file;
      return;
    }
    const RelationTable table = load_relation_table(table_path, material_.reference_radius, material_.law);
    const FirstGuess guess = demlab::first_guess(table, material_, p_);
    p_ = guess.params;
    // The local slopes of a curved fit, unless flatter than a quarter of the defaults (a
    // vertex or a flat end, where a secant step from them would jump to its bound).
    if (guess.nu_slope < 0.25 * kNuPriorSlope) nu_search_.prior_slope = guess.nu_slope;
    if (std::abs(guess.ratio_slope) > 0.25 * kRatioPriorSlope) ratio_search_.prior_slope = guess.ratio_slope;
    res_.first_guess = table_path;
    say("first guess from the relation table " + table_path + " (" + table.size() + "): K_T/K_nc = " +
        fmt(guess.kt_knc) + (guess.clamped_kt ? " (at the table's edge)" : "") + ", R_T/R_n = " + fmt(guess.rt_rn) +
        (guess.clamped_rt ? " (at the table's edge)" : "") + (guess.clamped_mu ? "; mu beyond the table's, taken at its edge" : "") +
        (guess.clamped_rn ? "; K_nc R/R_n beyond the table's, R_n taken at its edge" : ""));
  }

  // The plain law's reach is read from the shipped plain relation table of
  // the dimension, or of 2D when none ships for it.
  void choose_model() {
    const StrengthReach reach = strength_reach(o_.dim, material_.reference_radius, material_.law);
    const StrengthModel m = choose_strength_model(law_schema(material_.law), o_.dim == 3 ? material_.params_3d : material_.params,
                                                  t_.sigma_c / t_.tensile_strength(), o_.extension, reach, o_.tol_sigma);
    p_ = m.params;
    model_extended_ = m.extended;
    res_.model = m.name;
    res_.model_reason = m.reason;
    say("model: " + m.name + ": " + m.reason);
  }

  // Every target within its tolerance, except those found out of reach.
  bool within(const Macro& m) const {
    return m.ok && std::abs(m.E / t_.E - 1) <= o_.tol_E && (nu_frozen_ || std::abs(m.nu - t_.nu) <= o_.tol_nu) &&
           (ratio_frozen_ || std::abs(m.sigma_c / t_.sigma_c - 1) <= o_.tol_sigma) &&
           std::abs(m.*tensile_ / t_.tensile_strength() - 1) <= o_.tol_sigma &&
           (!has_Et_ || std::abs(m.E_tension / t_.E_tension - 1) <= o_.tol_E) &&
           (!friction_ || friction_frozen_ || friction_.miss(m.*friction_.value) <= friction_.tol);
  }

  void iterate() {
    std::string tensile;
    if (std::isfinite(t_.sigma_t)) tensile += ", sigma_t = " + fmt(t_.sigma_t) + " Pa";
    if (has_bts_) tensile += ", sigma_t_brazilian = " + fmt(t_.sigma_t_brazilian) + " Pa";
    say("calibrating '" + material_.name + "' in " + dimtag_ + ": targets E = " + fmt(t_.E) + " Pa, nu = " + fmt(t_.nu) +
        ", sigma_c = " + fmt(t_.sigma_c) + " Pa" + tensile + "; each iteration on " +
        std::to_string(o_.seeds) + " packing seed(s), their mean matched");
    if (has_bts_)
      say("tensile target stepping R_n: " + res_.tensile_primary +
          (std::isfinite(t_.sigma_t) ? " (the direct one; sigma_t_brazilian is measured on the chosen iteration and "
                                       "reported beside it)"
                                     : " (by the Brazilian test; no direct tension test is run)"));
    if (friction_)
      say("friction target stepping " + mu_ + ": " + friction_.key + " = " + fmt(friction_.target) +
          ", from the uniaxial peak and a confined one at sigma_3 = " + fmt(o_.confinement_ratio) + " x sigma_c = " +
          fmt(o_.confinement_ratio * t_.sigma_c) + " Pa" +
          (friction_other_ ? std::string(" (") + friction_other_.key + " is measured and reported beside it)" : ""));
    say(std::string(" it      knc        kt/knc   rt/rn    rn          E [Pa]      nu      sigma_c     sigma_t   ") +
        (bts_stepped() ? " sigma_t,BTS" : "") + (friction_ ? "    mu    " + friction_column() : "") + " tests");
    const int per_iteration = tests_per_seed_ * o_.seeds;
    // the reported-only tests' run on the chosen iteration is kept in the budget from the start
    const int reserved = static_cast<int>(reported_tests_.size()) * o_.seeds;
    bool stopped = false;
    for (int it = 0; tests_run_ + static_cast<int>(iteration_tests().size()) * o_.seeds + reserved <= o_.max_tests; ++it)
      if (!step(it)) {
        stopped = true;
        break;
      }
    // Stopped by a rule (met, out of reach, noise) the first guess is an
    // answer; stopped by the budget after it alone, it is only a guess.
    res_.iterated = res_.steps.size() > 1 || stopped;
    if (!res_.iterated)
      res_.warnings.push_back("the budget of " + std::to_string(o_.max_tests) +
                              " virtual tests allowed no iteration: only the first guess was measured (" +
                              std::to_string(per_iteration) + " tests), and the file written holds the first guess, "
                              "not calibrated parameters; each iteration costs " + std::to_string(per_iteration) +
                              " tests (" + std::to_string(tests_per_seed_) + " per seed): give --max-tests " +
                              std::to_string(2 * per_iteration) + " or more");
    else if (!stopped && !failed_)
      res_.messages.push_back("the budget of " + std::to_string(o_.max_tests) + " virtual tests was spent before every " +
                              (nu_frozen_ || ratio_frozen_ ? "reachable " : "") + "target was within tolerance");
  }

  // One iteration: the virtual tests of p_, then the next p_. false: stop.
  bool step(int it) {
    const std::vector<VirtualTest> tests = iteration_tests();
    CalibrationStep step{it, p_, {}, tests_(p_, "it" + std::to_string(it), tests)};
    tests_run_ += static_cast<int>(tests.size()) * o_.seeds;
    step.measured = mean_of(step.seeds);
    const Macro& m = step.measured;
    res_.steps.push_back(step);
    if (m.ok && friction_ && !friction_frozen_ && !m.confined_error.empty()) leave_out_friction(it, m.confined_error);
    const double kt_knc = n_.kt_knc(p_), rt_rn = n_.rt_rn(p_);
    char line[256], bts[32] = "", friction[48] = "";
    if (bts_stepped()) std::snprintf(bts, sizeof bts, "  %10.4g", m.sigma_t_brazilian);
    if (friction_) std::snprintf(friction, sizeof friction, "  %6.4f  %7.4g", p_.at(mu_), m.*friction_.value);
    std::snprintf(line, sizeof line, "%3d  %10.4g  %7.4f  %7.4f  %10.4g  %10.4g  %6.4f  %10.4g  %10.4g%s%s  %3d", it,
                  p_.at(n_.knc), kt_knc, rt_rn, p_.at(n_.rn), m.E, m.nu, m.sigma_c, m.sigma_t, bts, friction,
                  tests_run_);
    say(line);
    if (!m.ok) {
      failed_ = true;
      res_.messages.push_back("iteration " + std::to_string(it) + ": the virtual tests gave no result: " + m.error);
      name_unreached(res_, t_, o_, "the step to K_T/K_nc = " + fmt(kt_knc) + ", R_T/R_n = " +
                                       fmt(rt_rn) + " left what the protocol accepts", tensile_);
      return false;
    }
    if (within(m)) {
      res_.converged = !nu_frozen_ && !ratio_frozen_ && !friction_frozen_;
      return false;
    }
    if (const std::string why = within_noise(step); !why.empty()) {
      res_.messages.push_back("stopped after iteration " + std::to_string(it) + ": " + why);
      return false;
    }
    next_parameters(step, std::log(kt_knc), std::log(rt_rn));
    if (within(m)) return false;  // the step found the last missed target out of reach: the rest is met here
    for (const CalibrationStep& done : res_.steps)
      if (same_params(done.params, p_)) {
        res_.messages.push_back("stopped after iteration " + std::to_string(it) + ": the next step would repeat iteration " +
                                std::to_string(done.iteration) + " (every parameter within " + fmt(100 * kSameParams) +
                                " %), whose tests are already measured");
        return false;
      }
    return true;
  }

  // The misses of a measured iterate, each against the standard error of
  // its mean over the seeds (sd/sqrt(seeds), the seeds' own noise): "" when
  // some target still in reach misses by more, else why no step can tell a
  // better parameter set from the packings' scatter. Needs 2 seeds or more.
  std::string within_noise(const CalibrationStep& step) const {
    if (step.seeds.size() < 2) return "";
    struct Miss {
      const char* key;
      double Macro::*value;
      double target;
      bool relative, frozen, used;
      double tol;
    };
    const Miss targets[] = {{"E", &Macro::E, t_.E, true, false, true, o_.tol_E},
                            {"nu", &Macro::nu, t_.nu, false, nu_frozen_, true, o_.tol_nu},
                            {"sigma_c", &Macro::sigma_c, t_.sigma_c, true, ratio_frozen_, true, o_.tol_sigma},
                            {t_.tensile_key(), tensile_, t_.tensile_strength(), true, false, true, o_.tol_sigma},
                            {"E_tension", &Macro::E_tension, t_.E_tension, true, false, has_Et_, o_.tol_E},
                            {friction_.key, friction_.value, friction_.target, friction_.relative, friction_frozen_,
                             static_cast<bool>(friction_), friction_.tol}};
    std::string misses;
    for (const Miss& k : targets) {
      if (!k.used || k.frozen) continue;
      double mean = 0, var = 0;
      const double n = static_cast<double>(step.seeds.size());
      for (const Macro& s : step.seeds) mean += s.*k.value / n;
      for (const Macro& s : step.seeds) var += (s.*k.value - mean) * (s.*k.value - mean) / (n - 1);
      const double scale = k.relative ? k.target : 1.0;
      const double miss = std::abs(mean - k.target) / scale, noise = std::sqrt(var / n) / scale;
      if (miss <= k.tol) continue;
      if (miss > noise) return "";
      misses += std::string(misses.empty() ? "" : ", ") + k.key + " misses by " + fmt(miss, 3) +
                (k.relative ? " (relative)" : "") + ", inside the standard error " + fmt(noise, 3) + " of its mean";
    }
    return misses.empty() ? "" : "every remaining miss is inside the seeds' noise (" + misses + "): a step from here would "
                                 "fit these packings, not the material; more --seeds narrow the noise";
  }

  // The similarity steps, exact for E and the strengths' scale, and the
  // secant steps on x = ln(K_T/K_nc) for ν and y = ln(R_T/R_n) for σc/σt.
  void next_parameters(const CalibrationStep& step, double x, double y) {
    const Macro& m = step.measured;
    const bool elastic = m.nu < kElasticNuBound;
    const double knc = elastic ? p_.at(n_.knc) * t_.E / m.E : p_.at(n_.knc);
    const double rn = p_.at(n_.rn) * t_.tensile_strength() / (m.*tensile_);
    const double x_new = nu_frozen_ || !elastic ? x : nu_step(m, x);
    const double y_new = !elastic ? inelastic_step(m, y) : ratio_frozen_ ? y : ratio_step(m, y);
    p_[n_.knc] = knc;
    p_[n_.kt] = std::exp(x_new) * knc;
    p_[n_.knt] = has_Et_ ? p_.at(n_.knt) * (knc / step.params.at(n_.knc)) * t_.E_tension / m.E_tension : knc / knc_knt_;
    p_[n_.rn] = rn;
    p_[n_.rt] = std::exp(y_new) * rn;
    if (friction_ && !friction_frozen_) p_[mu_] = std::exp(friction_step(m, std::log(step.params.at(mu_))));
  }

  // The contact friction for the friction target; frozen at its bound when out of reach.
  double friction_step(const Macro& m, double log_mu) {
    const double v = m.*friction_.value;
    const double next = friction_search_.next(log_mu, friction_.f(v), std::log(kMuMin), std::log(kMuMax));
    if (next == log_mu && friction_.miss(v) > friction_.tol) {
      res_.messages.push_back("target " + std::string(friction_.key) + " = " + fmt(friction_.target) +
                              " is outside what the model reaches on this specimen: closest reachable " +
                              friction_.key + " = " + fmt(v) + " (" + mu_ + " at its bound " + fmt(std::exp(log_mu)) +
                              "); the other targets go on");
      friction_frozen_ = true;
    }
    return next;
  }

  std::string friction_column() const { return friction_.relative ? "m_i" : "phi [deg]"; }

  // A target found out of reach freezes its group at the bound; the others go on.
  double nu_step(const Macro& m, double x) {
    const double x_new = nu_search_.next(x, m.nu - t_.nu, std::log(kKtMin), std::log(kKtMax));
    if (x_new == x && std::abs(m.nu - t_.nu) > o_.tol_nu) {
      res_.messages.push_back("target nu = " + fmt(t_.nu) +
                              " is outside what the model reaches on this specimen: closest reachable nu = " +
                              fmt(m.nu) + " (K_T/K_nc at its bound " + fmt(std::exp(x)) + "); the other targets go on");
      nu_frozen_ = true;
    }
    return x_new;
  }

  // A ν at or above ½ says the specimen dilates inside the modulus window:
  // bonds break there, which no K_T/K_nc mends and which spoils E as well.
  // It comes with shear bonds many times the tensile ones and a small σt/E
  // (sandstone_berea: tension bonds break from a tenth of the peak on,
  // bench/RESULTS.md), so K_nc and K_T/K_nc are held, R_T/R_n is halved, and
  // from then on the ratio search stays below the lowest R_T/R_n that read so.
  double inelastic_step(const Macro& m, double y) {
    rt_cap_ = std::min(rt_cap_, y - kInelasticMargin);
    const double y_new = std::max(std::log(kRtMin), y - kMaxStep);
    res_.messages.push_back("iteration " + std::to_string(res_.steps.back().iteration) + ": nu = " + fmt(m.nu) +
                            " is no elastic Poisson's ratio (bonds break inside the modulus window) at R_T/R_n = " +
                            fmt(std::exp(y)) + ": R_T/R_n lowered to " + fmt(std::exp(y_new)) +
                            ", K_nc and K_T/K_nc held, and R_T/R_n kept below " + fmt(std::exp(rt_cap_)) + " from here");
    return y_new;
  }

  double ratio_step(const Macro& m, double y) {
    const double ratio_target = std::log(t_.sigma_c / t_.tensile_strength());
    const double hi = std::min(std::log(kRtMax), rt_cap_);
    const double y_new = ratio_search_.next(y, std::log(m.sigma_c / (m.*tensile_)) - ratio_target, std::log(kRtMin), hi);
    const bool stalled = ratio_stalled();
    if ((y_new == y || stalled) && std::abs(m.sigma_c / t_.sigma_c - 1) > o_.tol_sigma) {
      const char* tensile = tensile_ == &Macro::sigma_t ? "sigma_t" : "sigma_t_brazilian";
      res_.messages.push_back(std::string("target sigma_c/") + tensile + " = " + fmt(t_.sigma_c / t_.tensile_strength()) +
                              " is outside what the model reaches: closest reachable ratio = " +
                              fmt(closest_ratio(m, ratio_target)) +
                              (y_new != y ? " (it no longer responds to R_T/R_n: three steps, no closer)"
                               : y == rt_cap_
                                   ? " (R_T/R_n at " + fmt(std::exp(y)) + ", below which nu stays elastic)"
                                   : " (R_T/R_n at its bound " + fmt(std::exp(y)) + ")") +
                              "; sigma_c is left out, the other targets go on");
      ratio_frozen_ = true;
    }
    return y_new;
  }

  // σc/σt plateaus in R_T/R_n: three steps without getting 10 % closer mean it no longer responds.
  bool ratio_stalled() const {
    const auto& h = ratio_search_.history;
    if (h.size() < 4) return false;
    double before = 1e300, recent = 1e300;
    for (size_t k = 0; k + 3 < h.size(); ++k) before = std::min(before, std::abs(h[k].second));
    for (size_t k = h.size() - 3; k < h.size(); ++k) recent = std::min(recent, std::abs(h[k].second));
    return recent > 0.9 * before;
  }

  double closest_ratio(const Macro& m, double ratio_target) const {
    double best = m.sigma_c / (m.*tensile_);
    for (const auto& st : res_.steps)
      if (st.measured.ok && std::abs(std::log(st.measured.sigma_c / (st.measured.*tensile_)) - ratio_target) <
                                std::abs(std::log(best) - ratio_target))
        best = st.measured.sigma_c / (st.measured.*tensile_);
    return best;
  }

  // The best iterate, by the worst normalised error over the targets still
  // in reach; an iterate whose ν reads no elastic ν (inelastic_step) is no
  // material's calibration, so it is chosen only when every one reads so.
  CalibrationStep& choose() {
    CalibrationStep* best = nullptr;
    double best_score = 1e300;
    for (auto& s : res_.steps) {
      if (!s.measured.ok) continue;
      const Macro& m = s.measured;
      double score = std::max(std::abs(m.E / t_.E - 1) / o_.tol_E,
                              std::abs(m.*tensile_ / t_.tensile_strength() - 1) / o_.tol_sigma);
      if (!nu_frozen_) score = std::max(score, std::abs(m.nu - t_.nu) / o_.tol_nu);
      if (!ratio_frozen_) score = std::max(score, std::abs(m.sigma_c / t_.sigma_c - 1) / o_.tol_sigma);
      if (friction_ && !friction_frozen_) score = std::max(score, friction_.miss(m.*friction_.value) / friction_.tol);
      if (m.nu >= kElasticNuBound) score += kInelasticRank;
      if (score <= best_score) {
        best_score = score;
        best = &s;
      }
    }
    res_.virtual_tests = tests_run_;
    if (!best)
      simulation_error("calibration of '", material_.name, "': no virtual test gave a result; ",
                       res_.messages.empty() ? "" : res_.messages.back());
    res_.chosen_iteration = best->iteration;
    return *best;
  }

  // The tests that only report a target (the Brazilian beside a direct σt)
  // change no step and no choice, so they run once, on the chosen
  // parameters' packings: 3 of concrete's 9 tests an iteration in 3D, 60 %
  // of its time (bench/RESULTS.md). A seed whose test fails leaves that
  // target out of its mean, named in the messages; the seed's other targets stand.
  void measure_reported(CalibrationStep& best) {
    if (reported_tests_.empty()) return;
    std::string names;
    for (VirtualTest t : reported_tests_) names += std::string(names.empty() ? "" : ", ") + test_name(t);
    say("the " + names + " test" + (reported_tests_.size() > 1 ? "s" : "") + " of the chosen iteration " +
        std::to_string(best.iteration) + ", on every seed (reported beside the targets, not stepped)");
    const std::vector<Macro> extra = tests_(best.params, "it" + std::to_string(best.iteration), reported_tests_);
    tests_run_ += static_cast<int>(reported_tests_.size()) * o_.seeds;
    res_.virtual_tests = tests_run_;
    for (size_t s = 0; s < best.seeds.size() && s < extra.size(); ++s) {
      Macro& seed = best.seeds[s];
      seed.brazilian_run = extra[s].brazilian_run;
      seed.sigma_t_brazilian = extra[s].ok ? extra[s].sigma_t_brazilian : NAN;
      if (!extra[s].ok)
        res_.messages.push_back("seed " + std::to_string(o_.seed + static_cast<int>(s)) + ": the " + names +
                                " test gave no result: " + extra[s].error);
    }
    best.measured = mean_of(best.seeds);
    if (std::isfinite(best.measured.sigma_t_brazilian)) say("  sigma_t,BTS = " + fmt(best.measured.sigma_t_brazilian) + " Pa");
  }

  // On a disc smaller than a lab's (a --set n, or 3D: virtual_test_sets) an
  // extended law's σt,BTS measures the disc's size as much as the material.
  void warn_small_brazilian_disc(const CalibrationStep& best) {
    constexpr double kLabDiameters = 50;
    if (!extension_switched_on(law_schema(material_.law), best.params)) return;
    for (const Macro& seed : best.seeds) {
      double dd = NAN;
      try {
        if (seed.brazilian_run.empty() || !fs::exists(seed.brazilian_run)) continue;
        const RunRecord rec = read_run_file(seed.brazilian_run);
        dd = rec.meta_or_nan("diameter") / (2 * rec.meta_or_nan("mean_radius"));
      } catch (const std::exception&) {
        continue;  // a failed run is named in the messages already
      }
      if (!std::isfinite(dd)) continue;
      if (dd >= kLabDiameters) return;
      res_.warnings.push_back("sigma_t_brazilian was measured on a disc " + fmt(dd, 3) +
                              " particle diameters across; with the strength extension on, the Brazilian strength "
                              "falls with the disc's size (3.2 sigma_t at 22 diameters, 1.16 at 66 for the moment "
                              "granite, bench/RESULTS.md)" + std::string(o_.dim == 2 ? "; the default disc, some 66 across, is "
                                                                             "--set brazilian:n=4500"
                                                                           : "; in 3D a disc 60 diameters across "
                                                                             "would be some 40,000 spheres"));
      return;
    }
  }

  // The tests an iteration runs: those that steer the search, less the
  // confined test once it has failed (leave_out_friction).
  std::vector<VirtualTest> iteration_tests() const {
    std::vector<VirtualTest> out;
    for (VirtualTest t : calibration_tests(t_, false))
      if (!(t == VirtualTest::confined && confined_failed_)) out.push_back(t);
    return out;
  }

  // A confined test that gives no envelope (it failed: the specimen cannot
  // hold the target's sigma_3, as when sigma_c is far below the target's; or
  // sigma_1 - sigma_3 < sigma_c) measures no friction: the friction targets are
  // left out and no later iteration runs it; the other targets go on.
  void leave_out_friction(int it, const std::string& why) {
    res_.messages.push_back("iteration " + std::to_string(it) + ": " + why + "; " + friction_.key +
                            (friction_other_ ? std::string(" and ") + friction_other_.key : std::string()) +
                            " left out (not measured), the other targets go on");
    friction_frozen_ = true;
    confined_failed_ = true;
  }

  // Whether σt,BTS is measured every iteration (it steps R_n), not only on the chosen one.
  bool bts_stepped() const { return has_bts_ && tensile_ == &Macro::sigma_t_brazilian; }

  // Mean and spread over the seeds of one target, from the chosen iteration's runs.
  TargetResult stats(double Macro::*get, const char* key, double target, bool relative, double tol) const {
    std::vector<double> v;
    for (const Macro& m : res_.final_runs)
      if (m.ok && std::isfinite(m.*get)) v.push_back(m.*get);
    TargetResult r{key, target, 0, 0, 0, tol, false};
    if (v.empty()) {  // not measured on any seed (a confined test that failed)
      r.mean = r.sd = r.error = NAN;
      return r;
    }
    for (double x : v) r.mean += x / v.size();
    for (double x : v) r.sd += (x - r.mean) * (x - r.mean);
    r.sd = v.size() > 1 ? std::sqrt(r.sd / (v.size() - 1)) : 0.0;
    r.error = relative ? r.mean / target - 1 : r.mean - target;
    r.within = std::abs(r.error) <= tol;
    return r;
  }

  // The chosen iteration's statistics and the calibrated material file.
  void report(const CalibrationStep& best) {
    const LawParams final_params = best.params;
    res_.final_runs = best.seeds;
    res_.targets = {stats(&Macro::E, "E", t_.E, true, o_.tol_E), stats(&Macro::nu, "nu", t_.nu, false, o_.tol_nu),
                    stats(&Macro::sigma_c, "sigma_c", t_.sigma_c, true, o_.tol_sigma)};
    if (std::isfinite(t_.sigma_t)) res_.targets.push_back(stats(&Macro::sigma_t, "sigma_t", t_.sigma_t, true, o_.tol_sigma));
    if (has_bts_)
      res_.targets.push_back(
          stats(&Macro::sigma_t_brazilian, "sigma_t_brazilian", t_.sigma_t_brazilian, true, o_.tol_sigma));
    if (has_Et_) res_.targets.push_back(stats(&Macro::E_tension, "E_tension", t_.E_tension, true, o_.tol_E));
    for (const FrictionTarget& f : {friction_, friction_other_})
      if (f) res_.targets.push_back(stats(f.value, f.key, f.target, f.relative, f.tol));
    note_secondary_tensile();
    note_secondary_friction();
    res_.calibrated = material_;
    res_.calibrated.name = material_.name + "_calibrated_" + dimtag_;
    (o_.dim == 3 ? res_.calibrated.params_3d : res_.calibrated.params) = final_params;
    leave_out_other_dimension();
    std::ostringstream notes;
    if (!res_.iterated) notes << "NOT CALIBRATED: the first guess, measured once (" << res_.warnings.front() << "); ";
    notes << (res_.iterated ? "calibrated" : "measured") << " by demlab " << kVersion << " (" << kGitRevision << ") in "
          << dimtag_ << " with " << tests_run_ << " virtual tests; iteration " << best.iteration << " of "
          << res_.steps.size() << "; packing seeds " << o_.seed << ".." << o_.seed + o_.seeds - 1 << "; achieved";
    for (const auto& r : res_.targets)
      notes << " " << r.key << " = " << fmt(r.mean) << " ± " << fmt(r.sd, 2) << (r.within ? "" : " (missed)");
    notes << "; " << res_.uncalibrated;
    res_.calibrated.notes = notes.str();
    res_.material_path = (fs::path(res_.report_dir) / (res_.calibrated.name + ".json")).string();
    write_material_file(res_.material_path, res_.calibrated);
    res_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // With both tensile targets given, R_n follows the direct one; the
  // Brazilian one is measured on the same packings and reported, met or
  // missed, with the ratio the model gives (a calibration with it missed is
  // not converged, and exits 4 like any missed target).
  void note_secondary_tensile() {
    if (!has_bts_ || tensile_ == &Macro::sigma_t_brazilian) return;
    for (const TargetResult& r : res_.targets)
      if (r.key == "sigma_t_brazilian" && !r.within) {
        res_.converged = false;
        const TargetResult* direct = nullptr;
        for (const TargetResult& d : res_.targets)
          if (d.key == "sigma_t") direct = &d;
        res_.messages.push_back("target sigma_t_brazilian = " + fmt(r.target) + " missed: achieved " + fmt(r.mean) +
                                " (R_n follows sigma_t, the primary tensile target; the model's sigma_t_brazilian/"
                                "sigma_t = " + fmt(r.mean / direct->mean, 3) + " against the targets' " +
                                fmt(t_.sigma_t_brazilian / t_.sigma_t, 3) + ")");
      }
  }

  // With both friction targets given, μ follows friction_angle; m_i is
  // measured on the same runs and reported, met or missed (a miss is not
  // converged, as for the Brazilian strength beside σt).
  void note_secondary_friction() {
    if (!friction_other_) return;
    for (const TargetResult& r : res_.targets)
      if (r.key == friction_other_.key && !r.within) {
        res_.converged = false;
        res_.messages.push_back("target " + r.key + " = " + fmt(r.target) + " missed: achieved " + fmt(r.mean) + " (" +
                                mu_ + " follows " + friction_.key + ", the primary friction target)");
      }
  }

  // The calibrated file holds what was calibrated: a 2D calibration leaves
  // the material's params_3d out (a first guess is no result); the 2D
  // params a 3D calibration cannot leave out (every material file has
  // them), so its notes say they were copied, not calibrated.
  void leave_out_other_dimension() {
    const std::string from = material_.file.empty() ? "the input material" : material_.file;
    if (o_.dim == 2) {
      res_.uncalibrated = res_.calibrated.params_3d.empty()
                              ? "no params_3d"
                              : "params_3d left out: not calibrated (the 3D first guess stays in " + from + ")";
      res_.calibrated.params_3d.clear();
    } else {
      res_.uncalibrated = "params (2D) copied from " + from + ", not calibrated";
    }
  }

  const MaterialFile& material_;
  const CalibrationOptions& o_;
  const MacroTargets& t_;
  const std::string dimtag_;
  const CalibrationNames n_;  // the law's names of the parameters calibration steps
  const std::chrono::steady_clock::time_point start_;
  CalibrationResult res_;
  const VirtualTests& tests_;
  int tests_run_ = 0;
  int tests_per_seed_ = 2;                    // the tests each iteration runs per seed
  std::vector<VirtualTest> reported_tests_;   // run once on the chosen iteration (reports_only)
  bool has_bts_ = false;
  double Macro::*tensile_ = &Macro::sigma_t;  // the primary tensile measurement
  LawParams p_;
  bool model_extended_ = false;
  double knc_knt_ = 1.0;
  bool has_Et_ = false;
  Secant nu_search_{kNuPriorSlope, true, {}};   // dν/d ln(K_T/K_nc): ν falls with K_T/K_nc (eq. 107)
  Secant ratio_search_{kRatioPriorSlope, false, {}};  // d ln(σc/σt)/d ln(R_T/R_n): stronger shear bonds raise σc
  FrictionTarget friction_, friction_other_;  // the primary steps μ, the other is reported
  std::string mu_;                            // the law's name of its friction coefficient
  Secant friction_search_{0.0, true, {}};     // its prior slope: FrictionTarget::prior_slope(), set with the target
  bool nu_frozen_ = false, ratio_frozen_ = false, friction_frozen_ = false, failed_ = false;
  double rt_cap_ = std::log(kRtMax);  // ln R_T/R_n the ratio search stays below (inelastic_step)
  bool confined_failed_ = false;      // the confined test gave no envelope: no iteration runs it again
};

}  // namespace

namespace {

// The confined test's options, when a friction target needs it: a
// confinement calibrate sets itself, a law with a friction coefficient.
void check_friction_options(const MaterialFile& material, const CalibrationOptions& o) {
  if (!(o.tol_phi > 0 && o.tol_phi < 90)) input_error("--tol-phi = ", o.tol_phi, ", expected in (0, 90) degrees");
  if (!(o.tol_mi > 0 && o.tol_mi < 1)) input_error("--tol-mi = ", o.tol_mi, ", expected in (0, 1)");
  if (!friction_target(material.macro, o, true)) return;
  if (!(o.confinement_ratio > 0 && o.confinement_ratio <= 1))
    input_error("--confinement-ratio = ", o.confinement_ratio, ", expected in (0, 1] (sigma_3 over the target sigma_c)");
  for (const char* key : {"confinement", "confinement_ratio"})
    for (const std::string& typed : {std::string(key), std::string("confined:") + key})
      if (o.set.count(typed))
        input_error("--set ", typed, ": calibrate sets the confined test's sigma_3 itself (--confinement-ratio, default 0.1)");
  std::string mu;
  try {
    mu = law_schema(material.law).need_role(ParamRole::friction, "the friction targets").name;
  } catch (const InputError& e) {
    input_error("material '", material.name, "': ", e.what());
  }
  const LawParams& p = o.dim == 3 ? material.params_3d : material.params;
  if (!p.count(mu) || !(p.at(mu) > 0))
    input_error("material '", material.name, "': first guess lacks a positive '", mu, "' (the friction targets step it)");
}

// A "<test>:name" --set names a test this calibration runs.
void check_scoped_sets(const MaterialFile& material, const CalibrationOptions& o) {
  const std::vector<VirtualTest> runs = calibration_tests(material.macro);
  for (const auto& [key, value] : o.set) {
    const size_t colon = key.find(':');
    if (colon == std::string::npos) continue;
    const std::string scope = key.substr(0, colon);
    std::string names;
    bool known = false, run = false;
    for (VirtualTest t : kVirtualTests) {
      names += std::string(names.empty() ? "" : ", ") + test_name(t);
      if (scope != test_name(t)) continue;
      known = true;
      run = std::find(runs.begin(), runs.end(), t) != runs.end();
    }
    if (!known) input_error("--set ", key, "=", value, ": '", scope, "' is not a virtual test (", names, ")");
    if (!run)
      input_error("--set ", key, "=", value, ": the calibration of material '", material.name, "' runs no ", scope,
                  " test (its macro targets do not need one)");
    if (colon + 1 == key.size()) input_error("--set ", key, "=", value, ": expected <test>:name=value");
  }
}

}  // namespace

std::map<std::string, std::string> virtual_test_sets(const CalibrationOptions& o, const std::string& law,
                                                     const LawParams& params, VirtualTest test) {
  std::map<std::string, std::string> sets = test_sets(o.set, test);
  const bool shipped = o.brazilian_protocol == data_dir() + "/tests_lab/brazilian_2d.lua";
  if (test == VirtualTest::brazilian && o.dim == 2 && shipped && !sets.count("n") &&
      extension_switched_on(law_schema(law), params))
    sets["n"] = std::to_string(kLabBrazilianDiscs2D);
  return sets;
}

std::map<std::string, std::string> test_sets(const std::map<std::string, std::string>& set, VirtualTest test) {
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : set)
    if (key.find(':') == std::string::npos) out[key] = value;
  const std::string scope = std::string(test_name(test)) + ":";
  for (const auto& [key, value] : set)
    if (key.compare(0, scope.size(), scope) == 0) out[key.substr(scope.size())] = value;
  return out;
}

CalibrationOptions check_calibration(const MaterialFile& material, const CalibrationOptions& o_in) {
  CalibrationOptions o = o_in;
  if (o.dim != 2 && o.dim != 3) input_error("--dim = ", o.dim, ", expected 2 or 3");
  CalibrationNames names;
  try {
    names = calibration_names(material.law);
  } catch (const InputError& e) {
    input_error("material '", material.name, "': ", e.what());
  }
  if (o.extension == ExtensionMode::on) {
    bool any = false;
    for (const ParamSpec& p : law_schema(material.law).params) any = any || p.is_extension();
    if (!any) input_error("--extension on: contact law '", material.law, "' of material '", material.name, "' has no strength extension");
  }
  const MacroTargets& t = material.macro;
  need_positive(t.E, "E", material);
  need_positive(t.sigma_c, "sigma_c", material);
  need_positive(t.tensile_strength(), t.tensile_key(), material);
  if (!(t.nu > -1.0 && t.nu < 0.5))
    input_error("material '", material.name, "': macro.nu = ", t.nu, ", expected in (-1, 0.5)");
  for (const auto& [key, v] : {std::pair{"sigma_t", t.sigma_t}, {"sigma_t_brazilian", t.sigma_t_brazilian}})
    if (std::isfinite(v) && !(v < t.sigma_c))
      input_error("material '", material.name, "': macro.", key, " = ", v, " Pa is not below sigma_c = ", t.sigma_c,
                  " Pa; bonded DEM reproduces brittle materials with σt < σc");
  const std::vector<VirtualTest> tests = calibration_tests(t);
  const int per_seed = static_cast<int>(tests.size());
  if (o.seeds < 1) input_error("--seeds = ", o.seeds, ", expected >= 1");
  if (o.max_tests < per_seed * o.seeds) {
    std::string each;
    for (size_t k = 0; k < tests.size(); ++k)
      each += std::string(k == 0 ? "" : k + 1 == tests.size() ? " and " : ", ") + "one " + test_name(tests[k]);
    input_error("--max-tests = ", o.max_tests, ", expected >= ", per_seed * o.seeds, " (", each, " per seed)");
  }
  // In 3D the specimens are cores, as a lab's (ISRM's uniaxial, Brazilian and
  // triaxial tests are on cylinders): cylinders unless --set shape says
  // otherwise, on the shipped protocols (a protocol of one's own may not declare shape).
  const bool shipped_protocols = o.compression_protocol.empty() && o.tension_protocol.empty() &&
                                 o.brazilian_protocol.empty() && o.confined_protocol.empty();
  if (o.dim == 3 && shipped_protocols && !o.set.count("shape")) o.set["shape"] = "cylinder";
  const std::string dimtag = std::to_string(o.dim) + "d";
  if (o.compression_protocol.empty())
    o.compression_protocol = data_dir() + "/tests_lab/uniaxial_compression_" + dimtag + ".lua";
  if (o.tension_protocol.empty()) o.tension_protocol = data_dir() + "/tests_lab/uniaxial_tension_" + dimtag + ".lua";
  if (o.brazilian_protocol.empty()) o.brazilian_protocol = data_dir() + "/tests_lab/brazilian_" + dimtag + ".lua";
  if (o.confined_protocol.empty()) o.confined_protocol = data_dir() + "/tests_lab/triaxial_" + dimtag + ".lua";
  check_scoped_sets(material, o);
  check_friction_options(material, o);
  for (const auto& p : calibration_protocols(o, t))
    if (!fs::exists(p)) input_error("calibration protocol '", p, "' does not exist");
  if (o.dim == 3 && material.params_3d.empty())
    input_error("material '", material.name, "' has no params_3d: give a 3D first guess to calibrate in 3D");
  const LawParams& p = o.dim == 3 ? material.params_3d : material.params;
  for (const std::string& k : {names.knc, names.knt, names.kt, names.rn, names.rt})
    if (!p.count(k) || !(p.at(k) > 0)) input_error("material '", material.name, "': first guess lacks a positive '", k, "'");
  return o;
}

std::vector<std::string> calibration_protocols(const CalibrationOptions& o, const MacroTargets& targets) {
  std::vector<std::string> out;
  for (VirtualTest t : calibration_tests(targets)) out.push_back(protocol_of(o, t));
  return out;
}

CalibrationResult calibrate(const MaterialFile& material, const CalibrationOptions& options) {
  const CalibrationOptions o = check_calibration(material, options);
  const VirtualTests runs = Runner{material, o, report_dir_of(material, o)};
  return Calibration(material, o, runs).run();
}

CalibrationResult calibrate(const MaterialFile& material, const CalibrationOptions& options, const VirtualTests& tests) {
  const CalibrationOptions o = check_calibration(material, options);
  return Calibration(material, o, tests).run();
}

std::string iteration_progress(int done, int total, const std::string& what, double seconds, double elapsed) {
  std::string line = "     [" + std::to_string(done) + "/" + std::to_string(total) + "] " + what + " done in " +
                     format_g(seconds, 3) + " s";
  if (done > 0 && done < total) {
    const double eta = elapsed / done * (total - done);
    line += ", ETA " + (eta < 100 ? format_g(std::round(eta), 3) + " s" : format_g(std::round(eta / 60), 3) + " min");
  }
  return line;
}

}  // namespace demlab
