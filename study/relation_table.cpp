#include "study/relation_table.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/core/data_dir.hpp"
#include "engine/core/error.hpp"
#include "study/calibration_names.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string c;
  while (std::getline(in, c, ',')) cells.push_back(c);
  return cells;
}

double number(const std::string& s, const std::string& where) {
  if (s == "nan" || s == "-nan") return NAN;
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  input_error(where, ": '", s, "' is not a number");
}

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

// The value of the fitted relation coef · (fixed terms, then ln of each extension value).
double relation(const std::vector<double>& coef, std::initializer_list<double> terms, const std::vector<double>& ln_ext) {
  double v = 0.0;
  size_t k = 0;
  for (double t : terms) v += coef[k++] * t;
  for (double e : ln_ext) v += coef[k++] * e;
  return v;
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

}  // namespace

RelationTable load_relation_table(const std::string& path, double R, const std::string& law) {
  const CalibrationNames names = calibration_names(law);
  std::ifstream in(path);
  if (!in) input_error("relation table '", path, "': cannot be read");
  std::string line;
  if (!std::getline(in, line)) input_error("relation table '", path, "': empty");
  const auto head = split(line);
  std::map<std::string, size_t> col;
  for (size_t k = 0; k < head.size(); ++k) col[head[k]] = k;
  const std::string needed[] = {names.knc, names.kt, names.rn, names.rt, "compression.ok", "compression.E",
                                "compression.nu", "compression.peak", "tension.ok", "tension.peak"};
  for (const std::string& n : needed)
    if (!col.count(n)) input_error("relation table '", path, "': no column '", n, "' (expected a demlab sweep results.csv)");

  RelationTable t;
  t.path = path;
  t.reference_radius = R;
  std::vector<std::string> ext = extension_columns(law_schema(law), col);
  const std::vector<std::string> others = other_columns(law_schema(law), names, col);
  std::vector<Constant> other_values(others.size());
  Constant knc_knt;
  std::vector<std::vector<double>> X1, X2;
  std::vector<std::vector<double>> ln_ext;  // per row
  std::vector<double> nu, e_k, ratio, strength;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split(line);
    const std::string where = "relation table '" + path + "' line " + std::to_string(line_no);
    if (cells.size() != head.size()) input_error(where, ": ", cells.size(), " cells, expected ", head.size());
    auto v = [&](const std::string& n) { return number(cells[col.at(n)], where + " column '" + n + "'"); };
    if (v("compression.ok") != 1.0 || v("tension.ok") != 1.0) continue;
    const double knc = v(names.knc), kt = v(names.kt), rn = v(names.rn), rt = v(names.rt);
    const double E = v("compression.E"), n = v("compression.nu"), sc = std::abs(v("compression.peak")),
                 st = std::abs(v("tension.peak"));
    if (!(knc > 0 && kt > 0 && rn > 0 && rt > 0 && E > 0 && sc > 0 && st > 0 && std::isfinite(n))) continue;
    std::vector<double> e;
    for (const std::string& name : ext) e.push_back(std::log(v(name)));
    for (size_t k = 0; k < others.size(); ++k) other_values[k].see(v(others[k]));
    knc_knt.see(knc / v(names.knt));
    const double x = std::log(kt / knc), y = std::log(rt / rn);
    X1.push_back({1.0, x});
    X2.push_back({1.0, y, x});
    ln_ext.push_back(e);
    t.ratio_max = std::max(t.ratio_max, sc / st);
    nu.push_back(n);
    e_k.push_back(E / knc);
    ratio.push_back(std::log(sc / st));
    strength.push_back(st * R / rn);
    if (t.rows == 0) t.x_lo = t.x_hi = x, t.y_lo = t.y_hi = y;
    t.x_lo = std::min(t.x_lo, x), t.x_hi = std::max(t.x_hi, x);
    t.y_lo = std::min(t.y_lo, y), t.y_hi = std::max(t.y_hi, y);
    ++t.rows;
  }
  if (t.rows < 6) input_error("relation table '", path, "': ", t.rows, " rows with both tests' results, expected >= 6");
  keep_varied_extensions(ext, ln_ext);
  for (int i = 0; i < t.rows; ++i) {
    X1[i].insert(X1[i].end(), ln_ext[i].begin(), ln_ext[i].end());
    X2[i].insert(X2[i].end(), ln_ext[i].begin(), ln_ext[i].end());
  }
  t.extension = ext;
  for (size_t k = 0; k < others.size(); ++k)
    if (other_values[k].one && std::find(ext.begin(), ext.end(), others[k]) == ext.end())
      t.fixed[others[k]] = other_values[k].value;
  if (knc_knt.one) t.knc_knt = knc_knt.value;
  t.a = least_squares(X1, nu);
  t.b = least_squares(X1, e_k);
  t.c = least_squares(X2, ratio);
  t.d = least_squares(X2, strength);
  if (!(t.a[1] < 0) || !(t.c[1] != 0))
    input_error("relation table '", path, "': the fitted relations cannot be inverted (dν/dln(K_T/K_nc) = ", t.a[1],
                ", dln(σc/σt)/dln(R_T/R_n) = ", t.c[1], ")");
  return t;
}

FirstGuess first_guess(const RelationTable& t, const MaterialFile& m, const LawParams& start) {
  const MacroTargets& g = m.macro;
  FirstGuess out;
  std::vector<double> e;
  for (const std::string& name : t.extension) {
    const auto it = start.find(name);
    if (it == start.end() || !(it->second > 0))
      input_error("relation table '", t.path, "' was swept over '", name, "'; the first guess needs it > 0, got ",
                  it == start.end() ? std::string("none") : std::to_string(it->second));
    e.push_back(std::log(it->second));
  }
  double x = (g.nu - relation(t.a, {1.0, 0.0}, e)) / t.a[1];
  out.clamped_kt = x < t.x_lo || x > t.x_hi;
  x = std::clamp(x, t.x_lo, t.x_hi);
  out.nu_fit = relation(t.a, {1.0, x}, e);
  out.nu_lo = relation(t.a, {1.0, t.x_hi}, e);  // ν falls as K_T/K_nc rises
  out.nu_hi = relation(t.a, {1.0, t.x_lo}, e);
  const double e_k = relation(t.b, {1.0, x}, e);
  if (!(e_k > 0))
    input_error("relation table '", t.path, "': the fitted E/K_nc (", e_k, ") is not positive at K_T/K_nc = ", std::exp(x));
  const CalibrationNames n = calibration_names(m.law);
  LawParams p = start;
  const double knc_knt = start.count(n.knc) && start.count(n.knt) ? start.at(n.knc) / start.at(n.knt) : 1.0;
  p[n.knc] = g.E / e_k;
  p[n.knt] = p[n.knc] / knc_knt;
  p[n.kt] = std::exp(x) * p[n.knc];
  out.kt_knc = std::exp(x);
  out.params = p;
  out.rt_rn = out.ratio_fit = out.ratio_lo = out.ratio_hi = NAN;
  if (!std::isfinite(g.sigma_c) || !std::isfinite(g.tensile_strength())) return out;

  double y = (std::log(g.sigma_c / g.tensile_strength()) - relation(t.c, {1.0, 0.0, x}, e)) / t.c[1];
  out.clamped_rt = y < t.y_lo || y > t.y_hi;
  y = std::clamp(y, t.y_lo, t.y_hi);
  out.ratio_fit = std::exp(relation(t.c, {1.0, y, x}, e));
  const double r_lo = std::exp(relation(t.c, {1.0, t.y_lo, x}, e)), r_hi = std::exp(relation(t.c, {1.0, t.y_hi, x}, e));
  out.ratio_lo = std::min(r_lo, r_hi), out.ratio_hi = std::max(r_lo, r_hi);
  const double s = relation(t.d, {1.0, y, x}, e);
  if (!(s > 0))
    input_error("relation table '", t.path, "': the fitted sigma_t R/R_n (", s, ") is not positive at K_T/K_nc = ",
                std::exp(x), ", R_T/R_n = ", std::exp(y));
  const double R = m.reference_radius;
  p[n.rn] = g.tensile_strength() * R / s;  // the direct sigma_t, or the Brazilian one standing in for it
  p[n.rt] = std::exp(y) * p[n.rn];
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

PlainReach plain_reach(int dim, double R, const std::string& law) {
  PlainReach reach;
  for (int d : {dim, 2}) {
    reach.source = shipped_relation_table(d);
    if (reach.source.empty()) continue;
    reach.ratio_max = load_relation_table(reach.source, R, law).ratio_max;
    if (d != dim) reach.source += ", standing in for the 3D table that does not ship";
    break;
  }
  return reach;
}

}  // namespace demlab
