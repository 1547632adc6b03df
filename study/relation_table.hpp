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
#include <string>
#include <vector>

#include "engine/laws/contact_law.hpp"
#include "materials/material_file.hpp"

namespace demlab {

struct RelationTable {
  std::string path;
  int rows = 0;                      // rows used (both tests ok)
  double a[2], b[2], c[3], d[3];     // coefficients, as above
  double x_lo, x_hi, y_lo, y_hi;     // ranges of x and y over the rows used
  double reference_radius = 0.0;     // R of the table's material [m]
};

// Reads and fits a results.csv of a sweep of `law`, whose columns bear the
// law's names for the roles the relations are written in (normal, tension
// and shear stiffness, tensile and shear strength); InputError naming the
// file for a missing file or column, a non-number, or fewer than 6 usable rows.
RelationTable load_relation_table(const std::string& path, double reference_radius, const std::string& law);

struct FirstGuess {
  LawParams params;
  double kt_knc = 0.0, rt_rn = 0.0;
  bool clamped_kt = false, clamped_rt = false;  // a target asked for more than the table covers
};

// The first guess for the material's targets, from `start`'s other
// parameters (knc/knt ratio, mu, xi, ...), at the material's reference radius.
FirstGuess first_guess(const RelationTable& t, const MaterialFile& m, const LawParams& start);

// materials/relations_<dim>d.csv beside the other shipped materials, or "" if none ships.
std::string shipped_relation_table(int dim);

}  // namespace demlab
