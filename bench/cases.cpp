#include "bench/cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include "bench/shuffle.hpp"
#include "bench/timing.hpp"
#include "engine/core/error.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/specimen/generate.hpp"

namespace demlab::bench {
namespace {

// Particles re-ordered by cell at the first Verlet rebuild and every 20th
// after, as a protocol should ask for (Simulation::set_sort_interval).
constexpr int kSortInterval = 20;

// Resident set size of this process [bytes].
double rss_bytes() {
  std::ifstream in("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  in >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * 4096.0;
}

// The first n sites of a close-packed lattice (FCC in 3D, hexagonal in 2D)
// of spacing s in a box grown until it holds n; sites come layer by layer,
// so only the last layer is partial.
template <int D>
std::vector<typename Dim<D>::Vec> close_packed(int n, double s) {
  using Vec = typename Dim<D>::Vec;
  double side = s * std::pow(static_cast<double>(n), 1.0 / D);
  for (;;) {
    Box<D> box{Vec::Zero(), Vec::Constant(side)};
    auto sites = lattice<D>(box, 0.5 * s, true);
    if (static_cast<int>(sites.size()) >= n) {
      sites.resize(n);
      return sites;
    }
    side *= 1.02;
  }
}

template <int D>
void dump_state(const Simulation<D>& sim, const std::string& path) {
  const ParticleStore<D>& p = sim.particles();
  std::vector<int> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p.id[a] < p.id[b]; });
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) input_error("bench: cannot write '", path, "'");
  auto put = [&](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) {
      std::fprintf(f, " %.17g", v);
    } else {
      for (int c = 0; c < v.size(); ++c) std::fprintf(f, " %.17g", v[c]);
    }
  };
  for (int i : order) {
    std::fprintf(f, "%lld", static_cast<long long>(p.id[i]));
    put(p.x[i]);
    put(p.v[i]);
    put(p.w[i]);
    put(p.f[i]);
    put(p.t[i]);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

constexpr int64_t kBenchSample = 100;  // steps per step() call, and between the samples of the contact count

// Times `steps` steps after `warmup` untimed ones (the first Verlet build and
// the bond set-up belong to the specimen, not to the stepping).
template <int D>
CaseResult time_steps(Simulation<D>& sim, const char* name, const CaseOptions& o, int64_t steps, double setup_s,
                      double rss0) {
  sim.step(2);
  CaseResult res;
  res.name = name;
  res.dim = D;
  res.threads = o.threads;
  res.particles = sim.particles().size();
  res.steps = steps;
  res.setup_seconds = setup_s;
  const int64_t rebuilds0 = sim.stats().rebuilds;
  double contact_sum = 0.0;
  int64_t samples = 0;
  const auto t0 = Clock::now();
  // In calls of kBenchSample steps, as a protocol steps: a call computes its
  // instantaneous values (energies, unbalanced force) on its last step only.
  for (int64_t s = 0; s < steps; s += kBenchSample) {
    sim.step(std::min(kBenchSample, steps - s));
    contact_sum += static_cast<double>(sim.stats().contacts);
    ++samples;
  }
  res.wall_seconds = seconds_since(t0);
  res.particle_steps_per_s = static_cast<double>(res.particles) * static_cast<double>(steps) / res.wall_seconds;
  res.contacts = sim.stats().contacts;
  res.mean_contacts = samples > 0 ? contact_sum / static_cast<double>(samples) : 0.0;
  res.bonds = sim.stats().bonds_intact;
  res.rebuilds = sim.stats().rebuilds - rebuilds0;
  res.bytes_per_particle = (rss_bytes() - rss0) / std::max(1, res.particles);
  if (!o.dump.empty()) dump_state(sim, o.dump);
  return res;
}

// A dense bonded block under slow uniaxial compression between two plane
// walls. Sites of a close-packed lattice of spacing s, radii uniform in
// [0.8, 1.0]·s/2 (mean 0.9·s/2, ±11%), so neighbours sit at gaps in
// [0, 0.4]·s/2; bonds are made with a gap tolerance of 0.6·s/2, which takes
// the 12 (3D) or 6 (2D) nearest neighbours and none of the next shell
// (gap ≥ 0.83·s/2 in FCC). After bonding the Verlet tolerance goes back to
// 0.3 mean radius: intact bonds persist whatever their gap.
template <int D>
CaseResult bonded_block(const CaseOptions& o, const char* name, int64_t steps) {
  using Vec = typename Dim<D>::Vec;
  const double rss0 = rss_bytes();
  const auto t0 = Clock::now();
  const double s = 2e-3;  // lattice spacing = the largest diameter [m]
  Rng rng(o.seed);
  auto x = close_packed<D>(o.particles, s);
  std::vector<double> r(x.size());
  for (double& ri : r) ri = 0.5 * s * (1.0 - 0.2 * rng.uniform());
  shuffle(x, r, rng);

  // 2D: discs of thickness s, stiffnesses and strengths per unit thickness
  // chosen so that the contact forces equal the 3D ones.
  const double thick = D == 2 ? s : 1.0;
  const double k = 1e7 / thick;  // [N/m] in 3D, [N/m²] in 2D
  Simulation<D> sim(thick);
  const int mat = sim.add_material({"rock", 2650.0, "cimne_bonded",
                                    {{"knc", k},
                                     {"knt", 0.8 * k},
                                     {"kt", 0.4 * k},
                                     {"rn", 60.0 / thick},
                                     {"rt", 60.0 / thick},
                                     {"mu", 0.5},
                                     {"xi", 0.1},
                                     {"gap", 0.3 * s}}});
  double lo = INFINITY, hi = -INFINITY, r_sum = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sim.add_particle(x[i], r[i], mat);
    lo = std::min(lo, x[i][D - 1] - r[i]);
    hi = std::max(hi, x[i][D - 1] + r[i]);
    r_sum += r[i];
  }
  const double r_mean = r_sum / static_cast<double>(x.size());
  // Strain rate 0.5 /s: quasi-static for a block whose wave crossing takes ~1e-5 s.
  Vec up = Vec::Zero();
  up[D - 1] = 1.0;
  Vec bottom = Vec::Zero(), top = Vec::Zero();
  bottom[D - 1] = lo;
  top[D - 1] = hi;
  sim.add_wall(bottom, up, Vec::Zero(), "bottom");
  sim.add_wall(top, -up, -0.5 * (hi - lo) * up, "top");
  sim.create_bonds();
  sim.set_skin(0.3 * r_mean);
  sim.set_sort_interval(kSortInterval);
  return time_steps(sim, name, o, steps, seconds_since(t0), rss0);
}

CaseResult bonded_block_3d(const CaseOptions& o) {
  return bonded_block<3>(o, "bonded_block_3d", o.steps > 0 ? o.steps : 500);
}
CaseResult bonded_block_2d(const CaseOptions& o) {
  return bonded_block<2>(o, "bonded_block_2d", o.steps > 0 ? o.steps : 1000);
}

// Unbonded spheres settling under gravity in an open box: the transient
// contact path (contacts forming and leaving, frequent Verlet rebuilds).
// A dilute cloud in free fall would measure nothing, so the spheres (radius
// 0.935–1.1 mm, 1.02 mm ± 8%) start on FCC sites one largest diameter apart
// (solid fraction ≈ 0.6) with random velocities of up to 0.05 m/s; the
// lattice collapses under gravity and the bed forms within the default
// 1000 steps (the mean contact count is reported). The soft spring
// (1 kN/m, overlap ≈ 0.3% of r at the bottom of the bed) is usual for
// settling and keeps the number of steps small.
CaseResult settling_3d(const CaseOptions& o) {
  using Vec = Eigen::Vector3d;
  const double rss0 = rss_bytes();
  const auto t0 = Clock::now();
  const double r_max = 1.1e-3, s = 2.0 * r_max;
  Rng rng(o.seed);
  auto x = close_packed<3>(o.particles, s);
  std::vector<double> r(x.size());
  for (double& ri : r) ri = rng.uniform(0.85 * r_max, r_max);
  shuffle(x, r, rng);
  Simulation<3> sim;
  const int mat = sim.add_material(
      {"glass", 2500.0, "cimne_bonded",
       {{"knc", 1e3}, {"knt", 1e3}, {"kt", 0.4e3}, {"rn", 0.0}, {"rt", 0.0}, {"mu", 0.5}, {"xi", 0.2}}});
  Vec lo = Vec::Constant(INFINITY), hi = Vec::Constant(-INFINITY);
  for (size_t i = 0; i < x.size(); ++i) {
    const int k = sim.add_particle(x[i], r[i], mat);
    for (int c = 0; c < 3; ++c) sim.particles().v[k][c] = rng.uniform(-0.05, 0.05);
    lo = lo.cwiseMin(x[i] - Vec::Constant(r[i]));
    hi = hi.cwiseMax(x[i] + Vec::Constant(r[i]));
  }
  for (int a = 0; a < 3; ++a) {
    Vec n = Vec::Zero();
    n[a] = 1.0;
    sim.add_wall(lo, n, Vec::Zero());
    if (a < 2) sim.add_wall(hi, -n, Vec::Zero());
  }
  sim.set_gravity(Vec(0.0, 0.0, -9.81));
  sim.set_sort_interval(kSortInterval);
  return time_steps(sim, "settling_3d", o, o.steps > 0 ? o.steps : 1000, seconds_since(t0), rss0);
}

}  // namespace

const std::vector<CaseInfo>& cases() {
  static const std::vector<CaseInfo> table = {
      {"bonded_block_3d", 500, &bonded_block_3d,
       "dense bonded FCC block of spheres (cimne_bonded), slow compression between walls"},
      {"settling_3d", 1000, &settling_3d, "unbonded spheres collapsing under gravity in a box"},
      {"bonded_block_2d", 1000, &bonded_block_2d, "dense bonded hexagonal block of discs, slow compression"},
  };
  return table;
}

const CaseInfo* find_case(const std::string& name) {
  for (const CaseInfo& c : cases())
    if (name == c.name) return &c;
  return nullptr;
}

}  // namespace demlab::bench
