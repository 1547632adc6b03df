#pragma once
// `demlab estimate`: micro parameters for a material's E and ν (and, given,
// σc and σt) at once, without a virtual test — the monograph's Table 1 as a
// command, and calibrate's first guess on its own. It inverts demlab's
// fitted relations (study/relation_table.hpp, the same first_guess and the
// same choice of the plain law or its strength extension that calibrate
// makes) and puts the monograph's closed forms beside them
// (study/seed_relations.hpp). A target beyond the table's range is clamped
// to its edge and said so: the estimate never extrapolates.
//
// The law's parameters outside the relations (μ, ξ, …) come from the
// relation table when it holds them at one value (the relations were
// measured there), else from the embedded default material (the material of
// the shipped tables' sweeps), else from the law's defaults.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "materials/material_file.hpp"
#include "study/relation_table.hpp"
#include "study/seed_relations.hpp"
#include "study/strength_model.hpp"

namespace demlab {

struct EstimateRequest {
  double E = NAN, nu = NAN;            // [Pa], [-]
  double sigma_c = NAN, sigma_t = NAN;  // [Pa]; both or neither
  int dim = 2;
  std::string law;                      // "": the embedded default material's (cimne_bonded)
  std::string relations = "auto";       // "auto": the shipped materials/relations_<dim>d.csv (or its extension's)
  double radius = NAN;                  // reference radius of the parameters [m]; NaN: the default material's
  double density = NAN;                 // [kg/m³] for the material file; NaN: the default material's
  std::string name = "estimate";        // the material file's name
  ExtensionMode extension = ExtensionMode::automatic;
};

struct Estimate {
  EstimateRequest request;  // with the defaults filled in
  StrengthModel model;
  RelationTable table;
  FirstGuess guess;           // at the table's reference radius
  LawParams params;           // the estimate, at request.radius
  std::map<std::string, std::string> origin;  // where each parameter outside the relations came from
  SeedTable1 seed;
  std::vector<std::string> warnings;  // a clamped target, and what it costs
  bool strengths = false;             // σc, σt given: R_n, R_T estimated and a material file can be written
};

// The check stage, before any work: InputError for E ≤ 0, ν outside
// (−1, 0.5), one strength without the other, σc ≤ σt, --dim not 2 or 3, an
// unknown law or one without the relations' five roles, a radius or
// density ≤ 0. Returns the request with its defaults filled in.
EstimateRequest check_estimate(const EstimateRequest& request);

// The estimate (check_estimate first). InputError for a relation table that
// is missing or malformed, or none shipping for the dimension and model.
Estimate estimate(const EstimateRequest& request);

// The material file `calibrate` and `run` read: the targets as its macro,
// the estimate as its parameters (for --dim 3 as params_3d, with params the
// 2D estimate of the shipped 2D table, every material file needing them),
// and notes saying it is an estimate. InputError without σc and σt (a
// material file's macro needs them).
MaterialFile estimated_material(const Estimate& e);

// The terminal's table: targets, the table and model, the range of validity,
// each parameter with its unit from the relations and from the monograph.
std::string estimate_text(const Estimate& e);

}  // namespace demlab
