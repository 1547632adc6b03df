#pragma once
// The monograph's stated micro–macro numbers (§4.6–4.7, figures 23–55)
// beside the same quantities read off a set of demlab runs (a relation
// atlas), one row each, so that a reader sees where demlab reproduces the
// seed and where it does not.
//
// The seed studied one factor at a time; an atlas varies all groups at once
// (a Latin hypercube). Each row therefore says how its value was read:
//   elastic rows   over every run of the test, as the seed's regressions:
//                  E/K_n = c0 + c1 ν (fig. 34; values at ν = 0 and ½, R²);
//                  K_T/K_n = c (2ν − 1)⁴ through the origin (fig. 35; c is
//                  K_T/K_n at ν = 0, R²); the mean E/K_n over the runs with
//                  K_T/K_n ≥ kAsymptoteKtKn (the asymptote of fig. 23, 30, 33)
//   strength rows  a local linear fit (fit_local_linear) over the
//                  compression/tension pairs in (ln K_n R/R_n, ln K_T/K_n,
//                  ln R_T/R_n, μ), read at the seed's conditions of the
//                  figure: K_T/K_n = 1, R_T/R_n = 10, μ = 0.839 and
//                  K_n R/R_n = 1000 (fig. 46–51) or 100, the seed's low end,
//                  raised to the set's lowest when the set starts above it
//                  (fig. 42–45: "as K_n decreases"); bandwidth a fifth of
//                  each group's range over the set. A group the set holds
//                  fixed is left out of the fit and named in the estimator.
// A row differs when demlab's value lies more than kSeedTolerance (relative)
// outside the seed's stated value or range.
//
// Groups as in reports/relations.hpp (2D: E/K_n, σ R/R_n; K_n = K_nc in
// compression, K_nt in tension; E and ν plane-strain converted). Only 2D
// runs enter the rows: the seed's figures are of discs.
#include <string>
#include <vector>

#include "reports/extract.hpp"
#include "reports/fit.hpp"

namespace demlab {

constexpr double kSeedTolerance = 0.10;
constexpr double kAsymptoteKtKn = 3.0;

// The seed's conditions of its strength figures 42–55.
struct SeedPoint {
  double kn_r_rn = 1000.0, kt_kn = 1.0, rt_rn = 10.0, mu = 0.839;
};

struct SeedRow {
  std::string id;        // stable key, e.g. "E_Kn_at_nu0.compression"
  std::string quantity;  // what is compared, in words
  std::string source;    // where the seed states it
  double seed_lo = 0.0, seed_hi = 0.0;  // the stated value, or the ends of a stated range
  double demlab = 0.0;                  // NaN when not evaluated (skipped says why)
  std::string estimator;                // how demlab's value was read
  double points = 0.0;                  // runs (elastic rows) or effective points (local fits) behind it
  double difference = 0.0;              // (demlab − nearest stated end)/that end; 0 inside the range
  bool differs = false;                 // |difference| > kSeedTolerance
  std::string skipped;
};

struct SeedComparison {
  std::size_t compression_runs = 0, tension_runs = 0, pairs = 0;
  std::vector<SeedRow> rows;
  std::vector<std::string> notes;
  // The regressions behind the elastic rows, index 0 compression, 1 tension;
  // fitted = false when too few runs.
  Fit e_nu[2], kt_nu4[2];
  bool e_nu_fitted[2] = {false, false}, kt_nu4_fitted[2] = {false, false};
};

// The 2D runs of `runs` against the seed; runs of another dimension are
// left out with a note.
SeedComparison compare_with_seed(const std::vector<RunProperties>& runs);

// The local fit of a strength group over the pairs at the seed's point with
// one group moved along its axis: what the seed's one-factor figures draw.
// group: "kn_r_rn", "rt_rn" or "mu"; output: "sc" (σc R/R_n), "st" (σt R/R_n)
// or "ratio" (σc/σt). NaN where the point lies outside the set or too few
// points carry it.
struct SeedCurve {
  std::vector<double> x, y;
};
SeedCurve seed_strength_curve(const std::vector<RunProperties>& runs, const std::string& group,
                              const std::string& output, const std::vector<double>& xs);

}  // namespace demlab
