#pragma once
// The shipped relation table (materials/relations_2d.csv, a sweep's
// results.csv) and the first guess `calibrate` draws from it.
//
// Over the table's rows with a compression and a tension result, four
// least-squares relations in the groups x = ln(K_T/K_nc), y = ln(R_T/R_n):
//   ν                  = a0 + a1 x                  (ν falls as K_T/K_nc rises, eq. 107)
//   E / K_nc           = b0 + b1 x                  (eq. 95–97)
//   ln(σc/σt)          = c0 + c1 y + c2 x           (the strength ratio, eq. 111–115)
//   σt R / R_n         = d0 + d1 y + d2 x           (the strength scale)
// inverted in that order for the targets: x from ν, K_nc from E, y from
// σc/σt, R_n from σt. x and y are clamped to the range the table covers, so
// the guess never extrapolates; K_nc/K_nt is kept from the material.
//
// A table of a sweep that also varied the law's strength extension (e.g.
// materials/relations_moment_2d.csv over kr and mr) adds one term e_k ln(p_k)
// per extension parameter p_k to each of the four relations; the guess is
// then made at the extension values of the starting parameters.
//
// Without strength targets (σc or σt not given, `demlab estimate --E --nu`)
// only the elastic half is inverted: K_nc, K_nt and K_T.
#include <string>
#include <vector>

#include "engine/laws/contact_law.hpp"
#include "materials/material_file.hpp"
#include "study/strength_model.hpp"

namespace demlab {

struct RelationTable {
  std::string path;
  int rows = 0;                      // rows used (both tests ok)
  // Coefficients as above, each followed by one per extension parameter.
  std::vector<double> a, b, c, d;
  std::vector<std::string> extension;  // the extension parameters the table varies, in coefficient order
  double x_lo, x_hi, y_lo, y_hi;       // ranges of x and y over the rows used
  double ratio_max = 0.0;              // the largest σc/σt of the rows used
  double reference_radius = 0.0;       // R of the table's material [m]
  // The law's other parameters (not the five the relations are written in,
  // nor a varied extension) the table holds at one value over the rows used,
  // e.g. mu = 0.5: the relations were measured there.
  LawParams fixed;
  double knc_knt = NAN;  // K_nc/K_nt when the rows hold it at one value, else NaN
};

// Reads and fits a results.csv of a sweep of `law`, whose columns bear the
// law's names for the roles the relations are written in (normal, tension
// and shear stiffness, tensile and shear strength); InputError naming the
// file for a missing file or column, a non-number, or fewer than 6 usable rows.
RelationTable load_relation_table(const std::string& path, double reference_radius, const std::string& law);

struct FirstGuess {
  LawParams params;
  double kt_knc = 0.0, rt_rn = 0.0;             // rt_rn NaN: no strength targets, R_n and R_T left as in start
  bool clamped_kt = false, clamped_rt = false;  // a target asked for more than the table covers
  // What the fitted relations give at the guess (the target unless clamped)
  // and their reach: ν at the ends of the table's K_T/K_nc range, σc/σt at
  // the ends of its R_T/R_n range (at the guess's K_T/K_nc).
  double nu_fit = 0.0, ratio_fit = 0.0;
  double nu_lo = 0.0, nu_hi = 0.0, ratio_lo = 0.0, ratio_hi = 0.0;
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
// dimension, or of 2D when none ships for it (the source then says so).
PlainReach plain_reach(int dim, double reference_radius, const std::string& law);

}  // namespace demlab
