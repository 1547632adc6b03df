#pragma once
// Strength envelopes: σ1 at failure against the confining stress σ3, fitted
// by the two criteria rock mechanics reports a material with. Stresses here
// are compression positive (the rock-mechanics convention; the run files
// store compression negative), in Pa.
//
//   Mohr–Coulomb   σ1 = σc_MC + q σ3,  q = (1 + sin φ)/(1 − sin φ),
//                  c = σc_MC (1 − sin φ)/(2 cos φ) = σc_MC/(2 √q)
//                  linear least squares of σ1 on σ3; R² on σ1.
//   Hoek–Brown     σ1 = σ3 + σci (m_i σ3/σci + 1)^0.5   (intact rock, s = 1, a = 1/2)
//   (intact)       least squares on the usual linearisation (Hoek & Brown
//                  1997) y = (σ1 − σ3)² = m_i σci σ3 + σci²: intercept σci²,
//                  slope m_i σci; R² is then judged on σ1 itself, where the
//                  criterion is used, not on y.
// A tensile point (σ3 = −σt, σ1 = 0: a Brazilian or direct tension test)
// belongs to Hoek–Brown, whose curve reaches into tension; Mohr–Coulomb's
// straight line is a compression envelope and is fitted on σ3 ≥ 0 only
// (the caller chooses the points).
//
// Kept apart from the report so that `demlab calibrate` can fit the same
// criteria for its friction_angle and hoek_brown_mi targets.
#include <cstddef>
#include <vector>

#include "reports/fit.hpp"

namespace demlab {

struct MohrCoulombFit {
  double sigma_c = 0.0;  // σc_MC, the line's σ1 at σ3 = 0 [Pa]
  double q = 0.0;        // slope dσ1/dσ3 = (1 + sin φ)/(1 − sin φ) [-]
  double phi = 0.0;      // friction angle [rad]; negative when q < 1 (σ1 rises slower than σ3)
  double c = 0.0;        // cohesion [Pa]
  double r2 = 0.0;       // on σ1
  std::size_t n = 0;
  Fit line;              // the linear fit itself: residuals, RMSE

  double sigma1(double sigma3) const { return sigma_c + q * sigma3; }
};

struct HoekBrownFit {
  double sigma_ci = 0.0;  // uniaxial compressive strength of the intact rock [Pa]
  double m_i = 0.0;       // [-]
  double r2 = 0.0;        // on σ1
  double r2_linearised = 0.0;  // on y = (σ1 − σ3)², what the least squares minimised
  std::size_t n = 0;
  std::vector<double> residuals;  // σ1 − σ1_fit, input order

  // NaN below the curve's tensile end, σ3 < −σci/m_i, where it is not defined.
  double sigma1(double sigma3) const;
  // The criterion's uniaxial tensile strength, σ1 = 0: σt = σci (√(m_i² + 4) − m_i)/2 [Pa, positive].
  double sigma_t() const;
};

// The closed forms both ways, for tests and for callers that start from c, φ.
double mohr_coulomb_q(double phi);
double mohr_coulomb_sigma_c(double c, double phi);

// The criteria through two peaks, the uniaxial σc and one confined (σ3 > 0,
// σ1), solved for the parameter that is left: calibrate's two-test
// envelope. φ [rad] from q = (σ1 − σc)/σ3, sin φ = (q − 1)/(q + 1);
// m_i = ((σ1 − σ3)²/σc² − 1) σc/σ3 with σci = σc. NaN where the two points
// admit none (σ3 ≤ 0, q ≤ 0, σ1 − σ3 < σc).
double mohr_coulomb_phi_two_point(double sigma_c, double sigma3, double sigma1);
double hoek_brown_mi_two_point(double sigma_c, double sigma3, double sigma1);

// InputError when the lengths differ, a value is not finite, fewer than 2
// distinct σ3 are given (a line through one σ3 has no slope), or the slope
// q ≤ 0 (σ1 falling with σ3 has no friction angle).
MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& sigma3, const std::vector<double>& sigma1);

// InputError when the lengths differ, a value is not finite, fewer than 3
// points are given (two fix both parameters exactly, so R² would say
// nothing), fewer than 2 distinct σ3, or the linearisation gives no real
// criterion (intercept σci² ≤ 0, or m_i ≤ 0).
HoekBrownFit fit_hoek_brown(const std::vector<double>& sigma3, const std::vector<double>& sigma1);

}  // namespace demlab
