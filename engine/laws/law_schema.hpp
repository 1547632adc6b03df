#pragma once
// What a contact law's parameters are, declared once in the law's own file
// and read by everything else: the material reader checks files against it,
// the protocol library scales parameters to the specimen's mean radius with
// its exponents, compaction softens the stiffnesses it names, studies and the
// calibrator vary the dimensionless groups it lists, and `demlab laws`
// prints it. Outside its law file no code spells a parameter's name: it asks
// for a role ("the normal stiffness in compression") and the schema answers
// with the law's name for it.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/laws/contact_law.hpp"

namespace demlab {

// What a parameter measures. Sets the unit family and how studies group it.
enum class ParamKind {
  stiffness,  // N/m in 3D, N/m² per unit thickness in 2D
  strength,   // N in 3D, N/m per unit thickness in 2D
  modulus,    // Pa
  ratio,      // dimensionless
  length,     // m
};

// The meaning a parameter has across laws, for code that works with any law
// that has it (quasi-static velocity, gap checks, calibration). A law gives
// each role to at most one parameter.
enum class ParamRole {
  none,
  normal_stiffness,   // K_n in compression
  tension_stiffness,  // K_n in tension
  shear_stiffness,    // K_T
  tensile_strength,   // R_n
  shear_strength,     // R_T
  friction,           // μ
  contact_damping,    // ξ
  bonding_gap,        // the gap up to which pairs are bonded
  bonding_range,      // pairs closer than this factor × (r_i + r_j) are bonded as well
  moment_stiffness,   // a bond's resistance to relative rotation (bending, twisting)
  moment_strength,    // the moment a bond carries before it breaks
};

struct ParamBounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool admits(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const;  // "> 0", ">= 0", "in [0, 0.999]"
};

constexpr double kRequired = std::numeric_limits<double>::quiet_NaN();

struct ParamSpec {
  const char* name;
  const char* unit;     // as a user reads it, both dimensions where they differ
  const char* meaning;  // one line of help
  ParamKind kind;
  ParamRole role;
  // The similarity of eq. 58–63: at fixed dimensionless groups the
  // parameter scales with the mean radius as R^exponent, per dimension.
  int radius_exponent_2d, radius_exponent_3d;
  double default_value;  // kRequired: the material file must give it
  ParamBounds bounds;
  // In the softened copy of the law that dynamic compaction uses, this
  // stiffness is set to soft × the compaction stiffness; NaN: kept as is.
  double soft = std::numeric_limits<double>::quiet_NaN();
  // A strength extension (off at its default, the plain law then): the value
  // `demlab calibrate` switches it on with when the targets ask for a
  // σc/σt beyond the plain law's reach; NaN: not an extension.
  double extension_on = std::numeric_limits<double>::quiet_NaN();

  bool is_extension() const { return !std::isnan(extension_on); }

  bool required() const { return std::isnan(default_value); }
  int radius_exponent(int dim) const { return dim == 2 ? radius_exponent_2d : radius_exponent_3d; }
  // In 2D a per-thickness value times the thickness gives the force-based
  // one (stiffness, strength); a length or ratio is the same in 2D and 3D.
  int thickness_exponent() const { return radius_exponent_3d - radius_exponent_2d; }
};

// A dimensionless micro group (eq. 58, 61): value = a · R^radius_power / b,
// R the mean radius. Given the group, the law sets `solves` (a or b) from
// the other. Groups apply in the order listed, each seeing the ones before.
struct GroupSpec {
  const char* name;
  const char* meaning;
  const char* a;
  const char* b;
  int radius_power;
  const char* solves;
};

struct LawSchema {
  const char* name;
  const char* summary;
  bool dim2, dim3;  // dimensions the law supports
  std::vector<ParamSpec> params;
  std::vector<GroupSpec> groups;

  const ParamSpec* find(const std::string& param) const;
  // The law's parameter of a role; nullptr if the law has none.
  const ParamSpec* with_role(ParamRole role) const;
  // Throws InputError if the law has no parameter of that role.
  const ParamSpec& need_role(ParamRole role, const char* what_for) const;
  const GroupSpec* group(const std::string& name) const;
};

const char* kind_name(ParamKind kind);
// The SI unit of a parameter's value in a dim-D run, as the run file stores
// it (docs/run-file.md): stiffness N/m^2 (2D, per unit thickness) or N/m
// (3D), strength N/m or N, modulus Pa, length m, ratio 1.
const char* si_unit(ParamKind kind, int dim);
const char* role_name(ParamRole role);

// Checks parameters against the schema: unknown names (listing the known
// ones), missing required ones, non-finite values, values out of bounds.
// Returns the complete set with the defaults filled in. The messages start
// "contact law 'NAME': ".
LawParams checked_params(const LawSchema& schema, const LawParams& given);

// The value of a parameter from a set checked by checked_params.
double param(const LawSchema& schema, const LawParams& checked, const char* name);

// Parameters stated for mean radius r0 at mean radius r (eq. 58–63): each
// multiplied by s = r / r0 to its radius exponent, one factor at a time.
LawParams scaled_to_radius(const LawSchema& schema, const LawParams& params, int dim, double s);

// Multiplies by `length` each parameter whose 3D value is its 2D value per
// unit thickness times a thickness (thickness_exponent() of them).
LawParams times_thickness(const LawSchema& schema, const LawParams& params, double length);

// Help text: one line per parameter (name, unit, bounds, default, meaning).
std::string describe(const LawSchema& schema);

}  // namespace demlab
