#include "engine/laws/law_schema.hpp"

#include <cmath>

#include "engine/core/error.hpp"

namespace demlab {

std::string ParamBounds::describe() const {
  const bool low = std::isfinite(lo), high = std::isfinite(hi);
  if (low && high) return cat("in ", lo_open ? "(" : "[", lo, ", ", hi, hi_open ? ")" : "]");
  if (low) return cat(lo_open ? "> " : ">= ", lo);
  if (high) return cat(hi_open ? "< " : "<= ", hi);
  return "any finite number";
}

const ParamSpec* LawSchema::find(const std::string& param) const {
  for (const ParamSpec& p : params)
    if (param == p.name) return &p;
  return nullptr;
}

const ParamSpec* LawSchema::with_role(ParamRole role) const {
  for (const ParamSpec& p : params)
    if (p.role == role) return &p;
  return nullptr;
}

const ParamSpec& LawSchema::need_role(ParamRole role, const char* what_for) const {
  const ParamSpec* p = with_role(role);
  if (!p) input_error("contact law '", name, "' has no ", role_name(role), " parameter, which ", what_for, " needs");
  return *p;
}

const GroupSpec* LawSchema::group(const std::string& g) const {
  for (const GroupSpec& s : groups)
    if (g == s.name) return &s;
  return nullptr;
}

const char* kind_name(ParamKind kind) {
  switch (kind) {
    case ParamKind::stiffness: return "stiffness";
    case ParamKind::strength: return "strength";
    case ParamKind::modulus: return "modulus";
    case ParamKind::ratio: return "ratio";
    case ParamKind::length: return "length";
  }
  return "?";
}

const char* si_unit(ParamKind kind, int dim) {
  switch (kind) {
    case ParamKind::stiffness: return dim == 2 ? "N/m^2" : "N/m";
    case ParamKind::strength: return dim == 2 ? "N/m" : "N";
    case ParamKind::modulus: return "Pa";
    case ParamKind::ratio: return "1";
    case ParamKind::length: return "m";
  }
  return "";
}

const char* role_name(ParamRole role) {
  switch (role) {
    case ParamRole::none: return "none";
    case ParamRole::normal_stiffness: return "normal_stiffness";
    case ParamRole::tension_stiffness: return "tension_stiffness";
    case ParamRole::shear_stiffness: return "shear_stiffness";
    case ParamRole::tensile_strength: return "tensile_strength";
    case ParamRole::shear_strength: return "shear_strength";
    case ParamRole::friction: return "friction";
    case ParamRole::contact_damping: return "contact_damping";
    case ParamRole::bonding_gap: return "bonding_gap";
    case ParamRole::bonding_range: return "bonding_range";
    case ParamRole::moment_stiffness: return "moment_stiffness";
    case ParamRole::moment_strength: return "moment_strength";
  }
  return "?";
}

namespace {

std::string known_names(const LawSchema& schema) {
  std::string list;
  for (const ParamSpec& p : schema.params) list += (list.empty() ? "" : ", ") + std::string(p.name);
  return list;
}

}  // namespace

LawParams checked_params(const LawSchema& schema, const LawParams& given) {
  for (const auto& [key, value] : given) {
    if (!schema.find(key))
      input_error("contact law '", schema.name, "': unknown parameter '", key, "' (known: ", known_names(schema), ")");
    if (!std::isfinite(value))
      input_error("contact law '", schema.name, "': parameter '", key, "' is ", value, ", expected a finite number");
  }
  LawParams out;
  for (const ParamSpec& p : schema.params) {
    auto it = given.find(p.name);
    if (it == given.end()) {
      if (p.required()) input_error("contact law '", schema.name, "': missing parameter '", p.name, "'");
      out[p.name] = p.default_value;
      continue;
    }
    if (!p.bounds.admits(it->second))
      input_error("contact law '", schema.name, "': parameter '", p.name, "' = ", it->second, ", expected ",
                  p.bounds.describe());
    out[p.name] = it->second;
  }
  return out;
}

double param(const LawSchema& schema, const LawParams& checked, const char* name) {
  auto it = checked.find(name);
  if (it == checked.end()) input_error("contact law '", schema.name, "': no parameter '", name, "'");
  return it->second;
}

namespace {

double times_power(double v, double factor, int exponent) {
  for (int e = 0; e < exponent; ++e) v = v * factor;
  for (int e = 0; e > exponent; --e) v = v / factor;
  return v;
}

}  // namespace

LawParams scaled_to_radius(const LawSchema& schema, const LawParams& params, int dim, double s) {
  LawParams out = params;
  for (auto& [key, value] : out)
    if (const ParamSpec* p = schema.find(key)) value = times_power(value, s, p->radius_exponent(dim));
  return out;
}

LawParams times_thickness(const LawSchema& schema, const LawParams& params, double length) {
  LawParams out = params;
  for (auto& [key, value] : out)
    if (const ParamSpec* p = schema.find(key)) value = times_power(value, length, p->thickness_exponent());
  return out;
}

std::string describe(const LawSchema& schema) {
  std::string text = cat(schema.name, ": ", schema.summary, " (", schema.dim2 && schema.dim3 ? "2D and 3D" : schema.dim3 ? "3D only" : "2D only", ")\n");
  for (const ParamSpec& p : schema.params) {
    text += cat("  ", p.name, " [", p.unit, "] ", p.bounds.describe());
    text += p.required() ? std::string(", required") : cat(", default ", p.default_value);
    text += cat(": ", p.meaning, " (", kind_name(p.kind), ", scales as R^", p.radius_exponent_2d, " in 2D, R^",
                p.radius_exponent_3d, " in 3D)\n");
  }
  for (const GroupSpec& g : schema.groups)
    text += cat("  group ", g.name, " = ", g.a, g.radius_power ? cat(" R^", g.radius_power) : std::string(), " / ", g.b,
                " (sets ", g.solves, "): ", g.meaning, "\n");
  return text;
}

}  // namespace demlab
