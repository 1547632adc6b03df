#include "study/relation_table.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "engine/core/data_dir.hpp"
#include "engine/core/error.hpp"
#include "study/calibration_names.hpp"
#include "study/csv_cells.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

// Least squares y ≈ X c (rows of X given), by column-pivoting QR.
std::vector<double> least_squares(const std::vector<std::vector<double>>& X, const std::vector<double>& y) {
  const Eigen::Index n = static_cast<Eigen::Index>(X.front().size());
  Eigen::MatrixXd A(X.size(), n);
  Eigen::VectorXd b(X.size());
  for (size_t i = 0; i < X.size(); ++i) {
    for (Eigen::Index k = 0; k < n; ++k) A(i, k) = X[i][k];
    b(i) = y[i];
  }
  const Eigen::VectorXd s = A.colPivHouseholderQr().solve(b);
  return std::vector<double>(s.data(), s.data() + n);
}

// The law's extension parameters the table has a column for.
std::vector<std::string> extension_columns(const LawSchema& schema, const std::map<std::string, size_t>& col) {
  std::vector<std::string> out;
  for (const ParamSpec& p : schema.params)
    if (p.is_extension() && col.count(p.name)) out.push_back(p.name);
  return out;
}

// Keeps the extension columns the rows vary over positive values (a column
// at one value, or with the extension off somewhere, is no regressor).
void keep_varied_extensions(std::vector<std::string>& ext, std::vector<std::vector<double>>& ln_ext) {
  for (size_t k = ext.size(); k-- > 0;) {
    double lo = INFINITY, hi = -INFINITY;
    bool finite = true;
    for (const auto& row : ln_ext) {
      finite = finite && std::isfinite(row[k]);
      lo = std::min(lo, row[k]), hi = std::max(hi, row[k]);
    }
    if (finite && hi - lo > 1e-9) continue;
    ext.erase(ext.begin() + static_cast<std::ptrdiff_t>(k));
    for (auto& row : ln_ext) row.erase(row.begin() + static_cast<std::ptrdiff_t>(k));
  }
}

// The law's parameters other than the relations' five that the table has a column for.
std::vector<std::string> other_columns(const LawSchema& schema, const CalibrationNames& n,
                                       const std::map<std::string, size_t>& col) {
  std::vector<std::string> out;
  for (const ParamSpec& p : schema.params) {
    const std::string name = p.name;
    if (col.count(name) && name != n.knc && name != n.knt && name != n.kt && name != n.rn && name != n.rt)
      out.push_back(name);
  }
  return out;
}

// One column's values over the rows used: held at one finite value (to
// rounding: a ratio of two printed numbers), or not.
struct Constant {
  double value = NAN;
  bool one = true;
  void see(double v) {
    if (!std::isfinite(v) || (std::isfinite(value) && std::abs(v - value) > 1e-9 * std::abs(value))) one = false;
    if (!std::isfinite(value)) value = v;
  }
};


// The monomials of total degree ≤ `degree` over `groups` (indices into the
// group vector), in graded order: 1, then each group, then their products.
std::vector<std::vector<int>> monomials(const std::vector<int>& groups, int n_groups, int degree) {
  std::vector<std::vector<int>> out{std::vector<int>(n_groups, 0)};
  std::vector<std::vector<int>> last{std::vector<int>(n_groups, 0)};
  std::vector<size_t> last_from{0};  // the first group index a term of the last degree may still multiply
  for (int d = 1; d <= degree; ++d) {
    std::vector<std::vector<int>> next;
    std::vector<size_t> next_from;
    for (size_t t = 0; t < last.size(); ++t)
      for (size_t k = last_from[t]; k < groups.size(); ++k) {
        std::vector<int> m = last[t];
        ++m[groups[k]];
        next.push_back(m);
        next_from.push_back(k);
      }
    out.insert(out.end(), next.begin(), next.end());
    last = std::move(next), last_from = std::move(next_from);
  }
  return out;
}

double term_value(const std::vector<int>& powers, const std::vector<double>& g) {
  double v = 1.0;
  for (size_t k = 0; k < powers.size(); ++k)
    for (int p = 0; p < powers[k]; ++p) v *= g[k];
  return v;
}

// The rows the relations are fitted over: each row's groups, its sample (the
// cross-validation folds keep a sample's packings together) and the four targets.
struct Rows {
  std::vector<std::vector<double>> groups;
  std::vector<long> sample;
  std::vector<double> nu, e_k, ratio, strength;
};

FittedRelation fit_terms(const std::vector<std::vector<int>>& powers, const std::vector<std::vector<double>>& g,
                   const std::vector<double>& y, const std::vector<char>& use) {
  std::vector<std::vector<double>> X;
  std::vector<double> b;
  for (size_t i = 0; i < g.size(); ++i) {
    if (!use[i]) continue;
    std::vector<double> row;
    for (const auto& m : powers) row.push_back(term_value(m, g[i]));
    X.push_back(std::move(row));
    b.push_back(y[i]);
  }
  FittedRelation r;
  r.powers = powers;
  r.coef = least_squares(X, b);
  return r;
}

double rms_over(const FittedRelation& r, const std::vector<std::vector<double>>& g, const std::vector<double>& y,
                const std::vector<char>& use) {
  double s = 0.0;
  int n = 0;
  for (size_t i = 0; i < g.size(); ++i)
    if (use[i]) s += std::pow(r.at(g[i]) - y[i], 2), ++n;
  return n ? std::sqrt(s / n) : NAN;
}

// The 10-fold cross-validated rms of the terms' fit, folds by sample (a
// fold whose complement cannot fit the terms is left out); NaN when no fold counts.
double cross_validated_rms(const std::vector<std::vector<int>>& powers, const Rows& rows, const std::vector<double>& y) {
  double s = 0.0;
  size_t tested = 0;
  const size_t n = y.size();
  for (long fold = 0; fold < 10; ++fold) {
    std::vector<char> train(n), test(n);
    for (size_t i = 0; i < n; ++i) test[i] = rows.sample[i] % 10 == fold, train[i] = !test[i];
    const size_t n_test = static_cast<size_t>(std::count(test.begin(), test.end(), 1));
    if (n_test == 0 || n - n_test < powers.size()) continue;
    const FittedRelation r = fit_terms(powers, rows.groups, y, train);
    const double e = rms_over(r, rows.groups, y, test);
    if (!std::isfinite(e)) continue;
    s += e * e * static_cast<double>(n_test);
    tested += n_test;
  }
  return tested ? std::sqrt(s / static_cast<double>(tested)) : NAN;
}

constexpr int kRowsForCurvature = 100;  // fewer rows: every relation is linear

// The relation of `y` over `groups`: linear, or from kRowsForCurvature rows
// the lowest degree (≤ 3, ≥ 4 rows per term) within 2 % of the best
// cross-validated error (or of rounding: an exact table).
FittedRelation fit_relation(const std::vector<int>& groups, const Rows& rows, const std::vector<double>& y) {
  const int n_groups = static_cast<int>(rows.groups.front().size());
  const std::vector<char> all(y.size(), 1);
  int degree = 1;
  double best = INFINITY;
  std::vector<double> cv(4, NAN);
  if (static_cast<int>(y.size()) >= kRowsForCurvature) {
    for (int d = 1; d <= 3; ++d) {
      const std::vector<std::vector<int>> terms = monomials(groups, n_groups, d);
      if (terms.size() * 4 > y.size()) break;
      cv[d] = cross_validated_rms(terms, rows, y);
      best = std::min(best, cv[d]);
    }
    // Within 2 % of the best, or of rounding (an exact table), the lower degree stands.
    double mean = 0.0, var = 0.0;
    for (double v : y) mean += v / static_cast<double>(y.size());
    for (double v : y) var += (v - mean) * (v - mean) / static_cast<double>(y.size());
    const double rounding = 1e-9 * std::sqrt(var);
    for (int d = 3; d >= 1; --d)
      if (std::isfinite(cv[d]) && cv[d] <= 1.02 * best + rounding) degree = d;
  }
  FittedRelation r = fit_terms(monomials(groups, n_groups, degree), rows.groups, y, all);
  r.degree = degree;
  r.cv_rms = cv[degree];
  r.rms = rms_over(r, rows.groups, y, all);
  return r;
}

// The range of one group over the rows.
std::pair<double, double> range_of(const Rows& rows, int group) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& g : rows.groups) lo = std::min(lo, g[group]), hi = std::max(hi, g[group]);
  return {lo, hi};
}

constexpr int kGrid = 200;  // intervals a range is scanned in for a root
// |f| below this is a root: the targets (ν, ln σc/σt, ln σt R/R_n) are of order 0.01-10,
// so a target made exactly at the table's edge is not "beyond" it by a rounding error.
constexpr double kRounding = 1e-12;

// The root of f over [lo, hi]: the first sign change on the grid, refined by
// bisection; without one the grid point where |f| is least, and `clamped`.
double solve_1d(const std::function<double(double)>& f, double lo, double hi, bool& clamped) {
  double best_x = lo, best_f = INFINITY, x0 = lo, f0 = f(lo);
  for (int i = 0; i <= kGrid; ++i) {
    const double x1 = lo + (hi - lo) * i / kGrid, f1 = i == 0 ? f0 : f(x1);
    if (std::isfinite(f1) && std::abs(f1) < best_f) best_f = std::abs(f1), best_x = x1;
    if (std::abs(f1) <= kRounding) {  // a root on the grid, an end of the range included
      clamped = false;
      return x1;
    }
    if (i > 0 && std::isfinite(f0) && std::isfinite(f1) && (f0 < 0) != (f1 < 0)) {
      double a = x0, b = x1, fa = f0;
      for (int k = 0; k < 100 && b - a > 1e-15 * (1 + std::abs(a)); ++k) {
        const double m = 0.5 * (a + b), fm = f(m);
        if ((fm < 0) == (fa < 0)) a = m, fa = fm; else b = m;
      }
      clamped = false;
      return 0.5 * (a + b);
    }
    x0 = x1, f0 = f1;
  }
  clamped = true;
  return best_x;
}

// min and max of f over [lo, hi] on the grid.
std::pair<double, double> extent(const std::function<double(double)>& f, double lo, double hi) {
  double a = INFINITY, b = -INFINITY;
  for (int i = 0; i <= kGrid; ++i) {
    const double v = f(lo + (hi - lo) * i / kGrid);
    a = std::min(a, v), b = std::max(b, v);
  }
  return {a, b};
}

}  // namespace

std::string RelationTable::size() const {
  return samples == rows ? std::to_string(rows) + " samples"
                         : std::to_string(samples) + " samples × packings, " + std::to_string(rows) + " rows";
}

double FittedRelation::at(const std::vector<double>& g) const {
  double v = 0.0;
  for (size_t k = 0; k < coef.size(); ++k) v += coef[k] * term_value(powers[k], g);
  return v;
}

double FittedRelation::slope(const std::vector<double>& g, int group) const {
  double v = 0.0;
  for (size_t k = 0; k < coef.size(); ++k) {
    std::vector<int> p = powers[k];
    const int n = p[group];
    if (n == 0) continue;
    --p[group];
    v += coef[k] * n * term_value(p, g);
  }
  return v;
}

RelationTable load_relation_table(const std::string& path, double R, const std::string& law) {
  const CalibrationNames names = calibration_names(law);
  std::ifstream in(path);
  if (!in) input_error("relation table '", path, "': cannot be read");
  std::string line;
  if (!std::getline(in, line)) input_error("relation table '", path, "': empty");
  const auto head = split_csv_line(line);
  std::map<std::string, size_t> col;
  for (size_t k = 0; k < head.size(); ++k) col[head[k]] = k;
  const std::string needed[] = {names.knc, names.kt, names.rn, names.rt, "compression.ok", "compression.E",
                                "compression.nu", "compression.peak", "tension.peak"};
  for (const std::string& n : needed)
    if (!col.count(n)) input_error("relation table '", path, "': no column '", n, "' (expected a demlab sweep results.csv)");

  RelationTable t;
  t.path = path;
  t.reference_radius = R;
  std::vector<std::string> ext = extension_columns(law_schema(law), col);
  const std::vector<std::string> others = other_columns(law_schema(law), names, col);
  std::vector<Constant> other_values(others.size());
  Constant knc_knt;
  Rows rows;
  std::vector<std::vector<double>> ln_ext;  // per row
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    const std::string where = "relation table '" + path + "' line " + std::to_string(line_no);
    if (cells.size() != head.size()) input_error(where, ": ", cells.size(), " cells, expected ", head.size());
    auto v = [&](const std::string& n) { return csv_number(cells[col.at(n)], where + " column '" + n + "'"); };
    if (v("compression.ok") != 1.0) continue;
    const double knc = v(names.knc), kt = v(names.kt), rn = v(names.rn), rt = v(names.rt);
    const double E = v("compression.E"), n = v("compression.nu"), sc = std::abs(v("compression.peak")),
                 st = std::abs(v("tension.peak"));
    if (!(knc > 0 && kt > 0 && rn > 0 && rt > 0 && E > 0 && sc > 0 && st > 0 && std::isfinite(n))) continue;
    std::vector<double> e;
    for (const std::string& name : ext) e.push_back(std::log(v(name)));
    for (size_t k = 0; k < others.size(); ++k) other_values[k].see(v(others[k]));
    knc_knt.see(knc / v(names.knt));
    const double mu = col.count("mu") ? v("mu") : NAN;
    rows.groups.push_back({std::log(kt / knc), std::log(rt / rn), std::log(knc * R / rn), mu});
    const double sample = col.count("sample") ? v("sample") : NAN;
    rows.sample.push_back(std::isfinite(sample) && sample >= 0 ? std::lround(sample) : t.rows);
    ln_ext.push_back(e);
    t.ratio_max = std::max(t.ratio_max, sc / st);
    rows.nu.push_back(n);
    rows.e_k.push_back(E / knc);
    rows.ratio.push_back(std::log(sc / st));
    rows.strength.push_back(st * R / rn);
    ++t.rows;
  }
  t.samples = static_cast<int>(std::set<long>(rows.sample.begin(), rows.sample.end()).size());
  if (t.rows < 6)
    input_error("relation table '", path, "': ", t.rows, " rows with a compression result and a tension peak, expected >= 6");
  keep_varied_extensions(ext, ln_ext);
  for (int i = 0; i < t.rows; ++i) rows.groups[i].insert(rows.groups[i].end(), ln_ext[i].begin(), ln_ext[i].end());
  t.extension = ext;
  for (size_t k = 0; k < others.size(); ++k)
    if (other_values[k].one && std::find(ext.begin(), ext.end(), others[k]) == ext.end())
      t.fixed[others[k]] = other_values[k].value;
  if (knc_knt.one) t.knc_knt = knc_knt.value;

  std::tie(t.x_lo, t.x_hi) = range_of(rows, kGroupX);
  std::tie(t.y_lo, t.y_hi) = range_of(rows, kGroupY);
  const auto [z_lo, z_hi] = range_of(rows, kGroupZ);
  const auto [mu_lo, mu_hi] = range_of(rows, kGroupMu);
  // K_nc R/R_n and μ enter an atlas's relations (from kRowsForCurvature rows) where it varies them by more than
  // a percent; a smaller table keeps its linear relations in x and y alone, as it always had.
  const bool atlas = t.rows >= kRowsForCurvature;
  t.varies_z = atlas && z_hi - z_lo > 0.01;
  t.varies_mu = atlas && std::isfinite(mu_lo) && std::isfinite(mu_hi) && mu_hi - mu_lo > 0.01;
  if (t.varies_z) t.z_lo = z_lo, t.z_hi = z_hi;
  if (t.varies_mu) t.mu_lo = mu_lo, t.mu_hi = mu_hi;
  std::vector<int> elastic{kGroupX}, strength{kGroupY, kGroupX};
  if (t.varies_z) elastic.push_back(kGroupZ), strength.push_back(kGroupZ);
  if (t.varies_mu) elastic.push_back(kGroupMu), strength.push_back(kGroupMu);
  for (size_t k = 0; k < ext.size(); ++k) {
    elastic.push_back(kGroupExtension + static_cast<int>(k));
    strength.push_back(kGroupExtension + static_cast<int>(k));
  }
  t.a = fit_relation(elastic, rows, rows.nu);
  t.b = fit_relation(elastic, rows, rows.e_k);
  t.c = fit_relation(strength, rows, rows.ratio);
  t.d = fit_relation(strength, rows, rows.strength);

  // Invertible: ν falls over the K_T/K_nc range and σc/σt moves over the R_T/R_n range (at the rows' mean groups).
  std::vector<double> mid(rows.groups.front().size(), 0.0);
  for (const auto& g : rows.groups)
    for (size_t k = 0; k < g.size(); ++k) mid[k] += g[k] / t.rows;
  auto at = [&](const FittedRelation& r, int group, double value) {
    std::vector<double> g = mid;
    g[group] = value;
    return r.at(g);
  };
  const double dnu = at(t.a, kGroupX, t.x_hi) - at(t.a, kGroupX, t.x_lo);
  const double dratio = at(t.c, kGroupY, t.y_hi) - at(t.c, kGroupY, t.y_lo);
  if (!(dnu < 0) || !(dratio != 0))
    input_error("relation table '", path, "': the fitted relations cannot be inverted (nu changes by ", dnu,
                " over ln(K_T/K_nc) ", t.x_lo, " to ", t.x_hi, ", expected a fall; ln(σc/σt) by ", dratio,
                " over ln(R_T/R_n) ", t.y_lo, " to ", t.y_hi, ")");
  return t;
}

namespace {

// The groups of the guess but for x, y and z: μ and ln p_k from `start`.
std::vector<double> start_groups(const RelationTable& t, const LawParams& start, bool& clamped_mu) {
  std::vector<double> g(kGroupExtension, 0.0);
  clamped_mu = false;
  if (t.varies_mu) {
    const auto it = start.find("mu");
    if (it == start.end() || !std::isfinite(it->second))
      input_error("relation table '", t.path, "' was swept over 'mu'; the first guess needs the material's mu");
    g[kGroupMu] = std::clamp(it->second, t.mu_lo, t.mu_hi);
    clamped_mu = g[kGroupMu] != it->second;
  }
  for (const std::string& name : t.extension) {
    const auto it = start.find(name);
    if (it == start.end() || !(it->second > 0))
      input_error("relation table '", t.path, "' was swept over '", name, "'; the first guess needs it > 0, got ",
                  it == start.end() ? std::string("none") : std::to_string(it->second));
    g.push_back(std::log(it->second));
  }
  return g;
}

// The elastic half at a given z: x from ν, K_nc from E (KT from both).
struct Elastic {
  double x, knc;
};

Elastic invert_elastic(const RelationTable& t, double nu, double E, std::vector<double>& g, double z, bool& clamped) {
  g[kGroupZ] = z;
  const double x = solve_1d(
      [&](double v) {
        g[kGroupX] = v;
        return t.a.at(g) - nu;
      },
      t.x_lo, t.x_hi, clamped);
  g[kGroupX] = x;
  const double e_k = t.b.at(g);
  if (!(e_k > 0))
    input_error("relation table '", t.path, "': the fitted E/K_nc (", e_k, ") is not positive at K_T/K_nc = ", std::exp(x));
  return {x, E / e_k};
}

// z = ln(K_nc R/R_n) at the start's R_n (the elastic-only guess), within the table's range.
double start_z(const RelationTable& t, double knc, double R, const LawParams& start, const std::string& rn) {
  const auto it = start.find(rn);
  const double z = it != start.end() && it->second > 0 ? std::log(knc * R / it->second) : 0.5 * (t.z_lo + t.z_hi);
  return std::clamp(z, t.z_lo, t.z_hi);
}

}  // namespace

FirstGuess first_guess(const RelationTable& t, const MaterialFile& m, const LawParams& start) {
  const MacroTargets& target = m.macro;
  FirstGuess out;
  std::vector<double> g = start_groups(t, start, out.clamped_mu);
  // r along one group, the others as g holds them (g keeps the value last asked for).
  auto along = [&g](const FittedRelation& r, int group) {
    return [&g, &r, group](double v) {
      g[group] = v;
      return r.at(g);
    };
  };
  const CalibrationNames n = calibration_names(m.law);
  const double R = m.reference_radius;
  const bool strengths = std::isfinite(target.sigma_c) && std::isfinite(target.tensile_strength());
  const double st = strengths ? target.tensile_strength() : NAN;
  const double ln_ratio = strengths ? std::log(target.sigma_c / st) : NAN;
  const auto ratio_of_y = along(t.c, kGroupY);
  auto y_at = [&](double z, bool& clamped) {
    g[kGroupZ] = z;
    return solve_1d([&](double v) { return ratio_of_y(v) - ln_ratio; }, t.y_lo, t.y_hi, clamped);
  };
  // z from σt at K_nc: σt R/R_n = σt e^z / K_nc (R_n = K_nc R e^−z), with y following σc/σt at each z.
  auto z_of_strengths = [&](double knc, bool& clamped) {
    return solve_1d(
        [&](double z) {
          bool c = false;
          g[kGroupY] = y_at(z, c);
          g[kGroupZ] = z;
          const double s = t.d.at(g);
          return s > 0 ? std::log(s) - std::log(st / knc) - z : NAN;
        },
        t.z_lo, t.z_hi, clamped);
  };

  // An atlas's ν and E/K_nc depend on z too, and z on K_nc: the two halves are
  // solved in turn until z settles (its effect on E/K_nc is a few per cent per unit).
  double z = t.varies_z ? 0.5 * (t.z_lo + t.z_hi) : 0.0;
  bool clamped_z = false;
  Elastic el = invert_elastic(t, target.nu, target.E, g, z, out.clamped_kt);
  for (int pass = 0; t.varies_z && pass < 100; ++pass) {
    const double z_new = strengths ? z_of_strengths(el.knc, clamped_z) : start_z(t, el.knc, R, start, n.rn);
    const bool settled = std::abs(z_new - z) < 1e-12 * (1.0 + std::abs(z));
    z = z_new;
    el = invert_elastic(t, target.nu, target.E, g, z, out.clamped_kt);
    if (settled) break;
  }
  const double x = el.x, knc = el.knc;
  g[kGroupX] = x, g[kGroupZ] = z;
  std::tie(out.nu_lo, out.nu_hi) = extent(along(t.a, kGroupX), t.x_lo, t.x_hi);
  g[kGroupX] = x;
  out.nu_fit = t.a.at(g);
  out.nu_slope = t.a.slope(g, kGroupX);
  LawParams p = start;
  const double knc_knt = start.count(n.knc) && start.count(n.knt) ? start.at(n.knc) / start.at(n.knt) : 1.0;
  p[n.knc] = knc;
  p[n.knt] = knc / knc_knt;
  p[n.kt] = std::exp(x) * knc;
  out.kt_knc = std::exp(x);
  out.params = p;
  out.rt_rn = out.ratio_fit = out.ratio_lo = out.ratio_hi = NAN;
  if (!strengths) return out;

  const double y = y_at(g[kGroupZ], out.clamped_rt);
  g[kGroupY] = y;
  out.ratio_fit = std::exp(t.c.at(g));
  out.ratio_slope = t.c.slope(g, kGroupY);
  const auto [lr_lo, lr_hi] = extent(ratio_of_y, t.y_lo, t.y_hi);
  g[kGroupY] = y;
  out.ratio_lo = std::exp(lr_lo), out.ratio_hi = std::exp(lr_hi);
  const double s = t.d.at(g);
  if (!(s > 0))
    input_error("relation table '", t.path, "': the fitted sigma_t R/R_n (", s, ") is not positive at K_T/K_nc = ",
                std::exp(x), ", R_T/R_n = ", std::exp(y));
  // σt (the direct one, or the Brazilian one standing in for it) sets R_n, but
  // at a clamped z the table's K_nc R/R_n holds and σt misses: no extrapolation.
  p[n.rn] = t.varies_z && clamped_z ? knc * R * std::exp(-g[kGroupZ]) : st * R / s;
  p[n.rt] = std::exp(y) * p[n.rn];
  out.clamped_rn = clamped_z;
  out.params = p;
  out.rt_rn = std::exp(y);
  return out;
}

std::string shipped_relation_table(int dim, bool extended) {
  const std::string stem = extended ? "relations_moment_" : "relations_";
  const fs::path p = fs::path(materials_dir()) / (stem + std::to_string(dim) + "d.csv");
  return fs::exists(p) ? p.string() : "";
}

std::string relation_table_path(const std::string& option, int dim, bool extended) {
  return option == "auto" ? shipped_relation_table(dim, extended) : option;
}

StrengthReach strength_reach(int dim, double R, const std::string& law) {
  StrengthReach reach;
  for (int d : {dim, 2}) {
    reach.source = shipped_relation_table(d);
    if (reach.source.empty()) continue;
    reach.ratio_max = load_relation_table(reach.source, R, law).ratio_max;
    if (d != dim) reach.source += ", standing in for the table of the dimension, which does not ship";
    break;
  }
  reach.extended_source = shipped_relation_table(dim, true);
  if (!reach.extended_source.empty())
    reach.extended_ratio_max = load_relation_table(reach.extended_source, R, law).ratio_max;
  return reach;
}

}  // namespace demlab
