#pragma once
// One material's macro properties from its compression and tension runs
// (the `material` report), and the rule that says whether a set of runs is
// one material at all (by which a set without --kind gets this report or
// the relations report: reports/registry.cpp).
//
// Same material: the runs share the dimension, the contact law and the micro
// parameters as the material file states them, i.e. at its reference radius
// R0. A protocol scales the micro parameters to each specimen's own mean
// radius R (eq. 58–63, materials/material_file.hpp micro_at_radius), and R
// follows the seed, so the param.* of two seeds differ; they are compared
// after scaling back by (R0/R)^e, e the law's radius exponent, to a relative
// 1e-9 (round-off; another material file differs by far more). The macro
// targets (meta.target_*) and the density are expected to agree as well;
// when they do not, the runs are still one material (the targets do not
// enter the simulation, the density only its inertia) and the report says so.
//
// Each property is extracted per run (reports/extract.hpp) and then
// summarised over the runs that have it: the mean and the sample standard
// deviation (n − 1; none for a single run). E', ν', E, ν are the compression
// runs' (as a material file's macro E and ν are), E_tension and ν_tension
// the tension runs'; σc/σt is the ratio of the means with its spread by
// first-order propagation, r √((s_c/σc)² + (s_t/σt)²), when both tests have
// a spread. The elastic limit is extract's: the stress at the first
// significant bond failure (1 % of the initial bonds).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"
#include "reports/extract.hpp"

namespace demlab {

// The micro parameters of a run as its material file states them (at the
// reference radius): param.* scaled by (R0/R)^e with R = meta.mean_radius,
// R0 = meta.reference_radius. Unscaled when either radius is missing or the
// law is not registered here (then two seeds compare as different).
std::map<std::string, double> reference_params(const RunRecord& run);

// "" when a and b are one material (dimension, law, reference micro
// parameters), else what differs, e.g. "param.kt: 5e+09 against 6e+09".
std::string material_difference(const RunRecord& a, const RunRecord& b);
// What else differs between runs of one material (targets, density, name);
// "" when nothing does.
std::string target_difference(const RunRecord& a, const RunRecord& b);

struct SampleStat {
  double mean = 0.0;
  double sd = 0.0;         // sample standard deviation (n − 1); NaN when n < 2
  std::size_t n = 0;       // finite values used
  std::vector<double> values;
  std::vector<std::string> sources;
};
// Over the finite values; mean NaN when there are none.
SampleStat sample_stat(const std::vector<double>& values, const std::vector<std::string>& sources = {});

// One summarised property of the material.
struct MaterialProperty {
  const char* key;    // summary.json key
  const char* label;  // for tables, e.g. "σc"
  const char* unit;   // "Pa" or "1"
  const char* from;   // "compression runs", "tension runs", "both"
  SampleStat stat;
};

struct MaterialSummary {
  std::size_t compression_runs = 0, tension_runs = 0;
  std::vector<MaterialProperty> properties;  // in the order of the report's table
  std::vector<std::string> notes;

  const MaterialProperty& get(const std::string& key) const;  // throws std::out_of_range
};

MaterialSummary summarise_material(const std::vector<RunProperties>& runs);

}  // namespace demlab
