#include "reports/relations.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"

namespace demlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The schema of a run's law; nullptr when the law is not registered here
// (a plugin's run read without the plugin).
const LawSchema* schema_of(const std::string& law) {
  for (const LawInfo& row : law_registry().rows())
    if (law == row.name()) return row.schema;
  return nullptr;
}

// One data point of an analytic relation: a compression run, or a
// compression/tension pair with the same micro parameters.
struct Ctx {
  const RunProperties* c = nullptr;
  const RunProperties* t = nullptr;
  RunGroups gc, gt;
};

enum class FitKind { polynomial, hyperbola, linear, linear_or_two_regime };

Fit run_fit(FitKind kind, const std::vector<double>& x, const std::vector<double>& y) {
  switch (kind) {
    case FitKind::polynomial: return fit_polynomial_auto(x, y, 3);
    case FitKind::hyperbola: return fit_hyperbola(x, y);
    case FitKind::linear: return fit_linear(x, y);
    case FitKind::linear_or_two_regime: return fit_linear_or_two_regime(x, y);
  }
  return fit_linear(x, y);
}

// Labels in gnuplot enhanced text.
struct Names {
  std::string kn, stiffness, strength, sigma;
};
Names names(int dim, TestKind test) {
  Names n;
  n.kn = test == TestKind::compression ? "K_{nc}" : "K_{nt}";
  n.sigma = test == TestKind::compression ? "σ_c" : "σ_t";
  n.stiffness = (dim == 2 ? "E/" : "E R/") + n.kn;
  n.strength = n.sigma + (dim == 2 ? " R/R_n" : " R^2/R_n");
  return n;
}

// The per-test relations: x and y of one run from its properties and groups.
struct RelSpec {
  const char* base;
  FitKind kind;
  std::string (*x_label)(const Names&);
  std::string (*y_label)(const Names&);
  double (*x)(const RunProperties&, const RunGroups&);
  double (*y)(const RunProperties&, const RunGroups&);
};

const RelSpec kRelations[] = {
    {"E_Kn_vs_KT_Kn", FitKind::polynomial, [](const Names& n) { return "K_T/" + n.kn + " [-]"; },
     [](const Names& n) { return n.stiffness + " [-]"; }, [](const RunProperties&, const RunGroups& g) { return g.kt_kn; },
     [](const RunProperties&, const RunGroups& g) { return g.stiffness; }},
    {"nu_vs_KT_Kn", FitKind::hyperbola, [](const Names& n) { return "K_T/" + n.kn + " [-]"; },
     [](const Names&) { return std::string("Poisson ratio ν [-]"); },
     [](const RunProperties&, const RunGroups& g) { return g.kt_kn; }, [](const RunProperties& r, const RunGroups&) { return r.nu; }},
    {"E_Kn_vs_nu", FitKind::linear, [](const Names&) { return std::string("Poisson ratio ν [-]"); },
     [](const Names& n) { return n.stiffness + " [-]"; }, [](const RunProperties& r, const RunGroups&) { return r.nu; },
     [](const RunProperties&, const RunGroups& g) { return g.stiffness; }},
    {"KT_Kn_vs_2nu1_4", FitKind::polynomial, [](const Names&) { return std::string("(2ν - 1)^4 [-]"); },
     [](const Names& n) { return "K_T/" + n.kn + " [-]"; },
     [](const RunProperties& r, const RunGroups&) { return std::pow(2 * r.nu - 1, 4); },
     [](const RunProperties&, const RunGroups& g) { return g.kt_kn; }},
    {"strength_vs_KnR_Rn", FitKind::linear_or_two_regime, [](const Names& n) { return n.kn + " R/R_n [-]"; },
     [](const Names& n) { return n.strength + " [-]"; }, [](const RunProperties&, const RunGroups& g) { return g.kn_r_rn; },
     [](const RunProperties&, const RunGroups& g) { return g.strength; }},
    {"strength_vs_RT_Rn", FitKind::linear_or_two_regime, [](const Names&) { return std::string("R_T/R_n [-]"); },
     [](const Names& n) { return n.strength + " [-]"; }, [](const RunProperties&, const RunGroups& g) { return g.rt_rn; },
     [](const RunProperties&, const RunGroups& g) { return g.strength; }},
};

// The analytic relations, simulated side first. `overlay` names the relation
// (base id + test) whose figure shows the analytic values at overlay_x.
struct EqSpec {
  const char* eq;
  const char* statement;
  bool pair;
  double (*simulated)(const Ctx&);
  double (*analytic)(const Ctx&);
  const char* overlay = nullptr;
  double (*overlay_x)(const Ctx&) = nullptr;
  bool scale_fitted = false;  // analytic × (1 − a_o), a_o fitted (eq. 104)
  bool check = true;          // false: drawn on a figure only
};

double Sc(const Ctx& k) { return k.gc.strength; }
double St(const Ctx& k) { return k.gt.strength; }
double Ec(const Ctx& k) { return k.c->E; }
double Et(const Ctx& k) { return k.t->E; }
double nuc(const Ctx& k) { return k.c->nu; }
double nut(const Ctx& k) { return k.t->nu; }
double sc(const Ctx& k) { return k.c->peak_stress; }
double st(const Ctx& k) { return k.t->peak_stress; }

const EqSpec kEquations[] = {
    {"91", "E_c/K_nc = σc R/R_n (ν → 0)", false, [](const Ctx& k) { return k.gc.stiffness; }, Sc,
     "strength_vs_KnR_Rn.compression", [](const Ctx& k) { return k.gc.kn_r_rn; }},
    {"92", "σt R/R_n = E_c/K_nc − E_t/K_nt (ν → 0)", true, St,
     [](const Ctx& k) { return k.gc.stiffness - k.gt.stiffness; }, "strength_vs_KnR_Rn.tension",
     [](const Ctx& k) { return k.gt.kn_r_rn; }},
    {"93", "σc/σt = (E_c/K_nc)/(E_c/K_nc − E_t/K_nt) (ν → 0)", true, [](const Ctx& k) { return sc(k) / st(k); },
     [](const Ctx& k) { return k.gc.stiffness / (k.gc.stiffness - k.gt.stiffness); }, "sc_st_vs_RT_Rn.pair",
     [](const Ctx& k) { return k.gc.rt_rn; }},
    {"94", "K_nc/K_nt = (1 − σt/σc) E_c/E_t (ν → 0)", true, [](const Ctx& k) { return k.gc.knc_knt; },
     [](const Ctx& k) { return (1 - st(k) / sc(k)) * Ec(k) / Et(k); }},
    {"97", "E_c/K_nc = (1 − 2ν_c) σc R/R_n", false, [](const Ctx& k) { return k.gc.stiffness; },
     [](const Ctx& k) { return (1 - 2 * nuc(k)) * Sc(k); }, "E_Kn_vs_nu.compression", nuc},
    {"98", "E_t/K_nt = (1 − 2ν_t)(σc − σt) R/R_n", true, [](const Ctx& k) { return k.gt.stiffness; },
     [](const Ctx& k) { return (1 - 2 * nut(k)) * (Sc(k) - St(k)); }, "E_Kn_vs_nu.tension", nut},
    {"99", "K_nc/K_nt = (1 − σt/σc)(1 − 2ν_t) E_c/((1 − 2ν_c) E_t)", true, [](const Ctx& k) { return k.gc.knc_knt; },
     [](const Ctx& k) { return (1 - st(k) / sc(k)) * (1 - 2 * nut(k)) * Ec(k) / ((1 - 2 * nuc(k)) * Et(k)); }},
    {"104", "R_T/R_n = (1 − a_o) 2(1 + ν_c) K_T/((1 − 2ν_c) K_nc), a_o fitted", false,
     [](const Ctx& k) { return k.gc.rt_rn; },
     [](const Ctx& k) { return 2 * (1 + nuc(k)) * k.gc.kt_kn / (1 - 2 * nuc(k)); }, nullptr, nullptr, true},
    {"109", "ν_c = 1/2 − (σc − σt)/(2 E_t) K_T/K_nc (eq. 111 solved for ν_c)", true, nuc,
     [](const Ctx& k) { return 0.5 - (sc(k) - st(k)) / (2 * Et(k)) * k.gc.kt_kn; }, "nu_vs_KT_Kn.compression",
     [](const Ctx& k) { return k.gc.kt_kn; }, false, false},
    {"110", "ν_t = 1/2 − σc/(2 E_c) K_T/K_nt (eq. 112 solved for ν_t)", true, nut,
     [](const Ctx& k) { return 0.5 - sc(k) / (2 * Ec(k)) * k.gt.kt_kn; }, "nu_vs_KT_Kn.tension",
     [](const Ctx& k) { return k.gt.kt_kn; }, false, false},
    {"111", "K_T/K_nc = (1 − 2ν_c) E_t/(σc − σt)", true, [](const Ctx& k) { return k.gc.kt_kn; },
     [](const Ctx& k) { return (1 - 2 * nuc(k)) * Et(k) / (sc(k) - st(k)); }, "KT_Kn_vs_2nu1_4.compression",
     [](const Ctx& k) { return std::pow(2 * nuc(k) - 1, 4); }},
    {"112", "K_T/K_nt = (1 − 2ν_t) E_c/σc", true, [](const Ctx& k) { return k.gt.kt_kn; },
     [](const Ctx& k) { return (1 - 2 * nut(k)) * Ec(k) / sc(k); }, "KT_Kn_vs_2nu1_4.tension",
     [](const Ctx& k) { return std::pow(2 * nut(k) - 1, 4); }},
    {"113", "E_c/K_nc = (σc − σt) R/R_n · σc/E_t · K_T/K_nc", true, [](const Ctx& k) { return k.gc.stiffness; },
     [](const Ctx& k) { return (Sc(k) - St(k)) * sc(k) / Et(k) * k.gc.kt_kn; }, "E_Kn_vs_KT_Kn.compression",
     [](const Ctx& k) { return k.gc.kt_kn; }},
    {"114", "E_t/K_nt = (σc − σt) R/R_n · σc/E_c · K_T/K_nt", true, [](const Ctx& k) { return k.gt.stiffness; },
     [](const Ctx& k) { return (Sc(k) - St(k)) * sc(k) / Ec(k) * k.gt.kt_kn; }, "E_Kn_vs_KT_Kn.tension",
     [](const Ctx& k) { return k.gt.kt_kn; }},
    {"115", "K_T = E_c/((σc − σt) R/R_n · σc/E_t)  [N/m² in 2D; × R, N/m, in 3D]", true,
     [](const Ctx& k) { return micro_param(*k.c, ParamRole::shear_stiffness); },
     [](const Ctx& k) {
       const double scale = k.c->dim == 3 ? k.c->mean_radius : 1.0;
       return Ec(k) * scale / ((Sc(k) - St(k)) * sc(k) / Et(k));
     }},
};

// Where each analytic relation's derivation holds (relations.hpp lists the
// reasons); a point outside counts against the relation's validity.
struct Validity {
  const char* eqs;  // the equations it applies to, space-separated
  const char* text;
  bool (*holds)(const Ctx&);
};

bool small_nu(double nu) { return nu >= 0.0 && nu <= 0.05; }
bool line_nu(double nu) { return nu >= 0.0 && nu < 0.5; }
bool near_half_nu(double nu) { return nu >= 0.4 && nu < 0.5; }
bool sc_much_above_st(const Ctx& k) { return sc(k) >= 2.0 * st(k); }

const Validity kValidity[] = {
    {"91", "ν → 0: ν_c ≤ 0.05", [](const Ctx& k) { return small_nu(nuc(k)); }},
    {"92 93 94", "ν → 0: ν_c, ν_t ≤ 0.05", [](const Ctx& k) { return small_nu(nuc(k)) && small_nu(nut(k)); }},
    {"97 104", "0 ≤ ν_c < 1/2", [](const Ctx& k) { return line_nu(nuc(k)); }},
    {"98", "0 ≤ ν_t < 1/2, σc ≥ 2 σt", [](const Ctx& k) { return line_nu(nut(k)) && sc_much_above_st(k); }},
    {"99", "0 ≤ ν_c, ν_t < 1/2, σc ≥ 2 σt",
     [](const Ctx& k) { return line_nu(nuc(k)) && line_nu(nut(k)) && sc_much_above_st(k); }},
    {"111 113 115", "ν_c ≥ 0.4 (first order about ν = 1/2), σc > σt",
     [](const Ctx& k) { return near_half_nu(nuc(k)) && sc(k) > st(k); }},
    {"112 114", "ν_t ≥ 0.4 (first order about ν = 1/2), σc > σt",
     [](const Ctx& k) { return near_half_nu(nut(k)) && sc(k) > st(k); }},
};

const Validity* validity_of(const std::string& eq) {
  for (const Validity& v : kValidity) {
    const std::string list = std::string(" ") + v.eqs + " ";
    if (list.find(" " + eq + " ") != std::string::npos) return &v;
  }
  return nullptr;
}

// Fits a relation with at least kMinFitPoints points; else says why not.
template <class FitFn>
void fit_if_enough(Relation& rel, FitFn fit) {
  if (rel.x.size() < kMinFitPoints) {
    rel.skipped = cat(rel.x.size(), " point(s): a fit needs at least ", kMinFitPoints);
    return;
  }
  try {
    rel.fit = fit();
    rel.fitted = true;
  } catch (const InputError& e) {
    rel.skipped = e.what();
  }
}

std::string param_key(const RunProperties& r) {
  std::string key = std::to_string(r.dim);
  char buf[48];
  for (const auto& [k, v] : r.params) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    key += "|" + k + "=" + buf;
  }
  return key;
}

}  // namespace

RunPairs pair_runs(const std::vector<const RunProperties*>& runs) {
  std::map<std::string, std::vector<const RunProperties*>> tension_by_key;
  for (const RunProperties* r : runs)
    if (r->test == TestKind::tension) tension_by_key[param_key(*r)].push_back(r);
  RunPairs out;
  for (const RunProperties* r : runs) {
    if (r->test != TestKind::compression) continue;
    auto& list = tension_by_key[param_key(*r)];
    if (list.empty()) {
      ++out.unpaired_compression;
      continue;
    }
    auto same_seed = std::find_if(list.begin(), list.end(), [&](const RunProperties* t) { return t->seed == r->seed; });
    auto partner = same_seed != list.end() ? same_seed : list.begin();
    out.pairs.emplace_back(r, *partner);
    list.erase(partner);
  }
  for (const auto& [key, list] : tension_by_key) out.unpaired_tension += list.size();
  return out;
}

namespace {

void summarise_errors(AnalyticCheck& a) {
  double sum = 0, worst = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.simulated.size(); ++i) {
    const double e = std::abs(a.analytic[i] - a.simulated[i]) / std::abs(a.simulated[i]);
    if (!std::isfinite(e)) continue;
    sum += e;
    worst = std::max(worst, e);
    ++n;
  }
  a.mean_abs_rel_error = n ? sum / static_cast<double>(n) : kNaN;
  a.max_abs_rel_error = n ? worst : kNaN;
  a.flag = !(a.mean_abs_rel_error > kAnalyticTolerance) ? AnalyticFlag::ok
           : a.outside_validity > 0                     ? AnalyticFlag::outside_validity
                                                        : AnalyticFlag::does_not_hold;
}

}  // namespace

double micro_param(const RunProperties& r, ParamRole role) {
  const LawSchema* schema = schema_of(r.law);
  const ParamSpec* spec = schema ? schema->with_role(role) : nullptr;
  if (!spec) return kNaN;
  auto it = r.params.find(spec->name);
  return it == r.params.end() ? kNaN : it->second;
}

const char* flag_name(AnalyticFlag f) {
  switch (f) {
    case AnalyticFlag::ok: return "ok";
    case AnalyticFlag::outside_validity: return "outside_validity";
    case AnalyticFlag::does_not_hold: return "does_not_hold";
  }
  return "ok";
}

RunGroups groups_of(const RunProperties& r) {
  RunGroups g;
  using R_ = ParamRole;
  const double kn = micro_param(r, r.test == TestKind::compression ? R_::normal_stiffness : R_::tension_stiffness);
  const double R = r.mean_radius, rn = micro_param(r, R_::tensile_strength);
  g.stiffness = r.E / kn * (r.dim == 3 ? R : 1.0);
  g.strength = r.peak_stress * R / rn * (r.dim == 3 ? R : 1.0);
  g.kt_kn = micro_param(r, R_::shear_stiffness) / kn;
  g.kn_r_rn = kn * R / rn;
  g.rt_rn = micro_param(r, R_::shear_strength) / rn;
  g.knc_knt = micro_param(r, R_::normal_stiffness) / micro_param(r, R_::tension_stiffness);
  return g;
}

namespace {

// The pairs' groups that vary, and the optional law parameters among them
// (the strength extensions, the interaction range, damping: parameters with
// a default, outside the groups, read by name).
struct VariedGroup {
  std::string name;
  bool extension;
  double (*of)(const Ctx&);  // nullptr for an optional parameter (read by name)
};

double extension_value(const Ctx& k, const std::string& name) {
  auto it = k.c->params.find(name);
  return it == k.c->params.end() ? kNaN : it->second;
}

std::vector<VariedGroup> varied_groups(const std::vector<Ctx>& pairs) {
  std::vector<VariedGroup> all = {{"K_T/K_nc", false, [](const Ctx& k) { return k.gc.kt_kn; }},
                                  {"R_T/R_n", false, [](const Ctx& k) { return k.gc.rt_rn; }},
                                  {"K_nc R/R_n", false, [](const Ctx& k) { return k.gc.kn_r_rn; }},
                                  {"K_nc/K_nt", false, [](const Ctx& k) { return k.gc.knc_knt; }}};
  if (pairs.empty()) return {};
  if (const LawSchema* schema = schema_of(pairs.front().c->law))
    for (const ParamSpec& p : schema->params)
      if (!p.required()) all.push_back({p.name, true, nullptr});
  std::vector<VariedGroup> out;
  for (const VariedGroup& g : all) {
    double lo = INFINITY, hi = -INFINITY;
    for (const Ctx& k : pairs) {
      const double v = g.of ? g.of(k) : extension_value(k, g.name);
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (hi > lo && hi - lo > 1e-9 * std::max(std::abs(hi), std::abs(lo))) out.push_back(g);
  }
  return out;
}

struct Output {
  const char* name;     // for the influence table
  const char* id;       // relation id stem
  const char* label;    // axis label, enhanced text
  const char* test;
  double (*of)(const Ctx&);
};

const Output kOutputs[] = {
    {"σc/σt", "sc_st", "σ_c/σ_t [-]", "pair", [](const Ctx& k) { return sc(k) / st(k); }},
    {"E/K_nc", "E_Kn", "E/K_{nc} (2D), E R/K_{nc} (3D) [-]", "compression", [](const Ctx& k) { return k.gc.stiffness; }},
    {"ν", "nu", "Poisson ratio ν [-]", "compression", nuc},
    {"σt R/R_n", "strength", "σ_t R/R_n (2D), σ_t R^2/R_n (3D) [-]", "tension", St},
};

// The influence table over every varied group, and one scatter figure of
// each output against each varied optional law parameter.
void add_influence(RelationStudy& s, const std::vector<Ctx>& pairs) {
  if (pairs.size() < 3) return;
  for (const VariedGroup& g : varied_groups(pairs)) {
    for (const Output& o : kOutputs) {
      Relation rel;
      for (const Ctx& k : pairs) {
        const double x = g.of ? g.of(k) : extension_value(k, g.name), y = o.of(k);
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        rel.x.push_back(x);
        rel.y.push_back(y);
        rel.sources.push_back(k.c->source + " + " + k.t->source);
      }
      s.influence.push_back({g.name, o.name, spearman_rho(rel.x, rel.y), rel.x.size()});
      if (!g.extension || rel.x.empty()) continue;
      rel.id = cat(o.id, "_vs_", g.name, ".", o.test);
      rel.test = o.test;
      rel.x_label = g.name + " [-]";
      rel.y_label = o.label;
      rel.title = cat(o.name, " against the law parameter ", g.name, " (compression/tension pairs)");
      // a log axis for parameters varied over decades (kr, mr), not for one like range (1-1.6)
      const auto [lo, hi] = std::minmax_element(rel.x.begin(), rel.x.end());
      rel.logx = *lo > 0 && *hi / *lo > 3;
      rel.skipped = "scatter over a sweep that varies other groups too: no model fitted; Spearman ρ in the influence table";
      s.relations.push_back(std::move(rel));
    }
  }
}

}  // namespace

RelationStudy study_relations(const std::vector<RunProperties>& all) {
  RelationStudy s;
  std::vector<const RunProperties*> runs;
  for (const RunProperties& r : all) {
    if (runs.empty()) s.dim = r.dim;
    if (r.dim != s.dim) {
      s.notes.push_back(cat("'", r.source, "' left out: dim ", r.dim, " differs from the set's dim ", s.dim));
      continue;
    }
    runs.push_back(&r);
    (r.test == TestKind::compression ? s.compression_runs : s.tension_runs)++;
  }

  // Per-test relations.
  for (TestKind test : {TestKind::compression, TestKind::tension}) {
    const Names n = names(s.dim, test);
    for (const RelSpec& spec : kRelations) {
      Relation rel;
      rel.test = test_name(test);
      rel.id = std::string(spec.base) + "." + rel.test;
      rel.x_label = spec.x_label(n);
      rel.y_label = spec.y_label(n);
      rel.title = rel.y_label.substr(0, rel.y_label.rfind(" [")) + " against " + rel.x_label.substr(0, rel.x_label.rfind(" [")) +
                  " (" + rel.test + ")";
      for (const RunProperties* r : runs) {
        if (r->test != test) continue;
        const RunGroups g = groups_of(*r);
        const double x = spec.x(*r, g), y = spec.y(*r, g);
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        rel.x.push_back(x);
        rel.y.push_back(y);
        rel.sources.push_back(r->source);
      }
      if (rel.x.empty()) continue;  // no run of this test carries these groups
      fit_if_enough(rel, [&] { return run_fit(spec.kind, rel.x, rel.y); });
      s.relations.push_back(std::move(rel));
    }
  }

  // Compression/tension pairs with the same micro parameters.
  std::vector<Ctx> singles, pairs;
  for (const RunProperties* r : runs) {
    if (r->test != TestKind::compression) continue;
    Ctx k;
    k.c = r;
    k.gc = groups_of(*r);
    singles.push_back(k);
  }
  const RunPairs paired = pair_runs(runs);
  for (const auto& [c, t] : paired.pairs) {
    Ctx k;
    k.c = c;
    k.gc = groups_of(*c);
    k.t = t;
    k.gt = groups_of(*t);
    pairs.push_back(k);
  }
  const std::size_t unpaired_c = paired.unpaired_compression;
  const std::size_t unpaired_t = paired.unpaired_tension;
  s.pairs = pairs.size();
  if (unpaired_c || unpaired_t)
    s.notes.push_back(cat(unpaired_c, " compression and ", unpaired_t,
                          " tension runs have no partner with the same micro parameters: left out of the paired relations"));

  // σc/σt against R_T/R_n needs pairs.
  {
    Relation rel;
    rel.id = "sc_st_vs_RT_Rn.pair";
    rel.test = "pair";
    rel.x_label = "R_T/R_n [-]";
    rel.y_label = "σ_c/σ_t [-]";
    rel.title = "σ_c/σ_t against R_T/R_n (compression/tension pairs)";
    for (const Ctx& k : pairs) {
      const double x = k.gc.rt_rn, y = sc(k) / st(k);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      rel.x.push_back(x);
      rel.y.push_back(y);
      rel.sources.push_back(k.c->source + " + " + k.t->source);
    }
    if (!rel.x.empty()) {
      fit_if_enough(rel, [&] { return fit_linear_or_two_regime(rel.x, rel.y); });
      s.relations.push_back(std::move(rel));
    }
  }

  // Analytic relations and their overlays.
  for (const EqSpec& eq : kEquations) {
    AnalyticCheck a;
    a.eq = eq.eq;
    a.statement = eq.statement;
    a.scope = eq.pair ? "compression/tension pairs" : "compression runs";
    const Validity* valid = validity_of(eq.eq);
    if (valid) a.validity = valid->text;
    Overlay ov;
    ov.label = cat("eq. ", eq.eq);
    for (const Ctx& k : eq.pair ? pairs : singles) {
      const double sim = eq.simulated(k), ana = eq.analytic(k);
      if (!std::isfinite(sim) || !std::isfinite(ana)) continue;
      a.simulated.push_back(sim);
      a.analytic.push_back(ana);
      a.sources.push_back(eq.pair ? k.c->source + " + " + k.t->source : k.c->source);
      if (valid && !valid->holds(k)) ++a.outside_validity;
      if (eq.overlay) ov.x.push_back(eq.overlay_x(k));
    }
    if (eq.scale_fitted && a.simulated.size() >= 2) {
      // (1 − a_o) by least squares through the origin: the monograph leaves a_o open.
      double num = 0, den = 0;
      for (std::size_t i = 0; i < a.simulated.size(); ++i) num += a.simulated[i] * a.analytic[i], den += a.analytic[i] * a.analytic[i];
      const double scale = den > 0 ? num / den : kNaN;
      for (double& v : a.analytic) v *= scale;
      a.fitted.push_back({"a_o", 1.0 - scale});
    } else if (eq.scale_fitted) {
      a.simulated.clear();
      a.analytic.clear();
      a.outside_validity = 0;
    }
    if (eq.overlay && !a.analytic.empty()) {
      ov.y = a.analytic;
      for (Relation& rel : s.relations)
        if (rel.id == eq.overlay) rel.overlays.push_back(ov);
    }
    if (!eq.check) continue;
    if (a.simulated.empty())
      a.skipped = eq.pair ? (pairs.empty() ? "no compression/tension pair with the same micro parameters"
                                           : "the pairs lack a parameter or value it needs")
                          : (singles.empty() ? "no compression run"
                                             : eq.scale_fitted ? "fewer than 2 compression runs to fit a_o"
                                                               : "the runs lack a parameter it needs (param.*, meta.mean_radius)");
    summarise_errors(a);
    s.analytic.push_back(std::move(a));
  }
  add_influence(s, pairs);
  return s;
}

}  // namespace demlab
