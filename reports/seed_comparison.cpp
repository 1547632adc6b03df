#include "reports/seed_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/core/error.hpp"
#include "reports/relations.hpp"

namespace demlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBandwidthFraction = 0.2;  // of each group's range over the set
constexpr double kMinEffectivePoints = 10.0;
constexpr double kLowKnRRn = 100.0;  // the seed's low end of K_n R/R_n (fig. 42–45: "as K_n decreases")

std::string num3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// One compression/tension pair in the strength groups (compression's K_nc R/R_n).
struct PairPoint {
  double kn_r_rn, kt_kn, rt_rn, mu;
  double sc, st;  // σc R/R_n, σt R/R_n
};

struct Split {
  std::vector<const RunProperties*> all, compression, tension;
};

Split two_d_runs(const std::vector<RunProperties>& runs, std::vector<std::string>& notes) {
  Split s;
  std::size_t other = 0;
  for (const RunProperties& r : runs) {
    if (r.dim != 2) {
      ++other;
      continue;
    }
    s.all.push_back(&r);
    (r.test == TestKind::compression ? s.compression : s.tension).push_back(&r);
  }
  if (other) notes.push_back(cat(other, " 3D run(s) left out of the rows: the seed's figures are of 2D discs"));
  return s;
}

std::vector<PairPoint> pair_points(const std::vector<const RunProperties*>& runs) {
  std::vector<PairPoint> out;
  for (const auto& [c, t] : pair_runs(runs).pairs) {
    const RunGroups gc = groups_of(*c), gt = groups_of(*t);
    const PairPoint p{gc.kn_r_rn, gc.kt_kn, gc.rt_rn, micro_param(*c, ParamRole::friction), gc.strength, gt.strength};
    if (std::isfinite(p.kn_r_rn) && p.kn_r_rn > 0 && p.kt_kn > 0 && p.rt_rn > 0 && std::isfinite(p.mu) &&
        std::isfinite(p.sc) && std::isfinite(p.st) && p.st > 0)
      out.push_back(p);
  }
  return out;
}

// The four coordinates of the local fit.
struct Coords {
  static constexpr int kCount = 4;
  static constexpr const char* kName[kCount] = {"K_n R/R_n", "K_T/K_n", "R_T/R_n", "μ"};
  static std::vector<double> of(const PairPoint& p) { return {std::log(p.kn_r_rn), std::log(p.kt_kn), std::log(p.rt_rn), p.mu}; }
  static std::vector<double> of(const SeedPoint& s) { return {std::log(s.kn_r_rn), std::log(s.kt_kn), std::log(s.rt_rn), s.mu}; }
};

// A local fit of one output over the pairs at a point; NaN with the reason
// when the point lies outside the set or too few points carry it.
struct LocalValue {
  double value = kNaN, points = 0.0;
  std::string held;  // groups the set holds fixed, with their value
  std::string why_not;
};

LocalValue local_value(const std::vector<PairPoint>& pts, const SeedPoint& at, double (*output)(const PairPoint&)) {
  LocalValue out;
  if (pts.size() < 6) {
    out.why_not = cat(pts.size(), " compression/tension pair(s), expected at least 6");
    return out;
  }
  const std::vector<double> z0 = Coords::of(at);
  std::vector<std::vector<double>> all;  // every pair's coordinates, once
  std::vector<double> lo(Coords::kCount, INFINITY), hi(Coords::kCount, -INFINITY);
  for (const PairPoint& p : pts) {
    all.push_back(Coords::of(p));
    for (int k = 0; k < Coords::kCount; ++k) lo[k] = std::min(lo[k], all.back()[k]), hi[k] = std::max(hi[k], all.back()[k]);
  }
  std::vector<int> varied;
  for (int k = 0; k < Coords::kCount; ++k) {
    if (hi[k] - lo[k] <= 1e-9 * std::max(1.0, std::abs(hi[k]))) {
      out.held += cat(out.held.empty() ? "" : ", ", Coords::kName[k], " held at ", num3(k == 3 ? hi[k] : std::exp(hi[k])));
      continue;
    }
    if (z0[k] < lo[k] || z0[k] > hi[k]) {
      auto v = [&](double x) { return num3(k == 3 ? x : std::exp(x)); };
      out.why_not = cat("the seed's ", Coords::kName[k], " = ", v(z0[k]), " lies outside the set's ", v(lo[k]), "–", v(hi[k]));
      return out;
    }
    varied.push_back(k);
  }
  std::vector<std::vector<double>> z;
  std::vector<double> y, c0, h;
  for (int k : varied) c0.push_back(z0[k]), h.push_back(kBandwidthFraction * (hi[k] - lo[k]));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::vector<double> row;
    for (int k : varied) row.push_back(all[i][k]);
    z.push_back(row);
    y.push_back(output(pts[i]));
  }
  const LocalFit f = fit_local_linear(z, y, c0, h);
  out.points = f.effective_n;
  if (f.effective_n < kMinEffectivePoints) {
    out.why_not = cat(num3(f.effective_n), " effective points near the seed's conditions, expected at least ", kMinEffectivePoints);
    return out;
  }
  out.value = f.value;
  return out;
}

double sc_of(const PairPoint& p) { return p.sc; }
double st_of(const PairPoint& p) { return p.st; }
double ln_ratio_of(const PairPoint& p) { return std::log(p.sc / p.st); }

void judge(SeedRow& r) {
  if (!std::isfinite(r.demlab)) {
    r.difference = kNaN;
    return;
  }
  const double end = r.demlab < r.seed_lo ? r.seed_lo : r.demlab > r.seed_hi ? r.seed_hi : r.demlab;
  r.difference = end == r.demlab ? 0.0 : (r.demlab - end) / end;
  r.differs = std::abs(r.difference) > kSeedTolerance;
}

SeedRow row(const std::string& id, const std::string& quantity, const std::string& source, double lo, double hi) {
  SeedRow r;
  r.id = id, r.quantity = quantity, r.source = source, r.seed_lo = lo, r.seed_hi = hi;
  r.demlab = kNaN;
  return r;
}

// E/K_n against ν over one test's runs, ν in [0, ½] (where the seed fitted it).
void elastic_rows(const std::vector<const RunProperties*>& runs, int t, SeedComparison& s) {
  const bool comp = t == 0;
  const std::string test = comp ? "compression" : "tension", kn = comp ? "K_nc" : "K_nt";
  std::vector<double> nu, ek, x4, kt, ek_top;
  for (const RunProperties* r : runs) {
    const RunGroups g = groups_of(*r);
    if (!std::isfinite(g.stiffness) || !std::isfinite(r->nu) || !(g.kt_kn > 0)) continue;
    if (g.kt_kn >= kAsymptoteKtKn) ek_top.push_back(g.stiffness);
    if (r->nu < 0.0 || r->nu > 0.5) continue;
    nu.push_back(r->nu);
    ek.push_back(g.stiffness);
    x4.push_back(std::pow(2.0 * r->nu - 1.0, 4));
    kt.push_back(g.kt_kn);
  }
  const std::string fig34 = comp ? "§4.6.1 after fig. 34 (Table 1's line: 0.9476 − 1.7087 ν)" : "§4.6.1 after fig. 34";
  SeedRow a = row("E_Kn_at_nu0." + test, "E/" + kn + " at ν = 0 (" + test + ")", fig34, comp ? 0.95 : 0.68, comp ? 0.95 : 0.68);
  SeedRow b = row("E_Kn_at_nu05." + test, "E/" + kn + " at ν = 0.5 (" + test + ")", fig34, comp ? 0.093 : 0.013,
                  comp ? 0.093 : 0.013);
  SeedRow c = row("R2_E_Kn_nu." + test, "R² of E/" + kn + " = c0 + c1 ν (" + test + ")", "fig. 34 (and 25)",
                  comp ? 0.99 : 0.967, comp ? 0.99 : 0.967);
  const std::string est = "linear fit over the runs with 0 ≤ ν ≤ 0.5";
  for (SeedRow* r : {&a, &b, &c}) r->estimator = est, r->points = static_cast<double>(nu.size());
  try {
    s.e_nu[t] = fit_linear(nu, ek);
    s.e_nu_fitted[t] = true;
    a.demlab = s.e_nu[t](0.0);
    b.demlab = s.e_nu[t](0.5);
    c.demlab = s.e_nu[t].r2;
  } catch (const InputError& e) {
    for (SeedRow* r : {&a, &b, &c}) r->skipped = e.what();
  }

  SeedRow d = row("KT_Kn_at_nu0." + test, "K_T/" + kn + " at ν = 0 (" + test + ")",
                  comp ? "§4.6.1 after fig. 35 (Table 1's line: 3.8945)" : "§4.6.1 after fig. 35", comp ? 3.817 : 4.66,
                  comp ? 3.817 : 4.66);
  SeedRow e = row("R2_KT_Kn_nu4." + test, "R² of K_T/" + kn + " = c (2ν − 1)⁴ (" + test + ")", "fig. 29", 0.98, 0.98);
  for (SeedRow* r : {&d, &e})
    r->estimator = "least squares through the origin over the runs with 0 ≤ ν ≤ 0.5", r->points = static_cast<double>(nu.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x4.size(); ++i) sxy += x4[i] * kt[i], sxx += x4[i] * x4[i];
  if (x4.size() >= 3 && sxx > 0) {
    const double slope = sxy / sxx;
    std::vector<double> hat;
    for (double x : x4) hat.push_back(slope * x);
    d.demlab = slope;
    Fit f;
    f.model = FitModel::polynomial;
    f.formula = "y = c1 x";
    f.names = {"c0", "c1"};
    f.coefficients = {0.0, slope};
    f.parameters = 1;
    f.n = x4.size();
    f.r2 = r_squared(kt, hat);
    f.selection = "through the origin, as the seed's Table 1";
    s.kt_nu4[t] = f;
    s.kt_nu4_fitted[t] = true;
    e.demlab = f.r2;
  } else {
    d.skipped = e.skipped = cat(x4.size(), " run(s) with 0 ≤ ν ≤ 0.5, expected at least 3");
  }

  SeedRow g = row("E_Kn_asymptote." + test, "E/" + kn + " as K_T/" + kn + " grows (" + test + ")",
                  comp ? "figs. 23, 33" : "figs. 30 (0.68), 33 (0.65)", comp ? 0.9 : 0.65, comp ? 0.9 : 0.68);
  g.estimator = cat("mean over the runs with K_T/", kn, " ≥ ", kAsymptoteKtKn);
  g.points = static_cast<double>(ek_top.size());
  if (ek_top.empty()) g.skipped = cat("no run with K_T/", kn, " ≥ ", kAsymptoteKtKn);
  else {
    double sum = 0;
    for (double v : ek_top) sum += v;
    g.demlab = sum / static_cast<double>(ek_top.size());
  }
  for (SeedRow* r : {&a, &b, &c, &d}) s.rows.push_back(*r);
  if (comp) s.rows.push_back(e);  // the seed states this R² (fig. 29) for compression only
  s.rows.push_back(g);
}

void strength_rows(const std::vector<PairPoint>& pts, SeedComparison& s) {
  // "As K_n decreases": at the seed's low end, or the set's when it starts above it.
  double kn_lo = INFINITY;
  for (const PairPoint& p : pts) kn_lo = std::min(kn_lo, p.kn_r_rn);
  const SeedPoint mid, low{std::isfinite(kn_lo) ? std::max(kLowKnRRn, kn_lo) : kLowKnRRn, 1.0, 10.0, 0.839};
  struct Spec {
    const char* id;
    const char* quantity;
    const char* source;
    double lo, hi;
    const SeedPoint* at;
    double (*output)(const PairPoint&);
    bool log_output;
  };
  const Spec specs[] = {
      {"sc_R_Rn.low_kn", "σc R/R_n as K_nc R/R_n decreases", "figs. 42–43", 0.9476, 0.9476, &low, sc_of, false},
      {"st_R_Rn.low_kn", "σt R/R_n as K_nt R/R_n decreases", "figs. 44–45", 0.25, 0.25, &low, st_of, false},
      {"sc_st.mid", "σc/σt", "figs. 46–47, §4.6.4", 3.5, 3.6, &mid, ln_ratio_of, true},
      {"sc_R_Rn.plateau", "σc R/R_n where it stops rising with R_T/R_n", "figs. 48–49", 0.9, 0.9, &mid, sc_of, false},
      {"st_R_Rn.plateau", "σt R/R_n where it stops rising with R_T/R_n", "figs. 50–51", 0.25, 0.26, &mid, st_of, false},
  };
  for (const Spec& sp : specs) {
    SeedRow r = row(sp.id, sp.quantity, sp.source, sp.lo, sp.hi);
    const LocalValue v = local_value(pts, *sp.at, sp.output);
    r.estimator = cat("local linear fit over the pairs at K_n R/R_n = ", num3(sp.at->kn_r_rn), ", K_T/K_n = ", sp.at->kt_kn,
                      ", R_T/R_n = ", sp.at->rt_rn, ", μ = ", sp.at->mu, sp.log_output ? " (fitted in ln)" : "",
                      v.held.empty() ? "" : "; " + v.held);
    r.points = v.points;
    r.demlab = sp.log_output ? std::exp(v.value) : v.value;
    r.skipped = v.why_not;
    s.rows.push_back(r);
  }
}

// The seed's §4.6.4 reading of the elastic asymptotes: (E_c/K_nc)/(E_c/K_nc − E_t/K_nt) ≈ σc/σt ≈ 3.5–3.6.
void asymptote_ratio_row(SeedComparison& s) {
  const SeedRow *c = nullptr, *t = nullptr;
  for (const SeedRow& r : s.rows) {
    if (r.id == "E_Kn_asymptote.compression") c = &r;
    if (r.id == "E_Kn_asymptote.tension") t = &r;
  }
  SeedRow r = row("asymptote_ratio", "(E_c/K_nc)/(E_c/K_nc − E_t/K_nt) of the asymptotes", "§4.6.4", 3.5, 3.6);
  r.estimator = "from the two asymptote rows";
  if (!(c && t && std::isfinite(c->demlab) && std::isfinite(t->demlab))) {
    r.skipped = "an asymptote row was not evaluated";
  } else if (!(c->demlab > t->demlab)) {
    // The reading needs the tension asymptote below the compression one, as the seed's; else the ratio is
    // negative or infinite and says nothing of σc/σt.
    r.skipped = cat("the tension asymptote (", num3(t->demlab), ") is not below the compression one (",
                    num3(c->demlab), "): the reading does not apply");
  } else {
    r.demlab = c->demlab / (c->demlab - t->demlab);
    r.points = std::min(c->points, t->points);
  }
  s.rows.push_back(r);
}

}  // namespace

SeedComparison compare_with_seed(const std::vector<RunProperties>& runs) {
  SeedComparison s;
  const Split split = two_d_runs(runs, s.notes);
  s.compression_runs = split.compression.size();
  s.tension_runs = split.tension.size();
  elastic_rows(split.compression, 0, s);
  elastic_rows(split.tension, 1, s);
  asymptote_ratio_row(s);
  const std::vector<PairPoint> pts = pair_points(split.all);
  s.pairs = pts.size();
  strength_rows(pts, s);
  for (SeedRow& r : s.rows) judge(r);
  return s;
}

SeedCurve seed_strength_curve(const std::vector<RunProperties>& runs, const std::string& group, const std::string& output,
                              const std::vector<double>& xs) {
  std::vector<std::string> notes;
  const std::vector<PairPoint> pts = pair_points(two_d_runs(runs, notes).all);
  double (*out)(const PairPoint&) = output == "sc" ? sc_of : output == "st" ? st_of : ln_ratio_of;
  if (output != "sc" && output != "st" && output != "ratio") input_error("seed curve: unknown output '", output, "'");
  if (group != "kn_r_rn" && group != "rt_rn" && group != "mu") input_error("seed curve: unknown group '", group, "'");
  SeedCurve c;
  for (double x : xs) {
    SeedPoint at;
    (group == "kn_r_rn" ? at.kn_r_rn : group == "rt_rn" ? at.rt_rn : at.mu) = x;
    const LocalValue v = local_value(pts, at, out);
    c.x.push_back(x);
    c.y.push_back(output == "ratio" ? std::exp(v.value) : v.value);
  }
  return c;
}

}  // namespace demlab
