#pragma once
// The dimensionless micro groups of the monograph's dimensional analysis
// (eq. 58, 61) that studies vary and calibration solves for. Each law
// declares its groups in its schema (engine/laws/law_schema.hpp, GroupSpec:
// group = a · R^p / b, setting one of a, b from the other at mean radius R);
// for cimne_bonded they are kt_knc, knc_knt, knc_r_rn and rt_rn
// (`demlab laws cimne_bonded`). A raw parameter name may be given instead
// of a group: the raw values apply first, then the groups in the schema's
// order, each seeing the parameters the ones before it set.
#include <map>
#include <string>
#include <vector>

#include "engine/laws/law_schema.hpp"

namespace demlab {

// The names a law's study may vary: its groups, then its parameters.
std::vector<std::string> micro_group_names(const LawSchema& schema);

// The same over every registered law, for checking a study file before its
// material (and so its law) is known.
std::vector<std::string> all_micro_group_names();

// Throws InputError for an unknown name, a group that is not > 0, or a raw
// parameter outside its law's bounds.
LawParams apply_micro_groups(const LawSchema& schema, const LawParams& base, double mean_radius,
                             const std::map<std::string, double>& groups);

// The groups of a parameter set (the inverse map), for tables and fits;
// with the friction coefficient, under its own name, as studies vary it.
std::map<std::string, double> micro_groups_of(const LawSchema& schema, const LawParams& params, double mean_radius);

}  // namespace demlab
