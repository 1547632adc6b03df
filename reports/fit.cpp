#include "reports/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

void check_data(const char* what, const std::vector<double>& x, const std::vector<double>& y, std::size_t min_n) {
  if (x.size() != y.size())
    input_error(what, " fit: x has ", x.size(), " values but y has ", y.size(), ", expected equal lengths");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      input_error(what, " fit: point ", i, " is (", x[i], ", ", y[i], "), expected finite values");
  if (x.size() < min_n) input_error(what, " fit: ", x.size(), " points, expected at least ", min_n);
}

std::size_t distinct_count(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return static_cast<std::size_t>(std::unique(x.begin(), x.end()) - x.begin());
}

// Fills R², adjusted R², RMSE and the residuals from the fitted curve.
void finish(Fit& f, const std::vector<double>& x, const std::vector<double>& y) {
  f.n = x.size();
  std::vector<double> y_hat(x.size());
  double sse = 0.0;
  f.residuals.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    y_hat[i] = f(x[i]);
    f.residuals[i] = y[i] - y_hat[i];
    sse += f.residuals[i] * f.residuals[i];
  }
  f.r2 = r_squared(y, y_hat);
  const double n = static_cast<double>(f.n), p = static_cast<double>(f.parameters);
  f.adj_r2 = n > p ? 1.0 - (1.0 - f.r2) * (n - 1.0) / (n - p) : f.r2;
  f.rmse = std::sqrt(sse / n);
}

double sse_of(const Fit& f) {
  double s = 0.0;
  for (double r : f.residuals) s += r * r;
  return s;
}

// Polynomial least squares in t = (x − m)/s, so the design matrix has
// columns of order one; coefficients are mapped back to powers of x by the
// binomial expansion. Also returns PRESS (leave-one-out) from the hat matrix.
struct PolySolve {
  std::vector<double> c;  // coefficients of x^0..x^d
  double press = 0.0;
  bool full_rank = true;
};

PolySolve solve_poly(const std::vector<double>& x, const std::vector<double>& y, int degree) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const int p = degree + 1;
  double lo = *std::min_element(x.begin(), x.end()), hi = *std::max_element(x.begin(), x.end());
  const double m = 0.5 * (lo + hi);
  const double s = hi > lo ? 0.5 * (hi - lo) : 1.0;
  Eigen::MatrixXd A(n, p);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = (x[static_cast<std::size_t>(i)] - m) / s;
    double pw = 1.0;
    for (int k = 0; k < p; ++k, pw *= t) A(i, k) = pw;
    b(i) = y[static_cast<std::size_t>(i)];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  PolySolve out;
  out.full_rank = qr.rank() == p;
  const Eigen::VectorXd beta = qr.solve(b);
  // Leave-one-out residuals e_i/(1 − h_ii), h_ii = ‖row i of thin Q‖².
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
  const Eigen::VectorXd e = b - A * beta;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = Q.row(i).squaredNorm();
    const double loo = h < 1.0 - 1e-12 ? e(i) / (1.0 - h) : std::numeric_limits<double>::infinity();
    out.press += loo * loo;
  }
  // Σ_k β_k ((x − m)/s)^k = Σ_j c_j x^j with c_j = Σ_{k≥j} β_k s^−k C(k, j) (−m)^(k−j).
  out.c.assign(static_cast<std::size_t>(p), 0.0);
  for (int k = 0; k < p; ++k) {
    double binom = 1.0;  // C(k, j), built up j = 0..k
    for (int j = 0; j <= k; ++j) {
      out.c[static_cast<std::size_t>(j)] += beta(k) / std::pow(s, k) * binom * std::pow(-m, k - j);
      binom = binom * (k - j) / (j + 1);
    }
  }
  return out;
}

Fit make_poly(const std::vector<double>& x, const std::vector<double>& y, const PolySolve& sol, int degree) {
  Fit f;
  f.model = degree == 1 ? FitModel::linear : FitModel::polynomial;
  f.coefficients = sol.c;
  f.parameters = degree + 1;
  f.formula = "y = c0";
  for (int k = 0; k <= degree; ++k) {
    f.names.push_back("c" + std::to_string(k));
    if (k == 1) f.formula += " + c1 x";
    if (k > 1) f.formula += cat(" + c", k, " x^", k);
  }
  finish(f, x, y);
  return f;
}

// Three significant digits: enough to see why a candidate won.
std::string brief(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

double aicc(double sse, double sst, std::size_t n_, int k) {
  const double n = static_cast<double>(n_);
  const double floor = 1e-300 + 1e-24 * sst;  // an exact fit must not score −∞
  return n * std::log(std::max(sse, floor) / n) + 2.0 * k + 2.0 * k * (k + 1) / (n - k - 1);
}

}  // namespace

double r_squared(const std::vector<double>& y, const std::vector<double>& y_hat) {
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double sse = 0.0, sst = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    sse += (y[i] - y_hat[i]) * (y[i] - y_hat[i]);
    sst += (y[i] - mean) * (y[i] - mean);
  }
  return sst > 0.0 ? 1.0 - sse / sst : (sse == 0.0 ? 1.0 : 0.0);
}

double Fit::operator()(double x) const {
  const auto& c = coefficients;
  switch (model) {
    case FitModel::linear:
    case FitModel::polynomial: {
      double v = 0.0;  // Horner
      for (std::size_t k = c.size(); k-- > 0;) v = v * x + c[k];
      return v;
    }
    case FitModel::hyperbola:
      return 1.0 / (c[0] + c[1] * x);
    case FitModel::two_regime:
      return c[0] + c[1] * std::min(x, c[2]);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double Fit::coefficient(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return coefficients[i];
  throw std::out_of_range("fit has no coefficient '" + name + "'");
}

const char* model_name(FitModel model) {
  switch (model) {
    case FitModel::linear: return "linear";
    case FitModel::polynomial: return "polynomial";
    case FitModel::hyperbola: return "hyperbola";
    case FitModel::two_regime: return "two_regime";
  }
  return "?";
}

Fit fit_polynomial(const std::vector<double>& x, const std::vector<double>& y, int degree) {
  if (degree < 1) input_error("polynomial fit: degree ", degree, ", expected >= 1");
  check_data("polynomial", x, y, static_cast<std::size_t>(degree) + 1);
  if (distinct_count(x) < static_cast<std::size_t>(degree) + 1)
    input_error("polynomial fit: ", distinct_count(x), " distinct x values, expected at least ", degree + 1,
                " for degree ", degree);
  Fit f = make_poly(x, y, solve_poly(x, y, degree), degree);
  f.selection = cat("degree ", degree, " (given)");
  return f;
}

Fit fit_linear(const std::vector<double>& x, const std::vector<double>& y) {
  check_data("linear", x, y, 2);
  if (distinct_count(x) < 2) input_error("linear fit: x does not vary (all ", x[0], "), expected at least 2 distinct values");
  Fit f = make_poly(x, y, solve_poly(x, y, 1), 1);
  f.selection = "linear (given)";
  return f;
}

Fit fit_polynomial_auto(const std::vector<double>& x, const std::vector<double>& y, int max_degree) {
  check_data("polynomial", x, y, 3);
  const int distinct = static_cast<int>(distinct_count(x));
  const int top = std::min({max_degree, static_cast<int>(x.size()) - 2, distinct - 1});
  if (top < 1) input_error("polynomial fit: ", distinct, " distinct x values, expected at least 2");
  int best = 1;
  double best_press = std::numeric_limits<double>::infinity();
  std::string scores;
  PolySolve best_sol;
  for (int d = 1; d <= top; ++d) {
    const PolySolve sol = solve_poly(x, y, d);
    scores += cat(scores.empty() ? "" : ", ", "d", d, ": ", brief(sol.press));
    if (!sol.full_rank) continue;
    if (d == 1 || sol.press < 0.99 * best_press) {
      best = d;
      best_press = sol.press;
      best_sol = sol;
    }
  }
  Fit f = make_poly(x, y, best_sol, best);
  f.selection = cat("degree ", best, " of 1..", top, " by leave-one-out cross-validation (PRESS ", scores, ")");
  return f;
}

Fit fit_hyperbola(const std::vector<double>& x, const std::vector<double>& y) {
  check_data("hyperbola", x, y, 3);
  // Start: 1/y = a1 + a2 x on the points with y > 0.
  std::vector<double> xs, inv;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (y[i] > 0.0) {
      xs.push_back(x[i]);
      inv.push_back(1.0 / y[i]);
    }
  if (xs.size() < 2 || distinct_count(xs) < 2)
    input_error("hyperbola fit: ", xs.size(), " points with y > 0 at distinct x, expected at least 2");
  const Fit start = fit_linear(xs, inv);
  double a1 = start.coefficients[0], a2 = start.coefficients[1];

  auto sse_at = [&](double p1, double p2) {
    double s = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double d = p1 + p2 * x[i];
      if (d == 0.0 || !std::isfinite(d)) return std::numeric_limits<double>::infinity();
      const double r = y[i] - 1.0 / d;
      s += r * r;
    }
    return s;
  };
  // Levenberg–Marquardt on the residuals of y itself: the linearised fit
  // weights small y (large 1/y) far too much.
  double sse = sse_at(a1, a2), lambda = 1e-3;
  bool converged = false;
  for (int iteration = 0; iteration < 200 && !converged; ++iteration) {
    Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
    Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double d = a1 + a2 * x[i];
      const Eigen::Vector2d g(-1.0 / (d * d), -x[i] / (d * d));  // ∂ŷ/∂(a1, a2)
      const double r = y[i] - 1.0 / d;
      JtJ += g * g.transpose();
      Jtr += g * r;
    }
    bool improved = false;
    Eigen::Vector2d step;
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      Eigen::Matrix2d M = JtJ;
      M.diagonal() *= 1.0 + lambda;
      step = M.ldlt().solve(Jtr);
      const double trial = sse_at(a1 + step(0), a2 + step(1));
      if (trial <= sse) {
        improved = true;
        a1 += step(0);
        a2 += step(1);
        const double old = sse;
        sse = trial;
        lambda = std::max(lambda * 0.3, 1e-12);
        converged = old - sse <= 1e-15 * old || step.norm() <= 1e-14 * (std::abs(a1) + std::abs(a2));
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;  // no downhill step left: at the minimum to round-off
  }
  Fit f;
  f.model = FitModel::hyperbola;
  f.formula = "y = 1/(a1 + a2 x)";
  f.names = {"a1", "a2"};
  f.coefficients = {a1, a2};
  f.parameters = 2;
  finish(f, x, y);
  f.selection = cat("linearised 1/y = a1 + a2 x (start a1 = ", brief(start.coefficients[0]), ", a2 = ", brief(start.coefficients[1]),
                    xs.size() < x.size() ? cat(", ", x.size() - xs.size(), " points with y <= 0 left out of the start") : std::string(),
                    "), refined by Levenberg-Marquardt on y");
  return f;
}

namespace {

// Two-regime least squares at a fixed breakpoint: basis [1, min(x, x_b)].
bool solve_two_regime(const std::vector<double>& x, const std::vector<double>& y, double xb, double& c0, double& c1,
                      double& sse) {
  double n = 0, su = 0, sy = 0, suu = 0, suy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double u = std::min(x[i], xb);
    n += 1;
    su += u;
    sy += y[i];
    suu += u * u;
    suy += u * y[i];
  }
  const double det = n * suu - su * su;
  if (!(det > 1e-300)) return false;
  c1 = (n * suy - su * sy) / det;
  c0 = (sy - c1 * su) / n;
  sse = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - c0 - c1 * std::min(x[i], xb);
    sse += r * r;
  }
  return true;
}

}  // namespace

Fit fit_two_regime(const std::vector<double>& x, const std::vector<double>& y) {
  check_data("two-regime", x, y, 5);
  std::vector<double> u = x;
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  const std::size_t m = u.size();
  if (m < 4) input_error("two-regime fit: ", m, " distinct x values, expected at least 4 (2 rising, 2 on the plateau)");
  double best_sse = std::numeric_limits<double>::infinity(), best_xb = u[1], best_c0 = 0, best_c1 = 0;
  auto consider = [&](double xb) {
    double c0, c1, sse;
    if (!solve_two_regime(x, y, xb, c0, c1, sse)) return std::numeric_limits<double>::infinity();
    if (sse < best_sse) {
      best_sse = sse;
      best_xb = xb;
      best_c0 = c0;
      best_c1 = c1;
    }
    return sse;
  };
  // x_b in [u_j, u_{j+1}] keeps u_0, u_1 rising and u_{m−2}, u_{m−1} flat.
  for (std::size_t j = 1; j + 2 < m; ++j) {
    double a = u[j], b = u[j + 1];
    for (int k = 0; k <= 8; ++k) consider(a + (b - a) * k / 8.0);
    // Golden section within the interval (SSE is smooth there: the sides do not change).
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = consider(c), fd = consider(d);
    for (int it = 0; it < 60 && b - a > 1e-14 * (std::abs(a) + std::abs(b)); ++it) {
      if (fc < fd) {
        b = d, d = c, fd = fc;
        c = b - g * (b - a);
        fc = consider(c);
      } else {
        a = c, c = d, fc = fd;
        d = a + g * (b - a);
        fd = consider(d);
      }
    }
  }
  Fit f;
  f.model = FitModel::two_regime;
  f.formula = "y = c0 + c1 min(x, x_b)";
  f.names = {"c0", "c1", "x_b"};
  f.coefficients = {best_c0, best_c1, best_xb};
  f.derived = {{"plateau", best_c0 + best_c1 * best_xb}};
  f.parameters = 3;
  finish(f, x, y);
  f.selection = "two-regime (breakpoint scanned over the data, refined by golden section)";
  return f;
}

Fit fit_linear_or_two_regime(const std::vector<double>& x, const std::vector<double>& y) {
  Fit lin = fit_linear(x, y);
  if (x.size() < 6 || distinct_count(x) < 4) {
    lin.selection = cat("linear (", x.size(), " points: too few to test for a plateau)");
    return lin;
  }
  Fit two = fit_two_regime(x, y);
  double mean = 0, sst = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  for (double v : y) sst += (v - mean) * (v - mean);
  const double a_lin = aicc(sse_of(lin), sst, x.size(), 2), a_two = aicc(sse_of(two), sst, x.size(), 3);
  const std::string why = cat("AICc linear ", brief(a_lin), ", two-regime ", brief(a_two));
  if (a_two < a_lin - 2.0) {
    two.selection = "two-regime: the data shows a plateau (" + why + ")";
    return two;
  }
  lin.selection = "linear: no clear plateau (" + why + ")";
  return lin;
}

namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return r;
}

}  // namespace

double spearman_rho(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rx = ranks(x), ry = ranks(y);
  const double n = static_cast<double>(x.size()), mean = 0.5 * (n - 1);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  if (!(sxx > 0) || !(syy > 0)) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

LocalFit fit_local_linear(const std::vector<std::vector<double>>& z, const std::vector<double>& y,
                          const std::vector<double>& z0, const std::vector<double>& h) {
  const std::size_t d = z0.size(), n = z.size();
  if (h.size() != d) input_error("local fit: ", h.size(), " bandwidths for ", d, " coordinates, expected one each");
  if (y.size() != n) input_error("local fit: ", n, " points but ", y.size(), " values, expected equal counts");
  if (n < d + 2) input_error("local fit: ", n, " points, expected at least ", d + 2, " for ", d, " coordinate(s)");
  for (std::size_t k = 0; k < d; ++k)
    if (!(h[k] > 0) || !std::isfinite(h[k]) || !std::isfinite(z0[k]))
      input_error("local fit: coordinate ", k, " has bandwidth ", h[k], " at ", z0[k], ", expected a finite point and h > 0");
  Eigen::MatrixXd A(n, d + 1);
  Eigen::VectorXd b(n), w(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (z[i].size() != d) input_error("local fit: point ", i, " has ", z[i].size(), " coordinates, expected ", d);
    if (!std::isfinite(y[i])) input_error("local fit: point ", i, " has the value ", y[i], ", expected finite");
    double q = 0.0;
    for (std::size_t k = 0; k < d; ++k) {
      if (!std::isfinite(z[i][k])) input_error("local fit: point ", i, " coordinate ", k, " is ", z[i][k], ", expected finite");
      const double u = (z[i][k] - z0[k]) / h[k];
      q += u * u;
    }
    w(i) = std::exp(-0.5 * q);
    const double s = std::sqrt(w(i));
    A(i, 0) = s;
    for (std::size_t k = 0; k < d; ++k) A(i, k + 1) = s * (z[i][k] - z0[k]) / h[k];  // scaled: every column of order 1
    b(i) = s * y[i];
  }
  const Eigen::VectorXd beta = A.colPivHouseholderQr().solve(b);
  LocalFit out;
  out.value = beta(0);
  for (std::size_t k = 0; k < d; ++k) out.slope.push_back(beta(k + 1) / h[k]);
  const double sw = w.sum(), sw2 = w.squaredNorm();
  out.effective_n = sw2 > 0 ? sw * sw / sw2 : 0.0;
  out.rmse = sw > 0 ? std::sqrt((A * beta - b).squaredNorm() / sw) : NAN;
  return out;
}

}  // namespace demlab
