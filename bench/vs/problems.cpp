#include "bench/vs/problems.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bench/shuffle.hpp"
#include "bench/timing.hpp"
#include "engine/sim/measure.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/specimen/generate.hpp"

namespace demlab::bench {

namespace {

using Vec = Eigen::Vector3d;

double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * M_PI * r * r * r; }

// The engine's coordination() (particle–particle contacts), and what the
// peers report beside it: walls counted too, rattlers and the 4–6 fraction.
struct PackingContacts {
  Coordination particles;     // engine/sim/measure.hpp
  double mean_with_walls = 0.0;
  double rattlers = 0.0;      // fraction of particles with fewer than 2 contacts (walls included)
  double within_4_6 = 0.0;    // fraction of particles with 4..6 contacts (walls included)
};

PackingContacts packing_contacts(Simulation<3>& sim) {
  sim.rebuild_contacts();
  PackingContacts c;
  c.particles = coordination(sim);
  const auto& p = sim.particles();
  std::vector<int> count(p.size(), 0);
  for (const PairGap& g : pair_gaps(sim, false, 0.0)) {
    if (g.gap >= 0.0) continue;  // overlapping now, as the peers count a contact
    ++count[g.i];
    ++count[g.j];
  }
  const double n = static_cast<double>(p.size());
  int64_t with_walls = 0;
  for (int i = 0; i < p.size(); ++i) {
    for (const auto& w : sim.walls())
      if ((p.x[i] - w.point).dot(w.normal) < p.r[i]) ++count[i];
    with_walls += count[i];
    c.rattlers += count[i] < 2;
    c.within_4_6 += count[i] >= 4 && count[i] <= 6;
  }
  c.mean_with_walls = static_cast<double>(with_walls) / n;
  c.rattlers /= n;
  c.within_4_6 /= n;
  return c;
}

LawParams packing_law(const VsSpecimen& s) {
  const double kn = s.param("kn");
  return {{"knc", kn}, {"knt", kn}, {"kt", s.param("kt")}, {"rn", 0.0},
          {"rt", 0.0}, {"mu", s.param("mu")}, {"xi", s.param("xi")}};
}

}  // namespace

// (a) 20,000 spheres r = 1 mm ± 10 % on the sites of a loose FCC lattice
// (spacing 2.3 mm, solid fraction ≈ 0.5) in a square box, collapsed under
// gravity, frictionless, with local damping 0.7 until the translational
// kinetic energy is below 1e-5 of the potential energy of lifting every
// sphere by its radius (mean speed ≈ 0.4 mm/s). Footprint
// 40 mm × 40 mm at 20,000 (scaled with N^(1/3)), bed about 85 mm deep.
VsSpecimen prepare_packing(int n, uint64_t seed) {
  VsSpecimen s;
  s.problem = "packing";
  const double r_mean = 1e-3, r_min = 0.9e-3, r_max = 1.1e-3, rho = 2500.0, g = 9.81;
  const double spacing = 2.3e-3;
  const double side = std::max(10e-3, 40e-3 * std::cbrt(n / 20000.0));
  s.set_param("kn", 1e3);       // normal stiffness [N/m], walls too
  s.set_param("kt", 0.4e3);     // tangential stiffness [N/m]
  s.set_param("mu", 0.5);       // Coulomb friction, particles and walls
  s.set_param("xi", 0.1);       // contact damping ratio: c = 2 xi sqrt(m_eff kn), normal only
  s.set_param("density", rho);  // [kg/m³]
  s.set_param("gravity", g);    // [m/s²], along −z
  s.set_param("box_x", side);   // side walls at x = 0, box_x and y = 0, box_y; floor at z = 0
  s.set_param("box_y", side);
  s.set_param("skin", 0.3 * r_mean);  // Verlet distance [m] (demlab c_tol, LIGGGHTS neighbor skin, YADE verletDist)

  Rng rng(seed);
  std::vector<Vec> x;
  for (double height = 2.0 * n * std::pow(spacing, 3) / (side * side);; height *= 1.3) {
    x = lattice<3>(Box<3>{Vec::Zero(), Vec(side, side, height)}, 0.5 * spacing, true);
    if (static_cast<int>(x.size()) >= n) break;
  }
  std::stable_sort(x.begin(), x.end(), [](const Vec& a, const Vec& b) { return a.z() < b.z(); });
  x.resize(n);
  std::vector<double> r(n);
  for (double& ri : r) ri = rng.uniform(r_min, r_max);
  shuffle(x, r, rng);

  // Settled frictionless (as demlab's compaction): the densest bed the
  // radii allow, about 6 contacts a sphere; the timed part then has μ.
  Simulation<3> sim;
  LawParams settle_law = packing_law(s);
  settle_law["mu"] = 0.0;
  const int mat = sim.add_material({"glass_settling", rho, "cimne_bonded", settle_law});
  for (int i = 0; i < n; ++i) {
    const int k = sim.add_particle(x[i], r[i], mat);
    for (int c = 0; c < 3; ++c) sim.particles().v[k][c] = rng.uniform(-0.05, 0.05);
  }
  sim.add_wall(Vec::Zero(), Vec::UnitZ());
  sim.add_wall(Vec::Zero(), Vec::UnitX());
  sim.add_wall(Vec(side, 0, 0), -Vec::UnitX());
  sim.add_wall(Vec::Zero(), Vec::UnitY());
  sim.add_wall(Vec(0, side, 0), -Vec::UnitY());
  sim.set_gravity(Vec(0, 0, -g));
  sim.set_skin(s.param("skin"));
  sim.set_sort_interval(20);
  sim.set_damping({GlobalDamping::kLocal, 0.7, 0.7});  // settling only (as demlab.compaction)
  const double dt = sim.time_step();  // demlab's own rule: 0.2 × the critical step
  s.set_param("dt", dt);

  double m_sum = 0.0;
  for (double ri : r) m_sum += sphere_mass(ri, rho);
  const double ke_scale = m_sum * g * r_mean;
  int64_t steps = 0;
  double ke_ratio = INFINITY;
  // The frictionless bed creeps slowly below 1e-4 (20,000 spheres: 1.4e-4
  // at 40,000 steps, 2e-4 at 50,000): at most 30,000 steps, and the file
  // records the ratio reached. Every code starts from the same positions at
  // rest, so what is left of the settling is the same for all of them.
  const int64_t max_steps = 30000;
  while (steps < max_steps) {
    sim.step(1000);
    steps += 1000;
    // translation only: a rattler may spin for ever without moving
    ke_ratio = sim.energy().kinetic_translation / ke_scale;
    if (steps % 10000 == 0)
      std::fprintf(stderr, "bench --vs prepare packing: %lld steps, kinetic/(m g r) = %.3g\n",
                   static_cast<long long>(steps), ke_ratio);
    if (steps >= 10000 && ke_ratio < 1e-5) break;  // mean speed ≈ 0.4 mm/s, below the lid speed
  }
  const PackingContacts c = packing_contacts(sim);
  // Positions in a random order again (the engine sorted them by cell): a
  // code that does not sort must not profit from a tidy order.
  const auto& p = sim.particles();
  std::vector<Vec> xs(p.x.begin(), p.x.end());
  std::vector<double> rs(p.r.begin(), p.r.end());
  shuffle(xs, rs, rng);
  double top = -INFINITY;
  for (int i = 0; i < n; ++i) top = std::max(top, xs[i].z() + rs[i]);
  s.set_param("lid_z", top);      // the lid starts touching the highest sphere
  s.set_param("lid_v", 1e-3);     // and descends at 1 mm/s [m/s]
  s.set_param("steps", 20000);    // timed steps
  s.set_info("settle_steps", static_cast<double>(steps));
  s.set_info("settle_kinetic_ratio", ke_ratio);
  s.set_info("coordination", c.particles.mean);
  s.set_info("coordination_with_walls", c.mean_with_walls);
  s.set_info("fraction_4_to_6_contacts", c.within_4_6);
  s.set_info("rattlers", c.rattlers);
  s.set_info("contacts", static_cast<double>(c.particles.contacts));
  s.x = std::move(xs);
  s.r = std::move(rs);
  if (steps >= max_steps)
    std::fprintf(stderr, "bench --vs prepare packing: note: stopped at %lld steps, kinetic ratio %.3g (target 1e-5)\n",
                 static_cast<long long>(steps), ke_ratio);
  return s;
}

// (b) About 10,000 spheres r = 1 mm ± 30 % placed at random (solid fraction
// 0.3) in a cube, compacted frictionless by six walls under servo control to
// p = 1e-3 K_n / R̄ (overlaps ≈ 1e-3 of a diameter), then bonded: every pair
// with a gap of at most bond_gap = 0.1 R̄. The side walls are then removed;
// the block is loaded between a fixed bottom platen and a top platen
// moving down at a strain rate of 2 /s (quasi-static: a wave crosses the
// block in ~3e-5 s).
VsSpecimen prepare_block(int n, uint64_t seed) {
  VsSpecimen s;
  s.problem = "block";
  const double r_mean = 1e-3, rho = 2650.0, k = 1e7;
  s.set_param("kn", k);          // normal stiffness, compression and tension (K_nc = K_nt) [N/m]
  s.set_param("kt", 0.4 * k);    // tangential stiffness [N/m]
  s.set_param("rn", 60.0);       // bond normal (tensile) strength [N]
  s.set_param("rt", 60.0);       // bond shear strength [N]
  s.set_param("mu", 0.5);        // friction of unbonded contacts
  s.set_param("xi", 0.0);        // no contact dashpot (YADE's CohFrictPhys has none) ...
  s.set_param("local_damping", 0.2);  // ... the same local damping in both instead
  s.set_param("density", rho);
  s.set_param("bond_gap", 0.1 * r_mean);
  s.set_param("skin", 0.3 * r_mean);

  Rng rng(seed);
  RadiusDistribution dist;
  dist.r_min = 0.7 * r_mean;
  dist.r_max = 1.3 * r_mean;
  std::vector<double> r = sample_radii(n, dist, rng);
  double vol = 0.0;
  for (double ri : r) vol += 4.0 / 3.0 * M_PI * ri * ri * ri;
  const double side = std::cbrt(vol / 0.3);
  std::sort(r.begin(), r.end(), std::greater<>());
  std::vector<Vec> x = place_random<3>(Box<3>{Vec::Zero(), Vec::Constant(side)}, r, rng);
  shuffle(x, r, rng);

  Simulation<3> sim;
  const int mat = sim.add_material({"compaction", rho, "cimne_bonded",
                                    {{"knc", k}, {"knt", k}, {"kt", 0.4 * k}, {"rn", 0.0}, {"rt", 0.0},
                                     {"mu", 0.0}, {"xi", 0.1}}});
  for (int i = 0; i < n; ++i) sim.add_particle(x[i], r[i], mat);
  int lo_w[3], hi_w[3];
  for (int a = 0; a < 3; ++a) {
    lo_w[a] = sim.add_wall(Vec::Zero(), Vec::Unit(a));
    hi_w[a] = sim.add_wall(Vec::Constant(side), -Vec::Unit(a));
  }
  sim.set_damping({GlobalDamping::kLocal, 0.5, 0.5});
  sim.set_skin(s.param("skin"));
  const double dt = sim.time_step();
  const double p_target = 1e-3 * k / r_mean;
  const double v_max = 5e-4 * r_mean / dt;
  int64_t steps = 0;
  bool done = false;
  while (!done && steps < 400000) {
    sim.step(50);
    steps += 50;
    done = sim.stats().unbalanced_ratio < 0.02;
    double sig[3];
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const auto& wl = sim.walls()[lo_w[a]];
      const auto& wh = sim.walls()[hi_w[a]];
      const double area = (sim.walls()[hi_w[b]].point[b] - sim.walls()[lo_w[b]].point[b]) *
                          (sim.walls()[hi_w[c]].point[c] - sim.walls()[lo_w[c]].point[c]);
      sig[a] = 0.5 * (std::abs(wl.force[a]) + std::abs(wh.force[a])) / area;
      const double v = v_max * std::clamp((p_target - sig[a]) / p_target, -1.0, 1.0);
      sim.set_wall_velocity(lo_w[a], v * Vec::Unit(a));
      sim.set_wall_velocity(hi_w[a], -v * Vec::Unit(a));
      done = done && std::abs(sig[a] - p_target) < 0.05 * p_target;
    }
    if (steps % 5000 == 0)
      std::fprintf(stderr, "bench --vs prepare block: %lld steps, wall stress %.3g %.3g %.3g (target %.3g), unbalanced %.3g\n",
                   static_cast<long long>(steps), sig[0], sig[1], sig[2], p_target, sim.stats().unbalanced_ratio);
  }
  if (!done) std::fprintf(stderr, "bench --vs prepare block: warning: compaction did not converge in %lld steps\n",
                          static_cast<long long>(steps));
  // Particle order = file order: nothing re-sorted them (no sort interval).
  sim.rebuild_contacts();
  const double bond_gap = s.param("bond_gap");
  for (const PairGap& g : pair_gaps(sim, false, bond_gap)) s.bonds.emplace_back(g.i, g.j);
  std::sort(s.bonds.begin(), s.bonds.end());
  const auto& p = sim.particles();
  s.x.assign(p.x.begin(), p.x.end());
  s.r.assign(p.r.begin(), p.r.end());
  Vec lo = Vec::Constant(INFINITY), hi = Vec::Constant(-INFINITY);
  for (int i = 0; i < n; ++i) {
    lo = lo.cwiseMin(s.x[i] - Vec::Constant(s.r[i]));
    hi = hi.cwiseMax(s.x[i] + Vec::Constant(s.r[i]));
  }
  const double strain_rate = 10.0;  // [1/s]
  s.set_param("bottom_z", lo.z());  // platens start touching the extreme spheres
  s.set_param("top_z", hi.z());
  s.set_param("top_v", strain_rate * (hi.z() - lo.z()));  // [m/s], downwards
  s.set_param("area", (hi.x() - lo.x()) * (hi.y() - lo.y()));  // cross-section for the stress [m²]
  s.set_param("dt", dt);
  s.set_param("steps", 6000);
  s.set_info("compaction_steps", static_cast<double>(steps));
  s.set_info("compaction_pressure", p_target);
  s.set_info("solid_fraction", vol / ((hi - lo).prod()));
  s.set_info("bonds_per_particle", 2.0 * static_cast<double>(s.bonds.size()) / n);
  return s;
}

// ---------------------------------------------------------------- the timed runs

namespace {

nlohmann::ordered_json result_head(const VsSpecimen& s, int threads, int64_t steps, double dt) {
  nlohmann::ordered_json j;
  j["code"] = "demlab";
  j["problem"] = s.problem;
  j["threads"] = threads;
  j["particles"] = s.x.size();
  j["steps"] = steps;
  j["dt"] = dt;
  return j;
}

}  // namespace

nlohmann::ordered_json run_packing(const VsSpecimen& s, int64_t steps, int threads) {
  const auto t_setup = Clock::now();
  const double dt = s.param("dt"), bx = s.param("box_x"), by = s.param("box_y");
  Simulation<3> sim;
  const int mat = sim.add_material({"glass", s.param("density"), "cimne_bonded", packing_law(s)});
  for (size_t i = 0; i < s.x.size(); ++i) sim.add_particle(s.x[i], s.r[i], mat);
  sim.add_wall(Vec::Zero(), Vec::UnitZ(), Vec::Zero(), "floor");
  sim.add_wall(Vec::Zero(), Vec::UnitX());
  sim.add_wall(Vec(bx, 0, 0), -Vec::UnitX());
  sim.add_wall(Vec::Zero(), Vec::UnitY());
  sim.add_wall(Vec(0, by, 0), -Vec::UnitY());
  const int lid = sim.add_wall(Vec(0, 0, s.param("lid_z")), -Vec::UnitZ(), Vec(0, 0, -s.param("lid_v")), "lid");
  sim.set_gravity(Vec(0, 0, -s.param("gravity")));
  sim.set_time_step(dt);
  sim.set_skin(s.param("skin"));
  sim.set_sort_interval(20);
  sim.step(2);  // warm-up, untimed in every code
  const double setup_s = seconds_since(t_setup);
  double lid_tail = 0.0;
  int64_t tail_n = 0;
  const int64_t tail_from = steps - steps / 10;
  const auto t0 = Clock::now();
  // Sampled every 100 steps, as the peers sample it (a Python call per step
  // would slow YADE down), and stepped as sampled: a step() call computes
  // its instantaneous values (energies, unbalanced force) on its last step
  // only, as LIGGGHTS computes its thermo output on output steps.
  for (int64_t k = 0; k < steps;) {
    const int64_t n = std::min<int64_t>(100 - k % 100, steps - k);
    sim.step(n);
    k += n;
    if (k > tail_from && k % 100 == 0) {
      lid_tail += sim.walls()[lid].force.z();
      ++tail_n;
    }
  }
  const double secs = seconds_since(t0);
  auto j = result_head(s, threads, steps, dt);
  j["seconds"] = secs;
  j["particle_steps_per_s"] = static_cast<double>(s.x.size()) * static_cast<double>(steps) / secs;
  j["setup_seconds"] = setup_s;
  j["contacts"] = sim.stats().contacts;
  j["coordination"] = 2.0 * static_cast<double>(sim.stats().contacts) / static_cast<double>(s.x.size());
  j["lid_force"] = sim.walls()[lid].force.z();                 // [N], particles pushing the lid up
  j["lid_force_last10"] = tail_n ? lid_tail / static_cast<double>(tail_n) : 0.0;  // mean over the last 10 % of steps
  j["kinetic_energy"] = sim.energy().kinetic();
  return j;
}

nlohmann::ordered_json run_block(const VsSpecimen& s, int64_t steps, int threads) {
  const auto t_setup = Clock::now();
  const double dt = s.param("dt"), kn = s.param("kn"), alpha = s.param("local_damping");
  Simulation<3> sim;
  const int mat = sim.add_material({"rock", s.param("density"), "cimne_bonded",
                                    {{"knc", kn}, {"knt", kn}, {"kt", s.param("kt")}, {"rn", s.param("rn")},
                                     {"rt", s.param("rt")}, {"mu", s.param("mu")}, {"xi", s.param("xi")},
                                     {"gap", s.param("bond_gap")}}});
  for (size_t i = 0; i < s.x.size(); ++i) sim.add_particle(s.x[i], s.r[i], mat);
  sim.add_wall(Vec(0, 0, s.param("bottom_z")), Vec::UnitZ(), Vec::Zero(), "bottom");
  const int top = sim.add_wall(Vec(0, 0, s.param("top_z")), -Vec::UnitZ(), Vec(0, 0, -s.param("top_v")), "top");
  if (alpha > 0.0) sim.set_damping({GlobalDamping::kLocal, alpha, alpha});
  sim.set_time_step(dt);
  const int64_t made = sim.create_bonds(s.param("bond_gap"));
  sim.set_skin(s.param("skin"));
  sim.set_sort_interval(20);
  sim.step(2);
  const double setup_s = seconds_since(t_setup);
  double peak = -INFINITY;
  int64_t peak_step = 0;
  const auto t0 = Clock::now();
  for (int64_t k = 0; k < steps;) {
    const int64_t n = std::min<int64_t>(20 - k % 20, steps - k);  // sampled every 20 steps, as in YADE
    sim.step(n);
    k += n;
    if (k % 20 != 0) continue;
    const double f = sim.walls()[top].force.z();
    if (f > peak) {
      peak = f;
      peak_step = k;
    }
  }
  const double secs = seconds_since(t0);
  const double area = s.param("area");
  auto j = result_head(s, threads, steps, dt);
  j["seconds"] = secs;
  j["particle_steps_per_s"] = static_cast<double>(s.x.size()) * static_cast<double>(steps) / secs;
  j["setup_seconds"] = setup_s;
  j["bonds_file"] = s.bonds.size();
  j["bonds_start"] = made;
  j["bonds_end"] = sim.stats().bonds_intact;
  j["contacts"] = sim.stats().contacts;
  j["peak_force"] = peak;                 // [N] on the top platen
  j["peak_step"] = peak_step;
  j["peak_stress"] = peak / area;         // [Pa]
  j["end_force"] = sim.walls()[top].force.z();
  j["strain_at_peak"] = s.param("top_v") * dt * static_cast<double>(peak_step) /
                        (s.param("top_z") - s.param("bottom_z"));
  return j;
}

}  // namespace demlab::bench
