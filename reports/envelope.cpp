#include "reports/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

void check_points(const char* what, const std::vector<double>& s3, const std::vector<double>& s1, std::size_t min_n) {
  if (s3.size() != s1.size())
    input_error(what, " fit: ", s3.size(), " sigma_3 values but ", s1.size(), " sigma_1 values, expected equal lengths");
  for (std::size_t i = 0; i < s3.size(); ++i)
    if (!std::isfinite(s3[i]) || !std::isfinite(s1[i]))
      input_error(what, " fit: point ", i, " is (sigma_3 = ", s3[i], ", sigma_1 = ", s1[i], "), expected finite values");
  if (s3.size() < min_n) input_error(what, " fit: ", s3.size(), " points, expected at least ", min_n);
  std::vector<double> d(s3);
  std::sort(d.begin(), d.end());
  const auto distinct = std::unique(d.begin(), d.end()) - d.begin();
  if (distinct < 2)
    input_error(what, " fit: ", distinct, " distinct sigma_3 value(s), expected at least 2 (a slope needs two confinements)");
}

}  // namespace

double mohr_coulomb_q(double phi) { return (1 + std::sin(phi)) / (1 - std::sin(phi)); }
double mohr_coulomb_sigma_c(double c, double phi) { return 2 * c * std::cos(phi) / (1 - std::sin(phi)); }

double mohr_coulomb_phi_two_point(double sigma_c, double sigma3, double sigma1) {
  const double q = (sigma1 - sigma_c) / sigma3;
  if (!(sigma3 > 0) || !(q > 0)) return NAN;
  return std::asin((q - 1) / (q + 1));
}

double hoek_brown_mi_two_point(double sigma_c, double sigma3, double sigma1) {
  const double d = (sigma1 - sigma3) / sigma_c;
  if (!(sigma3 > 0) || !(sigma_c > 0) || !(d >= 1)) return NAN;
  return (d * d - 1) * sigma_c / sigma3;
}

MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& sigma3, const std::vector<double>& sigma1) {
  check_points("Mohr-Coulomb", sigma3, sigma1, 2);
  MohrCoulombFit m;
  m.line = fit_linear(sigma3, sigma1);
  m.sigma_c = m.line.coefficient("c0");
  m.q = m.line.coefficient("c1");
  if (!(m.q > 0))
    input_error("Mohr-Coulomb fit: slope q = dsigma_1/dsigma_3 = ", m.q,
                ", expected > 0 (sigma_1 falling with sigma_3 has no friction angle)");
  // q = (1 + s)/(1 − s) inverted; c = σc (1 − sin φ)/(2 cos φ) = σc/(2√q) is the same number without φ's round-off.
  m.phi = std::asin((m.q - 1) / (m.q + 1));
  m.c = m.sigma_c / (2 * std::sqrt(m.q));
  m.r2 = m.line.r2;
  m.n = m.line.n;
  return m;
}

double HoekBrownFit::sigma1(double s3) const {
  const double a = m_i * s3 / sigma_ci + 1;
  return a >= 0 ? s3 + sigma_ci * std::sqrt(a) : std::numeric_limits<double>::quiet_NaN();
}

double HoekBrownFit::sigma_t() const { return sigma_ci * (std::sqrt(m_i * m_i + 4) - m_i) / 2; }

HoekBrownFit fit_hoek_brown(const std::vector<double>& sigma3, const std::vector<double>& sigma1) {
  check_points("Hoek-Brown", sigma3, sigma1, 3);
  std::vector<double> y(sigma3.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = (sigma1[i] - sigma3[i]) * (sigma1[i] - sigma3[i]);
  const Fit line = fit_linear(sigma3, y);
  const double a = line.coefficient("c0"), b = line.coefficient("c1");
  if (!(a > 0))
    input_error("Hoek-Brown fit: the linearisation's intercept sigma_ci^2 = ", a,
                " Pa^2, expected > 0 (these points fit no intact-rock criterion)");
  HoekBrownFit h;
  h.sigma_ci = std::sqrt(a);
  h.m_i = b / h.sigma_ci;
  if (!(h.m_i > 0))
    input_error("Hoek-Brown fit: m_i = ", h.m_i, ", expected > 0 (sigma_1 - sigma_3 must grow with sigma_3)");
  h.n = line.n;
  h.r2_linearised = line.r2;
  std::vector<double> fitted(sigma3.size());
  h.residuals.resize(sigma3.size());
  for (std::size_t i = 0; i < fitted.size(); ++i) {
    fitted[i] = h.sigma1(sigma3[i]);
    // A point beyond the curve's tensile end has no σ1 on it: judged against σ1 = σ3 there (the curve's end).
    if (!std::isfinite(fitted[i])) fitted[i] = sigma3[i];
    h.residuals[i] = sigma1[i] - fitted[i];
  }
  h.r2 = r_squared(sigma1, fitted);
  return h;
}

}  // namespace demlab
