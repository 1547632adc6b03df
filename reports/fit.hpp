#pragma once
// Least-squares fits for the report stage: the few model shapes the
// micro–macro relations of the monograph need (§4.6–4.10) and nothing more.
//   linear        y = c0 + c1 x                         (eq. 95–96: E/K_n against ν)
//   polynomial    y = Σ c_k x^k, degree given or chosen by leave-one-out
//                 cross-validation (K_T/K_n against (2ν−1)^4, Fig. 29/35)
//   hyperbola     y = 1/(a1 + a2 x), linearised (1/y = a1 + a2 x) for a
//                 start, then Gauss–Newton on y itself (eq. 107–108)
//   two_regime    rising then flat: y = c0 + c1 min(x, x_b) (Fig. 48–51:
//                 strength stops growing past a plateau)
// Every fit carries its coefficients by name, R² and adjusted R² on y, the
// residuals (y − ŷ, in input order) and a sentence saying how the model or
// degree was chosen, so a report can print what was done, not only numbers.
// Solves go through Eigen's column-pivoting QR on a scaled design matrix:
// stiffness groups such as K_n R/R_n reach 1e6, and a raw Vandermonde of
// degree 4 in them would be hopeless in double precision.
#include <string>
#include <utility>
#include <vector>

namespace demlab {

enum class FitModel { linear, polynomial, hyperbola, two_regime };

struct Fit {
  FitModel model = FitModel::linear;
  std::string formula;                       // e.g. "y = c0 + c1 x"
  std::vector<std::string> names;            // coefficient names, e.g. {"c0", "c1"}
  std::vector<double> coefficients;          // same order as names
  std::vector<std::pair<std::string, double>> derived;  // not free parameters (e.g. the plateau level)
  int parameters = 0;                        // free parameters (for adjusted R²)
  std::size_t n = 0;                         // data points used
  double r2 = 0.0;                           // 1 − SSE/SST on y
  double adj_r2 = 0.0;                       // 1 − (1 − R²)(n − 1)/(n − p)
  double rmse = 0.0;                         // √(SSE/n)
  std::vector<double> residuals;             // y_i − ŷ(x_i), input order
  std::string selection;                     // how the model/degree was chosen

  double operator()(double x) const;         // the fitted curve
  double coefficient(const std::string& name) const;  // throws std::out_of_range when absent
};

// All fits throw InputError when x and y differ in length, hold a non-finite
// value, or are too few / too degenerate (x constant) for the model.
Fit fit_linear(const std::vector<double>& x, const std::vector<double>& y);
Fit fit_polynomial(const std::vector<double>& x, const std::vector<double>& y, int degree);
// Tries degrees 1..max_degree (capped at n − 2 so that every candidate keeps
// residual degrees of freedom) and keeps the one with the least
// leave-one-out error (PRESS = Σ (e_i/(1 − h_ii))², exact for linear least
// squares, no refitting needed). A higher degree must lower PRESS by more
// than 1 % to win, so noise does not buy a wiggle. `selection` lists every
// candidate's PRESS.
Fit fit_polynomial_auto(const std::vector<double>& x, const std::vector<double>& y, int max_degree = 4);
// Needs y > 0 for the linearised start (points with y ≤ 0 are left out of the
// start only, and the selection says how many).
Fit fit_hyperbola(const std::vector<double>& x, const std::vector<double>& y);
// Scans the breakpoint over the data (at least 2 distinct x on the rising
// side and 1 on the flat side), solving the linear problem in (c0, c1) at
// each, then refines x_b by golden section between neighbouring data points.
Fit fit_two_regime(const std::vector<double>& x, const std::vector<double>& y);
// Linear, or two-regime when the data shows a plateau: two-regime wins when
// its small-sample AIC is lower by more than 2 (the usual "substantially
// better" margin) and its plateau is flatter than the rise before it.
Fit fit_linear_or_two_regime(const std::vector<double>& x, const std::vector<double>& y);

// 1 − SSE/SST of a model's predictions ŷ of y (1 for a constant y matched
// exactly, 0 for one missed): the R² every fit here reports, also for models
// fitted in a transformed space and judged on y itself (reports/envelope.hpp).
double r_squared(const std::vector<double>& y, const std::vector<double>& y_hat);

// Spearman's rank correlation of x and y (ties take their mean rank): +1 when
// y rises with x monotonically, −1 when it falls, near 0 when it does not
// follow x. NaN for fewer than 3 points or a constant x or y.
double spearman_rho(const std::vector<double>& x, const std::vector<double>& y);

// Kernel-weighted local linear regression (LOESS of degree 1, Gaussian
// kernel): a plane y ≈ β0 + β·(z − z0) fitted to the points z_i (rows of
// `z`, one coordinate each) with weights w_i = exp(−½ Σ_k ((z_ik − z0_k)/h_k)²),
// read at z0. It reads a set that varies several groups at once (a Latin
// hypercube) at one point of its space — a one-factor study's conditions —
// where no point need lie. effective_n = (Σw)²/Σw² counts the points that
// carry the value; rmse is the weighted residual's root mean square.
struct LocalFit {
  double value = 0.0;          // β0: the fitted y at z0
  std::vector<double> slope;   // β, one per coordinate
  double effective_n = 0.0;
  double rmse = 0.0;
};
// InputError when a row's length differs from z0's or h's, a value is not
// finite, a bandwidth is not > 0, or there are fewer points than
// coordinates + 2.
LocalFit fit_local_linear(const std::vector<std::vector<double>>& z, const std::vector<double>& y,
                          const std::vector<double>& z0, const std::vector<double>& h);

// The usual model name for a summary file: "linear", "polynomial", ...
const char* model_name(FitModel model);

}  // namespace demlab
