#include "study/relation_table.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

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

// Least squares y ≈ X c (columns of X given), by column-pivoting QR.
template <int N>
void least_squares(const std::vector<std::array<double, N>>& X, const std::vector<double>& y, double* c) {
  Eigen::MatrixXd A(X.size(), N);
  Eigen::VectorXd b(X.size());
  for (size_t i = 0; i < X.size(); ++i) {
    for (int k = 0; k < N; ++k) A(i, k) = X[i][k];
    b(i) = y[i];
  }
  const Eigen::VectorXd s = A.colPivHouseholderQr().solve(b);
  for (int k = 0; k < N; ++k) c[k] = s(k);
}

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
  std::vector<std::array<double, 2>> X1;
  std::vector<std::array<double, 3>> X2;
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
    const double x = std::log(kt / knc), y = std::log(rt / rn);
    X1.push_back({1.0, x});
    X2.push_back({1.0, y, x});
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
  least_squares<2>(X1, nu, t.a);
  least_squares<2>(X1, e_k, t.b);
  least_squares<3>(X2, ratio, t.c);
  least_squares<3>(X2, strength, t.d);
  if (!(t.a[1] < 0) || !(t.c[1] != 0))
    input_error("relation table '", path, "': the fitted relations cannot be inverted (dν/dln(K_T/K_nc) = ", t.a[1],
                ", dln(σc/σt)/dln(R_T/R_n) = ", t.c[1], ")");
  return t;
}

FirstGuess first_guess(const RelationTable& t, const MaterialFile& m, const LawParams& start) {
  const MacroTargets& g = m.macro;
  FirstGuess out;
  double x = (g.nu - t.a[0]) / t.a[1];
  out.clamped_kt = x < t.x_lo || x > t.x_hi;
  x = std::clamp(x, t.x_lo, t.x_hi);
  const double e_k = t.b[0] + t.b[1] * x;
  double y = (std::log(g.sigma_c / g.sigma_t) - t.c[0] - t.c[2] * x) / t.c[1];
  out.clamped_rt = y < t.y_lo || y > t.y_hi;
  y = std::clamp(y, t.y_lo, t.y_hi);
  const double s = t.d[0] + t.d[1] * y + t.d[2] * x;
  if (!(e_k > 0) || !(s > 0))
    input_error("relation table '", t.path, "': the fitted E/K_nc (", e_k, ") or sigma_t R/R_n (", s,
                ") is not positive at K_T/K_nc = ", std::exp(x), ", R_T/R_n = ", std::exp(y));
  const CalibrationNames n = calibration_names(m.law);
  LawParams p = start;
  const double knc_knt = start.count(n.knc) && start.count(n.knt) ? start.at(n.knc) / start.at(n.knt) : 1.0;
  const double R = m.reference_radius;
  p[n.knc] = g.E / e_k;
  p[n.knt] = p[n.knc] / knc_knt;
  p[n.kt] = std::exp(x) * p[n.knc];
  p[n.rn] = g.sigma_t * R / s;
  p[n.rt] = std::exp(y) * p[n.rn];
  out.params = p;
  out.kt_knc = std::exp(x);
  out.rt_rn = std::exp(y);
  return out;
}

std::string shipped_relation_table(int dim) {
#ifdef DEMLAB_SOURCE_DIR
  const fs::path p = fs::path(DEMLAB_SOURCE_DIR) / "materials" / ("relations_" + std::to_string(dim) + "d.csv");
  if (fs::exists(p)) return p.string();
#endif
  return "";
}

}  // namespace demlab
