#include "study/strength_model.hpp"

#include <vector>

#include "engine/core/error.hpp"
#include "study/format.hpp"

namespace demlab {
namespace {

std::vector<const ParamSpec*> extension_params(const LawSchema& schema) {
  std::vector<const ParamSpec*> out;
  for (const ParamSpec& p : schema.params)
    if (p.is_extension()) out.push_back(&p);
  return out;
}

// The extension parameters `start` sets to something other than their default, as "kr = 1, mr = 10".
std::string switched_on(const std::vector<const ParamSpec*>& ext, const LawParams& start) {
  std::string s;
  for (const ParamSpec* p : ext) {
    const auto it = start.find(p->name);
    if (it != start.end() && it->second != p->default_value)
      s += (s.empty() ? "" : ", ") + std::string(p->name) + " = " + format_g(it->second, 4);
  }
  return s;
}

StrengthModel plain(const std::vector<const ParamSpec*>& ext, LawParams p, std::string reason) {
  for (const ParamSpec* s : ext) p.erase(s->name);  // the law's defaults: the extension off
  return {false, p, "plain law", std::move(reason)};
}

StrengthModel extended(const std::vector<const ParamSpec*>& ext, LawParams p, std::string reason) {
  std::string values;
  for (const ParamSpec* s : ext) {
    auto it = p.find(s->name);
    if (it == p.end() || it->second == s->default_value) p[s->name] = s->extension_on;
    values += (values.empty() ? "" : ", ") + std::string(s->name) + " = " + format_g(p.at(s->name), 4);
  }
  return {true, p, "strength extension on (" + values + ")", std::move(reason)};
}

}  // namespace

bool extension_switched_on(const LawSchema& schema, const LawParams& params) {
  return !switched_on(extension_params(schema), params).empty();
}

ExtensionMode parse_extension_mode(const std::string& s) {
  if (s == "auto") return ExtensionMode::automatic;
  if (s == "on") return ExtensionMode::on;
  if (s == "off") return ExtensionMode::off;
  input_error("--extension = '", s, "', expected auto, on or off");
}

StrengthModel choose_strength_model(const LawSchema& schema, const LawParams& start, double target_ratio,
                                    ExtensionMode mode, const StrengthReach& reach, double tol_sigma) {
  const auto ext = extension_params(schema);
  const std::string ratio = format_g(target_ratio, 4);
  if (mode == ExtensionMode::off) return plain(ext, start, "--extension off");
  if (ext.empty()) {
    if (mode == ExtensionMode::on)
      input_error("--extension on: contact law '", schema.name, "' has no strength extension");
    return plain(ext, start, "contact law '" + std::string(schema.name) + "' has no strength extension");
  }
  if (mode == ExtensionMode::on) return extended(ext, start, "--extension on");
  const std::string given = switched_on(ext, start);
  if (!given.empty()) return extended(ext, start, "the material's parameters switch it on (" + given + ")");
  if (!(reach.ratio_max > 0))
    return plain(ext, start, "no relation table of the plain law tells its reach in sigma_c/sigma_t");
  const std::string where = " (the largest of the relation table " + reach.source + ")";
  const std::string beyond_plain =
      "target sigma_c/sigma_t = " + ratio + " is beyond the plain law's reach of " + format_g(reach.ratio_max, 3) + where;
  if (reach.extended_ratio_max > 0 && target_ratio > reach.extended_ratio_max * (1 + tol_sigma))
    return plain(ext, start,
                 beyond_plain + " and the largest of the extension's table, " + format_g(reach.extended_ratio_max, 3) +
                     " (" + reach.extended_source + "): beyond it the extension reaches the ratio, if at all, only "
                     "with bonds breaking inside the modulus window, losing E and nu, which the plain law keeps "
                     "(--extension on to reach for sigma_c anyway)");
  if (target_ratio > reach.ratio_max * (1 + tol_sigma)) return extended(ext, start, beyond_plain);
  return plain(ext, start, "target sigma_c/sigma_t = " + ratio + " is within the plain law's reach of " +
                               format_g(reach.ratio_max, 3) + where);
}

}  // namespace demlab
