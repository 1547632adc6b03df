#pragma once
// The shipped relation table (materials/relations_2d.csv, a sweep's
// results.csv) and the first guess `calibrate` draws from it.
//
// Over the table's rows with a compression result and a tension peak, four
// least-squares relations in the groups x = ln(K_T/K_nc), y = ln(R_T/R_n),
// z = ln(K_nc R/R_n) and μ:
//   ν                  = P_a(x, z, μ)               (ν falls as K_T/K_nc rises, eq. 107)
//   E / K_nc           = P_b(x, z, μ)               (eq. 95–97)
//   ln(σc/σt)          = P_c(y, x, z, μ)            (the strength ratio, eq. 111–115)
//   σt R / R_n         = P_d(y, x, z, μ)            (the strength scale)
// each P a polynomial. A table of fewer than 100 rows (every table but the
// atlas) keeps the linear relations in x and y alone, ν = a0 + a1 x, ...;
// from 100 rows z and μ enter where the rows vary them, and the degree is the lowest of 1–3 within 2 % of the best 10-fold
// cross-validated error, folds by sample, so that the curvature of ν and the
// strengths over the atlas's decades (K_T/K_nc 0.01–4) is followed and
// noise is not. z enters the elastic relations too: on the 2D atlas E/K_nc
// reads 5 % above the x-μ fit at K_nc R/R_n ≈ 100 and 2–3 % below it from
// 3,000 up (the modulus is read over a strain window that strong bonds
// stretch). The relations are inverted in that order for the targets: x from
// ν, K_nc from E, then y and z together from σc/σt and σt (R_n sets z and
// σt R/R_n at once), the two halves in turn until z settles; without
// strength targets z is the start's R_n's. Every group is clamped to the range the table
// covers, so the guess never extrapolates; K_nc/K_nt is kept from the material.
//
// A table of a sweep that also varied the law's strength extension (e.g.
// materials/relations_moment_2d.csv over kr and mr) adds the groups ln(p_k)
// per extension parameter p_k to each of the four relations; the guess is
// then made at the extension values of the starting parameters, as it is
// at the starting μ when the table varies μ.
//
// Without strength targets (σc or σt not given, `demlab estimate --E --nu`)
// only the elastic half is inverted: K_nc, K_nt and K_T.
#include <string>
#include <vector>

#include "engine/laws/contact_law.hpp"
#include "materials/material_file.hpp"
#include "study/strength_model.hpp"

namespace demlab {

// The groups the relations are written in, in this order, then ln(p_k) per extension parameter.
enum RelationGroup : int { kGroupX = 0, kGroupY = 1, kGroupZ = 2, kGroupMu = 3, kGroupExtension = 4 };

// One fitted relation: Σ_k coef[k] Π_g group_g ^ powers[k][g].
struct FittedRelation {
  std::vector<std::vector<int>> powers;  // per term, the power of each group (RelationGroup order)
  std::vector<double> coef;
  int degree = 1;
  double rms = NAN;     // residual over the rows
  double cv_rms = NAN;  // its 10-fold cross-validated counterpart (NaN: the degree was not chosen by it)
  double at(const std::vector<double>& groups) const;
  double slope(const std::vector<double>& groups, int group) const;  // ∂/∂group
  double operator[](size_t term) const { return coef[term]; }
};

struct RelationTable {
  std::string path;
  int rows = 0;     // rows used (a compression result and a tension peak)
  int samples = 0;  // their distinct samples (a sweep's rows are samples × packings)
  std::string size() const;  // "16 samples", or "200 samples × packings, 600 rows"
  // ν, E/K_nc, ln(σc/σt), σt R/R_n as above. At degree 1 the terms are
  // 1, x, (z), (μ), ln p_k... for a and b and 1, y, x, (z), (μ), ln p_k... for c and d.
  FittedRelation a, b, c, d;
  std::vector<std::string> extension;  // the extension parameters the table varies, in group order
  bool varies_z = false, varies_mu = false;
  double x_lo, x_hi, y_lo, y_hi;        // ranges of x and y over the rows used
  double z_lo = NAN, z_hi = NAN;        // of z, when the table varies it
  double mu_lo = NAN, mu_hi = NAN;      // of μ, when the table varies it
  double ratio_max = 0.0;               // the largest σc/σt of the rows used
  double reference_radius = 0.0;        // R of the table's material [m]
  // The law's other parameters (not the five the relations are written in,
  // nor a varied group) the table holds at one value over the rows used,
  // e.g. mu = 0.5: the relations were measured there.
  LawParams fixed;
  double knc_knt = NAN;  // K_nc/K_nt when the rows hold it at one value, else NaN
};

// Reads and fits a results.csv of a sweep of `law`, whose columns bear the
// law's names for the roles the relations are written in (normal, tension
// and shear stiffness, tensile and shear strength). A row counts when its
// compression has a result (compression.ok) and its tension a peak (a
// tension run without a linear part still has one). InputError naming the
// file for a missing file or column, a non-number, or fewer than 6 usable rows.
RelationTable load_relation_table(const std::string& path, double reference_radius, const std::string& law);

struct FirstGuess {
  LawParams params;
  double kt_knc = 0.0, rt_rn = 0.0;             // rt_rn NaN: no strength targets, R_n and R_T left as in start
  bool clamped_kt = false, clamped_rt = false;  // a target asked for more than the table covers
  bool clamped_mu = false;                      // the start's μ lies outside a table that varies it
  bool clamped_rn = false;  // σt at this E needs a K_nc R/R_n beyond a table that varies it: R_n where the relations come closest
  // What the fitted relations give at the guess (the target unless clamped)
  // and their reach: ν over the table's K_T/K_nc range, σc/σt over its
  // R_T/R_n range (at the guess's K_T/K_nc and K_nc R/R_n).
  double nu_fit = 0.0, ratio_fit = 0.0;
  double nu_lo = 0.0, nu_hi = 0.0, ratio_lo = 0.0, ratio_hi = 0.0;
  // The relations' local slopes there, dν/dln(K_T/K_nc) and
  // dln(σc/σt)/dln(R_T/R_n) (calibrate's secant steps start from them).
  double nu_slope = NAN, ratio_slope = NAN;
};

// The first guess for the material's targets, from `start`'s other
// parameters (knc/knt ratio, mu, xi, the extension's values), at the
// material's reference radius. InputError when the table varies an extension
// parameter that `start` lacks or has at a value ≤ 0.
FirstGuess first_guess(const RelationTable& t, const MaterialFile& m, const LawParams& start);

// materials/relations_<dim>d.csv beside the other shipped materials (with
// extended: relations_moment_<dim>d.csv, the sweep with the moment-carrying
// bonds on), or "" if none ships.
std::string shipped_relation_table(int dim, bool extended = false);

// The table a first guess reads for the option `--relations` (calibrate,
// estimate): "auto" the shipped one of the dimension and model, else the path given.
std::string relation_table_path(const std::string& option, int dim, bool extended);

// The plain law's reach in σc/σt, from the shipped plain table of the
// dimension, or of 2D when none ships for it (the source then says so), and
// the extension's, from the shipped moment table of the dimension (0 when none ships).
StrengthReach strength_reach(int dim, double reference_radius, const std::string& law);

}  // namespace demlab
