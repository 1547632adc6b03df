#include "reports/extract.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.hpp"
#include "reports/fit.hpp"

namespace demlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string where(const RunRecord& run) { return "run '" + (run.source.empty() ? std::string("<memory>") : run.source) + "'"; }

const std::vector<double>& required(const RunRecord& run, const char* name, std::size_t rows) {
  const std::vector<double>* s = find_series(run, name);
  if (!s)
    input_error(where(run), ": series '", name, "' is missing, expected the standard series time, strain_axial, ",
                "strain_lateral, stress_axial");
  if (rows != static_cast<std::size_t>(-1) && s->size() != rows)
    input_error(where(run), ": series '", name, "' has ", s->size(), " records, expected ", rows, " like 'time'");
  return *s;
}

TestKind test_of(const RunRecord& run, const std::vector<double>& strain, bool& inferred) {
  auto it = run.text.find("test");
  const std::string t = it == run.text.end() ? "" : it->second;
  inferred = false;
  if (t == "compression") return TestKind::compression;
  if (t == "tension") return TestKind::tension;
  if (!t.empty()) input_error(where(run), ": attribute 'test' is '", t, "', expected 'compression', 'tension' or ''");
  inferred = true;
  double extreme = 0.0;
  for (double e : strain)
    if (std::isfinite(e) && std::abs(e) > std::abs(extreme)) extreme = e;
  if (extreme == 0.0) input_error(where(run), ": attribute 'test' is empty and strain_axial never leaves 0, so the test is unknown");
  return extreme < 0.0 ? TestKind::compression : TestKind::tension;
}

}  // namespace

const char* test_name(TestKind t) { return t == TestKind::compression ? "compression" : "tension"; }

double RunProperties::sigma_c() const { return test == TestKind::compression ? peak_stress : kNaN; }
double RunProperties::sigma_t() const { return test == TestKind::tension ? peak_stress : kNaN; }

const std::vector<double>* find_series(const RunRecord& run, const std::string& name) {
  auto it = run.series.find(name);
  return it == run.series.end() ? nullptr : &it->second;
}

ElasticConstants plane_strain_to_true(double E_prime, double nu_prime) {
  ElasticConstants c;
  c.nu = nu_prime / (1.0 + nu_prime);  // from ν' = ν/(1 − ν)
  c.E = E_prime * (1.0 - c.nu * c.nu);  // from E' = E/(1 − ν²)
  return c;
}

double significant_failure_threshold(double initial_bonds, const ExtractOptions& opt) {
  return std::max(opt.min_broken, opt.failure_fraction * initial_bonds);
}

std::optional<std::size_t> first_significant_failure(const std::vector<double>& broken, double initial_bonds,
                                                     const ExtractOptions& opt) {
  const double threshold = significant_failure_threshold(initial_bonds, opt);
  for (std::size_t i = 0; i < broken.size(); ++i)
    if (std::isfinite(broken[i]) && broken[i] >= threshold) return i;
  return std::nullopt;
}

RunProperties extract(const RunRecord& run, const ExtractOptions& opt) {
  RunProperties p;
  p.source = run.source.empty() ? "<memory>" : run.source;
  if (!run.complete()) {
    auto st = run.text.find("status");
    auto er = run.text.find("error");
    input_error(where(run), ": status is '", st == run.text.end() ? std::string("(none)") : st->second, "'",
                er != run.text.end() && !er->second.empty() ? " (" + er->second + ")" : std::string(),
                ", expected a complete run");
  }
  auto dim = run.number.find("dim");
  if (dim == run.number.end()) input_error(where(run), ": attribute 'dim' is missing, expected 2 or 3");
  if (dim->second != 2.0 && dim->second != 3.0) input_error(where(run), ": attribute 'dim' is ", dim->second, ", expected 2 or 3");
  p.dim = static_cast<int>(dim->second);
  if (auto law = run.text.find("law"); law != run.text.end()) p.law = law->second;
  p.params = run.params();
  p.meta = run.metas();
  p.mean_radius = p.meta.count("mean_radius") ? p.meta.at("mean_radius") : kNaN;
  p.seed = run.number.count("seed") ? run.number.at("seed") : kNaN;

  const std::size_t rows = required(run, "time", static_cast<std::size_t>(-1)).size();
  const auto& eps = required(run, "strain_axial", rows);
  const auto& lat = required(run, "strain_lateral", rows);
  const auto& sig = required(run, "stress_axial", rows);
  if (rows < opt.min_points)
    input_error(where(run), ": ", rows, " records, expected at least ", opt.min_points, " to find a linear part");

  p.test = test_of(run, eps, p.test_inferred);
  if (p.test_inferred) p.notes.push_back(cat("attribute 'test' is empty: ", test_name(p.test), " inferred from the sign of strain_axial"));
  const double s = p.test == TestKind::compression ? -1.0 : 1.0;  // fold onto the loading direction

  // Rows a protocol did not sample read as NaN (run_file.hpp); they are left out.
  std::vector<char> ok(rows);
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    ok[i] = std::isfinite(eps[i]) && std::isfinite(lat[i]) && std::isfinite(sig[i]);
    skipped += !ok[i];
  }
  if (skipped) p.notes.push_back(cat(skipped, " of ", rows, " records hold NaN in strain or stress and were left out"));

  // Peak: the largest stress along the loading direction.
  bool any = false;
  for (std::size_t i = 0; i < rows; ++i)
    if (ok[i] && (!any || s * sig[i] > s * sig[p.peak_index])) p.peak_index = i, any = true;
  if (!any) input_error(where(run), ": no record has finite strain and stress");
  p.peak_stress = s * sig[p.peak_index];
  p.strain_at_peak = eps[p.peak_index];
  if (!(p.peak_stress > 0.0))
    input_error(where(run), ": stress_axial never becomes ", p.test == TestKind::compression ? "negative" : "positive",
                " (peak ", p.peak_stress + 0.0, " Pa along the loading direction), expected a ", test_name(p.test), " curve");

  // First significant bond failure.
  const std::vector<double>* intact = find_series(run, "bonds_intact");
  const std::vector<double>* bt = find_series(run, "broken_tension");
  const std::vector<double>* bs = find_series(run, "broken_shear");
  if (intact && intact->size() != rows) input_error(where(run), ": series 'bonds_intact' has ", intact->size(), " records, expected ", rows);
  if (bt && bs && (bt->size() != rows || bs->size() != rows))
    input_error(where(run), ": series 'broken_tension'/'broken_shear' have ", bt->size(), "/", bs->size(), " records, expected ", rows);
  const bool has_bonds = intact || (bt && bs);
  p.bonds_initial = kNaN;
  if (has_bonds) {
    std::vector<double> broken(rows, kNaN);
    if (intact) {
      std::size_t i0 = 0;
      while (i0 < rows && !std::isfinite((*intact)[i0])) ++i0;
      if (i0 < rows) {
        p.bonds_initial = (*intact)[i0];
        for (std::size_t i = 0; i < rows; ++i) broken[i] = p.bonds_initial - (*intact)[i];
      }
    } else {
      for (std::size_t i = 0; i < rows; ++i) broken[i] = (*bt)[i] + (*bs)[i] - ((*bt)[0] + (*bs)[0]);
    }
    const double base = std::isfinite(p.bonds_initial) ? p.bonds_initial : 0.0;
    for (std::size_t i = 0; i < rows; ++i)
      if (!ok[i]) broken[i] = kNaN;
    if (const std::optional<std::size_t> i = first_significant_failure(broken, base, opt)) {
      p.has_elastic_limit = true;
      p.elastic_limit_index = *i;
      p.elastic_limit_stress = s * sig[*i];
      p.elastic_limit_strain = eps[*i];
    } else {
      p.notes.push_back(cat("no significant bond failure (", significant_failure_threshold(base, opt),
                            " bonds) recorded: no elastic limit"));
    }
  }

  if (opt.strength_only) return p;

  // The linear part.
  const double lo = opt.window_lo * p.peak_stress, hi = opt.window_hi * p.peak_stress;
  std::size_t first = 0;
  while (first < p.peak_index && !(ok[first] && s * sig[first] >= lo)) ++first;
  auto count = [&](std::size_t a, std::size_t b) {
    std::size_t n = 0;
    for (std::size_t i = a; i < b; ++i) n += ok[i];
    return n;
  };
  auto use_stress_window = [&]() {
    std::size_t last = first;
    while (last <= p.peak_index && !(ok[last] && s * sig[last] > hi)) ++last;
    p.window_first = first;
    p.window_last = last;
    p.window_method = cat("stress window ", 100 * opt.window_lo, "-", 100 * opt.window_hi, " % of the peak");
  };
  bool before_failure_possible = has_bonds;
  if (has_bonds) {
    const std::size_t last = std::min(p.has_elastic_limit ? p.elastic_limit_index : rows, p.peak_index + 1);
    before_failure_possible = last > first && count(first, last) >= opt.min_points;
    if (before_failure_possible) {
      p.window_first = first;
      p.window_last = last;
      p.window_method = cat("before the first significant bond failure (from ", 100 * opt.window_lo, " % of the peak, ",
                            "trimming the start-up toe)");
    }
  }
  switch (opt.window) {
    case ExtractOptions::Window::before_failure:
      if (!before_failure_possible)
        input_error(where(run), ": no linear part before the first significant bond failure (",
                    has_bonds ? "fewer than " + std::to_string(opt.min_points) + " records precede it" : "no bond series",
                    "), expected at least ", opt.min_points, " records");
      break;
    case ExtractOptions::Window::stress:
      use_stress_window();
      break;
    case ExtractOptions::Window::automatic:
      if (!before_failure_possible) {
        use_stress_window();
        p.notes.push_back(has_bonds ? "too few records before the first significant bond failure: stress window used"
                                    : "no bond series: stress window used");
      }
      break;
  }
  std::vector<double> x, y, l;
  for (std::size_t i = p.window_first; i < p.window_last; ++i)
    if (ok[i]) x.push_back(eps[i]), y.push_back(sig[i]), l.push_back(lat[i]);
  if (x.size() < opt.min_points)
    input_error(where(run), ": no linear part: ", x.size(), " records in the window (", p.window_method, "), expected at least ",
                opt.min_points);
  Fit fs, fl;
  try {
    fs = fit_linear(x, y);
    fl = fit_linear(x, l);
  } catch (const InputError& e) {
    input_error(where(run), ": no linear part: ", e.what());
  }
  p.stress_fit = {fs.coefficients[1], fs.coefficients[0], fs.r2};
  p.lateral_fit = {fl.coefficients[1], fl.coefficients[0], fl.r2};
  p.E_prime = fs.coefficients[1];
  p.nu_prime = -fl.coefficients[1];
  if (!(p.E_prime > 0.0))
    input_error(where(run), ": no linear part: E' = ", p.E_prime, " Pa over the window (", p.window_method, "), expected > 0");
  if (fs.r2 < opt.min_r2)
    input_error(where(run), ": no linear part: stress-strain R² = ", fs.r2, " over the window (", p.window_method,
                "), expected >= ", opt.min_r2);
  if (fl.r2 < opt.min_r2) p.notes.push_back(cat("lateral-strain fit R² = ", fl.r2, ": ν' is uncertain"));

  if (p.dim == 2) {
    if (!(p.nu_prime > -1.0)) input_error(where(run), ": ν' = ", p.nu_prime, ", expected > -1 for the plane-strain conversion");
    const ElasticConstants c = plane_strain_to_true(p.E_prime, p.nu_prime);
    p.E = c.E;
    p.nu = c.nu;
    p.conversion = "2D plane strain: nu = nu'/(1 + nu'), E = E'(1 - nu^2)";
  } else {
    p.E = p.E_prime;
    p.nu = p.nu_prime;
    p.conversion = "3D: E = E', nu = nu' (measured directly)";
  }
  return p;
}

}  // namespace demlab
