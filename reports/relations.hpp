#pragma once
// The micro–macro relations over a set of runs (DESIGN.md §4, monograph
// §4.6–4.10): the dimensionless groups of each run, the fitted relations
// (E/K_n and ν against K_T/K_n, E/K_n against ν, K_T/K_n against (2ν−1)^4,
// strength against K_n R/R_n and R_T/R_n, σc/σt against R_T/R_n) and the
// monograph's analytic relations (eq. 91–94, 97–99, 104, 111–115) evaluated
// on the same data with their error, flagged beyond kAnalyticTolerance.
//
// The validity each analytic relation is checked against, from its
// derivation (monograph §4.10):
//   eq. 91–94   the limit ν → 0: taken as ν ≤ 0.05, where eq. 97's factor
//               1 − 2ν is within 10 % of 1 (both ν of a pair)
//   eq. 97, 104 the line between the end points ν = 0 and ν = 1/2: 0 ≤ ν < 1/2
//   eq. 98, 99  the same, and σc ≫ σt (stated for eq. 99; eq. 98 vanishes at
//               σc = σt): taken as σc ≥ 2 σt
//   eq. 111–115 eq. 109–110 are the hyperbola eq. 107 expanded to first order
//               about K_T/K_n = 0, where ν = 1/2: taken as ν ≥ 0.4, where the
//               expansion errs by at most (1/ν − 2)²/4 ≈ 6 %; and σc > σt
//
// E and ν are the true constants (plane-strain converted in 2D), as in the
// monograph's relations. K_n is the normal stiffness of the test: K_nc for a
// compression run, K_nt for a tension run. Groups are written for 2D, where
// K is a modulus [N/m²] and R_n a force per thickness [N/m]; in 3D (K [N/m],
// R_n [N]) the same groups are made dimensionless with one more factor of
// the mean radius R:
//   stiffness group  E/K_n (2D)      E R/K_n (3D)
//   strength group   σ R/R_n (2D)    σ R²/R_n (3D)
//   K_n R/R_n, K_T/K_n, R_T/R_n      dimensionless in both
// Every analytic relation keeps its form under this scaling (each side of
// eq. 91, 92, 97, 98, 113, 114 gains the same factor R).
//
// Scan typos read as meant (beyond those DESIGN.md lists): eq. 93's
// denominator prints E_comp/K_nt where eq. 91–92 give E_tracc/K_nt; the text
// before eq. 104 solves eq. 97 as σc = (1 − 2ν) E R_n/(K_nc R), which is
// σc = E R_n/((1 − 2ν) K_nc R), and eq. 104 as printed follows from the
// latter; eq. 108 prints ν_comp, K_nc for ν_tracc, K_nt; eq. 115 prints σ_e
// and E_trace for σ_c and E_tracc. Eq. 104 leaves the scalar a_o
// (τ = (1 − a_o) σc) open: it is fitted by least squares on the data.
//
// Relations that need both tests (eq. 92–94, 98, 99, 111–115, σc/σt) pair a
// compression run with a tension run of the same dimension and micro
// parameters (param.*), in input order when several share them.
#include <string>
#include <utility>
#include <vector>

#include "engine/laws/law_schema.hpp"
#include "reports/extract.hpp"
#include "reports/fit.hpp"

namespace demlab {

// The groups of one run; NaN where a parameter it needs is absent.
struct RunGroups {
  double stiffness = 0.0;  // E/K_n (2D), E R/K_n (3D)
  double strength = 0.0;   // σ R/R_n (2D), σ R²/R_n (3D), σ = the run's peak
  double kt_kn = 0.0;      // K_T/K_n
  double kn_r_rn = 0.0;    // K_n R/R_n
  double rt_rn = 0.0;      // R_T/R_n
  double knc_knt = 0.0;    // K_nc/K_nt
};
RunGroups groups_of(const RunProperties& run);

// The run's micro parameter of a role in its law's schema (μ: ParamRole::friction);
// NaN when the law is not registered here or has no parameter of that role.
double micro_param(const RunProperties& run, ParamRole role);

// Analytic values drawn beside a fitted relation, at the relation's x.
struct Overlay {
  std::string label;  // e.g. "eq. 97"
  std::vector<double> x, y;
};

// A relation with fewer points than this is neither fitted nor drawn: two
// points fix any line with R² = 1, one point fixes nothing.
constexpr std::size_t kMinFitPoints = 3;

struct Relation {
  std::string id;       // stable key, e.g. "E_Kn_vs_nu.compression"
  std::string test;     // "compression", "tension" or "pair"
  std::string title;    // enhanced text for the figure
  std::string x_label, y_label;
  std::vector<double> x, y;
  std::vector<std::string> sources;
  bool fitted = false;
  Fit fit;
  std::string skipped;  // why there is no fit (too few points, x constant, ...)
  std::vector<Overlay> overlays;
  bool logx = false;    // drawn on a logarithmic x axis (a group swept over decades)
  bool drawn() const { return x.size() >= kMinFitPoints; }  // worth a figure
};

// How closely each output of the compression/tension pairs follows each
// micro group that varies over the set, by Spearman's rank correlation ρ. A
// sweep that varies several groups at once (a Latin hypercube) reads here
// which group drives σc/σt, E/K_nc, ν and σt R/R_n. The groups are the
// law's ratio groups and its optional parameters that vary over the set
// (those with a default: the strength extensions kr, mr, the interaction
// range, ...), each of the latter drawn against the four outputs.
struct GroupInfluence {
  std::string group;   // "K_T/K_nc", "R_T/R_n", "K_nc R/R_n", "K_nc/K_nt", or an optional parameter's name
  std::string output;  // "σc/σt", "E/K_nc", "ν", "σt R/R_n"
  double rho = 0.0;
  std::size_t n = 0;
};

// An analytic relation "holds" on the data when its mean relative error is
// at most this; beyond it the check is flagged, and says whether data lie
// outside the relation's stated validity (then the error is expected) or all
// inside it (then the relation does not hold for these runs).
constexpr double kAnalyticTolerance = 0.25;

enum class AnalyticFlag { ok, outside_validity, does_not_hold };
const char* flag_name(AnalyticFlag f);  // "ok", "outside_validity", "does_not_hold"

struct AnalyticCheck {
  std::string eq;         // "91", "92", ...
  std::string statement;  // the relation as written, simulated side first
  std::string scope;      // "compression runs" or "compression/tension pairs"
  std::string validity;   // where the monograph's derivation holds, as checked here
  std::vector<double> simulated, analytic;
  std::vector<std::string> sources;
  std::size_t outside_validity = 0;  // data points outside `validity`
  AnalyticFlag flag = AnalyticFlag::ok;
  double mean_abs_rel_error = 0.0;  // mean |analytic − simulated|/|simulated|
  double max_abs_rel_error = 0.0;
  std::vector<std::pair<std::string, double>> fitted;  // coefficients fitted on the data (a_o of eq. 104)
  std::string skipped;  // why it was not evaluated
};

struct RelationStudy {
  int dim = 2;
  std::size_t compression_runs = 0, tension_runs = 0, pairs = 0;
  std::vector<Relation> relations;
  std::vector<AnalyticCheck> analytic;
  std::vector<GroupInfluence> influence;  // empty when fewer than 3 pairs or no group varies
  std::vector<std::string> notes;  // left-out runs (other dimension), unpaired runs
};

// Compression runs paired with tension runs of the same micro parameters
// (param.*), a partner of the same specimen seed first (a sweep on several
// packings per sample), else the next in input order.
struct RunPairs {
  std::vector<std::pair<const RunProperties*, const RunProperties*>> pairs;  // (compression, tension)
  std::size_t unpaired_compression = 0, unpaired_tension = 0;
};
RunPairs pair_runs(const std::vector<const RunProperties*>& runs);

// All runs must be of one dimension; runs of another dimension than the
// first are left out with a note.
RelationStudy study_relations(const std::vector<RunProperties>& runs);

}  // namespace demlab
