#include "study/micro_groups.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"

namespace demlab {

std::vector<std::string> micro_group_names(const LawSchema& schema) {
  std::vector<std::string> names;
  for (const GroupSpec& g : schema.groups) names.push_back(g.name);
  for (const ParamSpec& p : schema.params) names.push_back(p.name);
  return names;
}

std::vector<std::string> all_micro_group_names() {
  std::vector<std::string> names;
  for (const LawInfo& row : law_registry().rows())
    for (const std::string& n : micro_group_names(*row.schema))
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

namespace {

double need(const LawSchema& schema, const LawParams& p, const char* key) {
  auto it = p.find(key);
  if (it == p.end()) input_error("micro groups: the base parameters of law '", schema.name, "' have no '", key, "'");
  return it->second;
}

double radius_power(double R, int p) {
  double f = 1.0;
  for (int k = 0; k < p; ++k) f *= R;
  return f;
}

void check_value(const LawSchema& schema, const std::string& name, double value) {
  if (const ParamSpec* p = schema.find(name)) {
    if (!std::isfinite(value) || !p->bounds.admits(value))
      input_error("micro parameter '", name, "' = ", value, ", expected ", p->bounds.describe());
    return;
  }
  if (!schema.group(name)) {
    std::string known;
    for (const auto& n : micro_group_names(schema)) known += (known.empty() ? "" : ", ") + n;
    input_error("unknown micro group '", name, "' for law '", schema.name, "' (known: ", known, ")");
  }
  if (!std::isfinite(value) || !(value > 0.0)) input_error("micro group '", name, "' = ", value, ", expected > 0");
}

}  // namespace

LawParams apply_micro_groups(const LawSchema& schema, const LawParams& base, double R,
                             const std::map<std::string, double>& groups) {
  for (const auto& [name, value] : groups) check_value(schema, name, value);
  if (!(R > 0.0)) input_error("micro groups: mean radius = ", R, " m, expected > 0");
  LawParams p = base;
  for (const ParamSpec& s : schema.params)
    if (auto it = groups.find(s.name); it != groups.end()) p[s.name] = it->second;
  for (const GroupSpec& g : schema.groups) {
    auto it = groups.find(g.name);
    if (it == groups.end()) continue;
    const double v = it->second;
    // group = a R^p / b, evaluated left to right as written
    if (std::string(g.solves) == g.a) {
      const double b = need(schema, p, g.b);
      p[g.a] = g.radius_power == 0 ? v * b : v * b / radius_power(R, g.radius_power);
    } else {
      const double a = need(schema, p, g.a);
      p[g.b] = g.radius_power == 0 ? a / v : a * radius_power(R, g.radius_power) / v;
    }
  }
  return p;
}

std::map<std::string, double> micro_groups_of(const LawSchema& schema, const LawParams& p, double R) {
  std::map<std::string, double> out;
  for (const GroupSpec& g : schema.groups) {
    auto a = p.find(g.a), b = p.find(g.b);
    if (a == p.end() || b == p.end() || !(b->second > 0.0)) continue;
    out[g.name] = g.radius_power == 0 ? a->second / b->second : a->second * radius_power(R, g.radius_power) / b->second;
  }
  if (const ParamSpec* mu = schema.with_role(ParamRole::friction))
    if (auto it = p.find(mu->name); it != p.end()) out[mu->name] = it->second;
  return out;
}

}  // namespace demlab
