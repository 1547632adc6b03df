#include "reports/material.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"

namespace demlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Scaling to a radius and back is exact to round-off; a different material
// file differs far more than this.
constexpr double kSameRelative = 1e-9;

const LawSchema* registered_schema(const std::string& law) {
  for (const LawInfo& row : law_registry().rows())
    if (law == row.name()) return row.schema;
  return nullptr;
}

bool same_number(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::abs(a - b) <= kSameRelative * std::max(std::abs(a), std::abs(b));
}

std::string text_or_empty(const RunRecord& r, const char* key) {
  auto it = r.text.find(key);
  return it == r.text.end() ? std::string() : it->second;
}

double number_or_nan(const RunRecord& r, const char* key) {
  auto it = r.number.find(key);
  return it == r.number.end() ? kNaN : it->second;
}

// Two maps of numbers: "" when equal (same keys, same values), else the first difference.
std::string map_difference(const char* family, const std::map<std::string, double>& a, const std::map<std::string, double>& b) {
  for (const auto& [k, v] : a) {
    auto it = b.find(k);
    if (it == b.end()) return cat(family, k, ": ", v, " against none");
    if (!same_number(v, it->second)) return cat(family, k, ": ", v, " against ", it->second);
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) return cat(family, k, ": none against ", v);
  return "";
}

std::map<std::string, double> targets(const RunRecord& r) {
  std::map<std::string, double> out;
  for (const auto& [k, v] : r.metas())
    if (k.rfind("target_", 0) == 0) out[k] = v;
  return out;
}

// σc/σt. The runs of the two tests are not paired (their seeds are
// independent), so it is the ratio of the means, its spread propagated to
// first order from both tests' spreads (none unless both have one).
MaterialProperty strength_ratio(const SampleStat& c, const SampleStat& t) {
  MaterialProperty ratio{"sigma_c_over_sigma_t", "σc/σt", "1", "both", {}};
  ratio.stat.mean = c.mean / t.mean;
  ratio.stat.n = std::min(c.n, t.n);
  ratio.stat.sd = c.n > 1 && t.n > 1 ? std::abs(ratio.stat.mean) * std::hypot(c.sd / c.mean, t.sd / t.mean) : kNaN;
  return ratio;
}

}  // namespace

std::map<std::string, double> reference_params(const RunRecord& run) {
  const std::map<std::string, double> params = run.params();
  const double r = run.meta_or_nan("mean_radius"), r0 = run.meta_or_nan("reference_radius");
  auto dim = run.number.find("dim");
  const LawSchema* schema = registered_schema(text_or_empty(run, "law"));
  if (!schema || dim == run.number.end() || !(r > 0) || !(r0 > 0)) return params;
  return scaled_to_radius(*schema, params, static_cast<int>(dim->second), r0 / r);
}

std::string material_difference(const RunRecord& a, const RunRecord& b) {
  if (!same_number(number_or_nan(a, "dim"), number_or_nan(b, "dim")))
    return cat("dim: ", number_or_nan(a, "dim"), " against ", number_or_nan(b, "dim"));
  if (text_or_empty(a, "law") != text_or_empty(b, "law"))
    return cat("law: '", text_or_empty(a, "law"), "' against '", text_or_empty(b, "law"), "'");
  return map_difference("param.", reference_params(a), reference_params(b));
}

std::string target_difference(const RunRecord& a, const RunRecord& b) {
  std::string d = map_difference("meta.", targets(a), targets(b));
  if (d.empty() && !same_number(a.meta_or_nan("density"), b.meta_or_nan("density")))
    d = cat("meta.density: ", a.meta_or_nan("density"), " against ", b.meta_or_nan("density"));
  if (d.empty() && text_or_empty(a, "material") != text_or_empty(b, "material"))
    d = cat("material: '", text_or_empty(a, "material"), "' against '", text_or_empty(b, "material"), "'");
  return d;
}

SampleStat sample_stat(const std::vector<double>& values, const std::vector<std::string>& sources) {
  SampleStat s;
  double sum = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) continue;
    s.values.push_back(values[i]);
    if (i < sources.size()) s.sources.push_back(sources[i]);
    sum += values[i];
  }
  s.n = s.values.size();
  s.mean = s.n ? sum / static_cast<double>(s.n) : kNaN;
  s.sd = kNaN;
  if (s.n > 1) {
    double sq = 0;  // two passes: the one-pass formula loses the spread of 1e10-sized moduli
    for (double v : s.values) sq += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(sq / static_cast<double>(s.n - 1));
  }
  return s;
}

const MaterialProperty& MaterialSummary::get(const std::string& key) const {
  for (const MaterialProperty& p : properties)
    if (key == p.key) return p;
  throw std::out_of_range("material summary has no property '" + key + "'");
}

MaterialSummary summarise_material(const std::vector<RunProperties>& runs) {
  MaterialSummary m;
  struct Row {
    const char* key;
    const char* label;
    const char* unit;
    TestKind test;
    double (*get)(const RunProperties&);
  };
  using T = TestKind;
  static const Row rows[] = {
      {"E_prime", "E'", "Pa", T::compression, [](const RunProperties& p) { return p.E_prime; }},
      {"nu_prime", "ν'", "1", T::compression, [](const RunProperties& p) { return p.nu_prime; }},
      {"E", "E", "Pa", T::compression, [](const RunProperties& p) { return p.E; }},
      {"nu", "ν", "1", T::compression, [](const RunProperties& p) { return p.nu; }},
      {"E_prime_tension", "E' (tension)", "Pa", T::tension, [](const RunProperties& p) { return p.E_prime; }},
      {"nu_prime_tension", "ν' (tension)", "1", T::tension, [](const RunProperties& p) { return p.nu_prime; }},
      {"E_tension", "E (tension)", "Pa", T::tension, [](const RunProperties& p) { return p.E; }},
      {"nu_tension", "ν (tension)", "1", T::tension, [](const RunProperties& p) { return p.nu; }},
      {"sigma_c", "σc", "Pa", T::compression, [](const RunProperties& p) { return p.peak_stress; }},
      {"sigma_t", "σt", "Pa", T::tension, [](const RunProperties& p) { return p.peak_stress; }},
      {"elastic_limit_compression", "elastic limit, compression", "Pa", T::compression,
       [](const RunProperties& p) { return p.has_elastic_limit ? p.elastic_limit_stress : kNaN; }},
      {"elastic_limit_tension", "elastic limit, tension", "Pa", T::tension,
       [](const RunProperties& p) { return p.has_elastic_limit ? p.elastic_limit_stress : kNaN; }},
      {"elastic_limit_strain_compression", "strain at the elastic limit, compression", "1", T::compression,
       [](const RunProperties& p) { return p.has_elastic_limit ? p.elastic_limit_strain : kNaN; }},
      {"elastic_limit_strain_tension", "strain at the elastic limit, tension", "1", T::tension,
       [](const RunProperties& p) { return p.has_elastic_limit ? p.elastic_limit_strain : kNaN; }},
  };
  for (const RunProperties& p : runs) (p.test == T::compression ? m.compression_runs : m.tension_runs)++;
  for (const Row& row : rows) {
    std::vector<double> v;
    std::vector<std::string> src;
    for (const RunProperties& p : runs)
      if (p.test == row.test) v.push_back(row.get(p)), src.push_back(p.source);
    m.properties.push_back({row.key, row.label, row.unit, row.test == T::compression ? "compression runs" : "tension runs",
                            sample_stat(v, src)});
    if (std::string(row.key) == "sigma_t") {
      const MaterialProperty ratio = strength_ratio(m.get("sigma_c").stat, m.properties.back().stat);
      m.properties.push_back(ratio);
    }
  }

  if (!m.compression_runs) m.notes.push_back("no compression run: E', ν', E, ν and σc are not known");
  if (!m.tension_runs) m.notes.push_back("no tension run: the tension properties and σt are not known");
  for (const char* key : {"elastic_limit_compression", "elastic_limit_tension"}) {
    const MaterialProperty& p = m.get(key);
    const std::size_t of = p.from == std::string("compression runs") ? m.compression_runs : m.tension_runs;
    if (p.stat.n < of) m.notes.push_back(cat(of - p.stat.n, " of the ", p.from, " recorded no significant bond failure: ", p.label,
                                              " over the other ", p.stat.n));
  }
  for (const RunProperties& p : runs)
    if (p.has_elastic_limit && p.elastic_limit_index > p.peak_index)
      m.notes.push_back(cat("'", p.source, "': the first significant bond failure comes after the peak (the peak was ",
                            "reached with fewer bonds broken), so its elastic limit lies on the softening branch"));
  return m;
}

}  // namespace demlab
