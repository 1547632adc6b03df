#pragma once
// Extraction of a run's macro properties (monograph §4.5): the apparent
// modulus E' = Δσ/Δε and Poisson ratio ν' = −Δε_lat/Δε_ax by least squares
// on the linear part of the loading curve, the peak stress (σc of a
// compression run, σt of a tension run) with its strain, and the elastic
// limit (stress and strain at the first significant bond failure, which the
// gap checks of §4.4 need). 2D runs are plane strain and are converted to the
// true E, ν (DESIGN.md §4); 3D runs give E, ν directly.
//
// This module reads only a RunRecord in memory, never a file, so the same
// code serves a run file just read, a run a protocol still holds, and the
// synthetic curves of the tests.
//
// Sign convention (engine/io/run_file.hpp): tension positive. Internally the
// loading curve is folded onto the loading direction (s = −1 for
// compression, +1 for tension) so that the peak is a maximum of s·σ in both
// tests; reported strengths are magnitudes, reported strains keep their sign.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"

namespace demlab {

enum class TestKind { compression, tension };
const char* test_name(TestKind t);

struct ExtractOptions {
  // "First significant bond failure": the first record where the bonds
  // broken since the start reach max(min_broken, failure_fraction × initial).
  // One bond alone is noise in a random packing; 1 % of them is damage.
  double failure_fraction = 0.01;
  double min_broken = 1;
  // The stress window, as fractions of the peak |σ| on the rising branch: the
  // fallback when no bond series exists or when too few points precede the
  // first failure; its lower bound also trims the start-up toe (the first
  // records, before the boundaries have engaged the specimen) from the
  // bond-based window.
  double window_lo = 0.10;
  double window_hi = 0.50;
  enum class Window { automatic, before_failure, stress } window = Window::automatic;
  std::size_t min_points = 5;  // a linear part has at least this many records
  double min_r2 = 0.9;         // below this the "linear part" is not linear
  // The strength only: the peak and the elastic limit, no linear part (E', ν',
  // E, ν stay 0) — for a run whose curve has none but whose peak counts.
  bool strength_only = false;
};

struct LineFit {
  double slope = 0.0, intercept = 0.0, r2 = 0.0;
};

struct RunProperties {
  std::string source;   // run file path (or a label for in-memory runs)
  int dim = 2;
  TestKind test = TestKind::compression;
  bool test_inferred = false;  // "test" attribute empty: inferred from the strain sign
  std::string law;                       // the contact law's name ("" when the run file has none)
  std::map<std::string, double> params;  // param.<key> with the prefix dropped
  std::map<std::string, double> meta;    // meta.<key> with the prefix dropped
  double mean_radius = 0.0;              // meta.mean_radius [m], NaN when absent
  double seed = 0.0;                     // the specimen's seed (root attribute "seed"), NaN when absent

  // Linear part: records [first, last) of the series.
  std::size_t window_first = 0, window_last = 0;
  std::string window_method;  // what chose it, in words
  LineFit stress_fit;         // σ = intercept + E' ε over the window
  LineFit lateral_fit;        // ε_lat = intercept − ν' ε_ax over the window
  double E_prime = 0.0;       // [Pa] apparent (2D: plane-strain) modulus
  double nu_prime = 0.0;      // apparent (2D: plane-strain) Poisson ratio
  double E = 0.0;             // [Pa] Young's modulus
  double nu = 0.0;            // Poisson ratio
  std::string conversion;     // how E, ν follow from E', ν'

  // Strength.
  std::size_t peak_index = 0;
  double peak_stress = 0.0;      // [Pa] magnitude: σc (compression) or σt (tension)
  double strain_at_peak = 0.0;   // signed axial strain at the peak
  bool has_elastic_limit = false;
  std::size_t elastic_limit_index = 0;
  double elastic_limit_stress = 0.0;  // [Pa] magnitude at the first significant failure
  double elastic_limit_strain = 0.0;  // signed axial strain there
  double bonds_initial = 0.0;         // NaN without a bonds_intact series

  std::vector<std::string> notes;  // anything a reader should know (fallbacks, inferences)

  double sigma_c() const;  // peak_stress for a compression run, NaN otherwise
  double sigma_t() const;  // peak_stress for a tension run, NaN otherwise
};

// Throws InputError naming the run (RunRecord::source) and the field when
// the run is incomplete, lacks one of the series time, strain_axial,
// strain_lateral, stress_axial, has series of unequal length or non-finite
// values in them, has no dim attribute (or one other than 2 or 3), or has no
// linear part (too few records in the window, R² below min_r2, E' ≤ 0;
// not looked for with options.strength_only).
RunProperties extract(const RunRecord& run, const ExtractOptions& options = {});

// The first significant bond failure (ExtractOptions): the bonds broken it
// takes, max(min_broken, failure_fraction × initial), and the first row whose
// count `broken` (NaN: a row not to use) reaches it; none without one. The
// uniaxial elastic limit and the Brazilian report's share it.
double significant_failure_threshold(double initial_bonds, const ExtractOptions& options);
std::optional<std::size_t> first_significant_failure(const std::vector<double>& broken, double initial_bonds,
                                                     const ExtractOptions& options);

struct ElasticConstants {
  double E = 0.0;
  double nu = 0.0;
};
// Plane strain (DESIGN.md §4, monograph §4.5 with its typos corrected):
// E' = E/(1 − ν²), ν' = ν/(1 − ν), hence ν = ν'/(1 + ν') and
// E = E'(1 − ν²) = E'(1 + 2ν')/(1 + ν')².
ElasticConstants plane_strain_to_true(double E_prime, double nu_prime);

// A series by name, or nullptr: RunRecord::column throws, and the report
// needs to ask whether optional series (bonds, energies) exist.
const std::vector<double>* find_series(const RunRecord& run, const std::string& name);

}  // namespace demlab
