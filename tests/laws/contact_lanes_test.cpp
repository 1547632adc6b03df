// The CIMNE law's contacts four at a time (materials/laws/cimne_bonded_lanes.hpp),
// discs and spheres, against the scalar loop, which is the reference: the
// same operations lane by lane must give the same bits. First each kernel alone on four random
// contacts (each lane against the scalar loop run on that contact alone:
// intact bonds; touching unbonded contacts that stick and that slip), and
// when each must decline; then whole batches mixing bonds, touching and
// apart contacts, failing bonds and odd tails; then whole runs — a bonded
// block crushed until bonds break, with and without moment-carrying bonds,
// on one and two threads — against the scalar loop on one thread, the whole
// state compared member by member.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "engine/io/archive.hpp"
#include "engine/sim/simulation.hpp"
#include "materials/laws/cimne_bonded.hpp"
#include "materials/laws/cimne_bonded_lanes.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

template <int D>
using VecT = typename Dim<D>::Vec;

// Restores the process-wide switch after a test that turns it.
struct LanesSwitch {
  bool was = bonded_lanes_enabled();
  ~LanesSwitch() { set_bonded_lanes_enabled(was); }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
template <int N>
bool same_bits(const Eigen::Matrix<double, N, 1>& a, const Eigen::Matrix<double, N, 1>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * N) == 0;
}

// Strong enough that no bond of the specimens below fails.
const LawParams kParams{{"knc", 1e7}, {"knt", 5e6}, {"kt", 3e6}, {"rn", 1e3}, {"rt", 1e3}, {"mu", 0.5}, {"xi", 0.1}};

LawParams weak() {  // bonds stretched by more than 8 µm fail in tension
  LawParams w = kParams;
  w["rn"] = 40.0;
  return w;
}

// Moment-carrying bonds: bending and (3D) twisting springs, moment strength ×10.
LawParams with_moments(LawParams p) {
  p["kr"] = 1.0;
  p["mr"] = 10.0;
  return p;
}

// Particles along x, moving and spinning, each in contact with the next two:
// a neighbour at about 2 r (touching or just apart), the one after far apart.
// A bonded contact's points start near the midpoint, each up to 1e-5 m
// (1 % of r) off it, so the bond is stretched or pressed and sheared by up to
// K × 1e-5 m; an unbonded one carries a friction spring of up to 100 N a
// component (its Coulomb limit is at most about 100 N: both stick and slip),
// zero on every fifth.
template <int D>
struct Contacts {
  using Vec = VecT<D>;
  using Law = CimneBonded<D>;
  ParticleStore<D> p;
  std::vector<Pair> pairs;
  std::vector<double> history;
  int stride;

  // moment: the history has the moment spring, on every other bond up to
  // 0.05 N m a component (its strength R_n r mr / 4 in 3D: 0.1 N m at R_n =
  // 40 N), on the others up to 5e-5 N m, of the order of one step's increment.
  Contacts(int n, uint64_t seed, double bonded_fraction, bool moment = false)
      : stride(Law::kHist + (moment ? Law::kMomentSize : 0)) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const auto random = [&](double scale) {
      Vec a;
      for (int c = 0; c < D; ++c) a[c] = scale * u(rng);
      return a;
    };
    const double r0 = 1e-3;
    for (int i = 0; i < n; ++i) {
      Vec x = random(0.05 * r0);
      x[0] = 1.98 * r0 * i;
      const int id = p.add(x, r0 * (1.0 + 0.02 * u(rng)), 0);
      p.v[id] = random(1e-2);
      if constexpr (D == 2) {
        p.w[id] = 5.0 * u(rng);
        Dim<2>::advance(p.q[id], 0.02 * u(rng), 1.0);
      } else {
        p.w[id] = random(5.0);
        p.q[id] = Eigen::Quaterniond(1.0, 0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)).normalized();
      }
      p.m[id] = 2600 * (D == 2 ? M_PI * std::pow(p.r[id], 2) : 4.0 / 3.0 * M_PI * std::pow(p.r[id], 3));
    }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < std::min(n, i + 3); ++j) {
        std::vector<double> h(stride, 0.0);
        if (unit(rng) < bonded_fraction) {
          const Vec d = p.x[j] - p.x[i], mid = 0.5 * d;
          const Vec rc1 = Dim<D>::rotate_inverse(p.q[i], mid + random(1e-5));
          const Vec rc2 = Dim<D>::rotate_inverse(p.q[j], mid - d + random(1e-5));
          h[Law::kBeta] = 1.0;
          for (int c = 0; c < D; ++c) h[Law::kRc1 + c] = rc1[c], h[Law::kRc2 + c] = rc2[c];
          const double moment_scale = pairs.size() % 2 ? 0.05 : 5e-5;  // large, or of the order of a step's increment
          if (moment)
            for (int c = 0; c < Law::kMomentSize; ++c) h[Law::kMoment + c] = moment_scale * u(rng);
        } else if (pairs.size() % 5 != 0) {
          for (int c = 0; c < D; ++c) h[Law::kFt + c] = 100.0 * u(rng);
        }
        pairs.push_back({i, j});
        history.insert(history.end(), h.begin(), h.end());
      }
  }

  bool touching(int k) const {
    const Pair pr = pairs[k];
    return (p.x[pr.j] - p.x[pr.i]).norm() - p.r[pr.i] - p.r[pr.j] <= 0.0;
  }
  bool bonded(int k) const { return history[size_t(k) * stride] != 0.0; }
};

template <int D>
struct Outcome {
  std::vector<VecT<D>> f;
  std::vector<typename Dim<D>::Ang> t;
  LawTally tally;
  std::vector<ContactBreak> breaks;
  std::vector<double> history;
};

template <int D>
Outcome<D> compute(const CimneBonded<D>& law, Contacts<D> s, int begin, int end, bool instant) {
  Outcome<D> o;
  o.f.assign(s.p.size(), VecT<D>::Zero());
  o.t.assign(s.p.size(), Dim<D>::ang_zero());
  ContactBatch<D> b{&s.p, s.pairs.data(), s.history.data(), begin, end, 1e-6, {o.f.data(), o.t.data()}, &o.tally};
  b.instant = instant;
  b.breaks = &o.breaks;
  law.compute(b);
  o.history = s.history;
  return o;
}

template <int D>
void expect_same(const Outcome<D>& a, const Outcome<D>& b) {
  for (size_t i = 0; i < a.f.size(); ++i) {
    EXPECT_TRUE(same_bits(a.f[i], b.f[i])) << "force on particle " << i << ": " << a.f[i].transpose() << " vs "
                                           << b.f[i].transpose();
    EXPECT_TRUE(same_bits(a.t[i], b.t[i])) << "torque on particle " << i;
  }
  EXPECT_TRUE(same_bits(a.tally.damping_work, b.tally.damping_work));
  EXPECT_TRUE(same_bits(a.tally.elastic_energy, b.tally.elastic_energy));
  EXPECT_TRUE(same_bits(a.tally.force_sum, b.tally.force_sum));
  EXPECT_TRUE(same_bits(a.tally.friction_work, b.tally.friction_work));
  EXPECT_TRUE(same_bits(a.tally.broken_bond_energy, b.tally.broken_bond_energy));
  EXPECT_EQ(a.tally.bonds_intact, b.tally.bonds_intact);
  EXPECT_EQ(a.tally.active, b.tally.active);
  EXPECT_EQ(a.tally.broke_tension, b.tally.broke_tension);
  EXPECT_EQ(a.tally.broke_shear, b.tally.broke_shear);
  ASSERT_EQ(a.breaks.size(), b.breaks.size());
  for (size_t k = 0; k < a.breaks.size(); ++k) EXPECT_EQ(a.breaks[k].k, b.breaks[k].k);
  EXPECT_EQ(std::memcmp(a.history.data(), b.history.data(), a.history.size() * sizeof(double)), 0);
}

// Each lane of a kernel's outcome against the scalar loop on that contact alone.
template <int D>
void expect_lanes_are_the_scalar_loop(const CimneBonded<D>& scalar, const Contacts<D>& s, const int* ks,
                                      const LaneOutcome& lanes, const std::vector<double>& lane_history) {
  const int stride = s.stride;
  for (int l = 0; l < 4; ++l) {
    SCOPED_TRACE(testing::Message() << "lane " << l << ", contact " << ks[l]);
    const Outcome<D> one = compute<D>(scalar, s, ks[l], ks[l] + 1, true);
    const Pair pr = s.pairs[ks[l]];
    const auto vec = [l](const double (&a)[3][4]) {
      VecT<D> v;
      for (int c = 0; c < D; ++c) v[c] = a[c][l];
      return v;
    };
    EXPECT_TRUE(same_bits(vec(lanes.f), one.f[pr.i]));
    if constexpr (D == 2) {
      EXPECT_TRUE(same_bits(lanes.ti[0][l], one.t[pr.i]));
      EXPECT_TRUE(same_bits(lanes.tj[0][l], one.t[pr.j]));
    } else {
      EXPECT_TRUE(same_bits(vec(lanes.ti), one.t[pr.i]));
      EXPECT_TRUE(same_bits(vec(lanes.tj), one.t[pr.j]));
    }
    EXPECT_TRUE(same_bits(lanes.damping_work[l], one.tally.damping_work));
    EXPECT_TRUE(same_bits(lanes.elastic_energy[l], one.tally.elastic_energy));
    EXPECT_TRUE(same_bits(lanes.force_norm[l], one.tally.force_sum));
    if (!s.bonded(ks[l])) {
      EXPECT_TRUE(same_bits(lanes.friction_work[l], one.tally.friction_work));
    }
    EXPECT_EQ(std::memcmp(lane_history.data() + size_t(ks[l]) * stride, one.history.data() + size_t(ks[l]) * stride,
                          stride * sizeof(double)),
              0);
    EXPECT_NE(one.f[pr.i].norm(), 0.0);
  }
}

template <int D, bool Moment>
void each_bond_lane_is_the_scalar_loop() {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2";
  LanesSwitch keep;
  set_bonded_lanes_enabled(false);
  const CimneBonded<D> scalar(Moment ? with_moments(kParams) : kParams, 1.0);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const Contacts<D> s(8, seed, 1.0, Moment);
    const int ks[4] = {4, 5, 6, 7};
    LaneOutcome lanes;
    std::vector<double> history = s.history;
    const bool taken =
        bonded_lanes<D, Moment>(s.p, s.pairs.data(), history.data(), ks, scalar.lane_constants(1e-6), lanes);
    ASSERT_TRUE(taken);
    if (Moment) {
      for (int l = 0; l < 4; ++l) lanes.elastic_energy[l] += lanes.moment_energy[l];  // one tally, as the loop's
    }
    expect_lanes_are_the_scalar_loop<D>(scalar, s, ks, lanes, history);
  }
}

TEST(ContactLanes, EachBondLaneIsTheScalarLoopOnItsContact2D) { each_bond_lane_is_the_scalar_loop<2, false>(); }
TEST(ContactLanes, EachBondLaneIsTheScalarLoopOnItsContact3D) { each_bond_lane_is_the_scalar_loop<3, false>(); }
TEST(ContactLanes, EachMomentBondLaneIsTheScalarLoopOnItsContact2D) { each_bond_lane_is_the_scalar_loop<2, true>(); }
TEST(ContactLanes, EachMomentBondLaneIsTheScalarLoopOnItsContact3D) { each_bond_lane_is_the_scalar_loop<3, true>(); }

template <int D>
void each_touching_lane_is_the_scalar_loop() {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2";
  LanesSwitch keep;
  set_bonded_lanes_enabled(false);
  const CimneBonded<D> scalar(kParams, 1.0);
  int slid = 0, stuck = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const Contacts<D> s(30, seed, 0.0);
    std::vector<int> ks;
    for (int k = 0; k < static_cast<int>(s.pairs.size()) && ks.size() < 4; ++k)
      if (s.touching(k)) ks.push_back(k);
    ASSERT_EQ(ks.size(), 4u);
    LaneOutcome lanes;
    std::vector<double> history = s.history;
    ASSERT_TRUE(touching_lanes<D>(s.p, s.pairs.data(), history.data(), s.stride, ks.data(),
                                  scalar.lane_constants(1e-6), lanes));
    expect_lanes_are_the_scalar_loop<D>(scalar, s, ks.data(), lanes, history);
    for (int l = 0; l < 4; ++l) ++(lanes.friction_work[l] != 0.0 ? slid : stuck);
  }
  EXPECT_GT(slid, 10);
  EXPECT_GT(stuck, 10);
}

TEST(ContactLanes, EachTouchingLaneIsTheScalarLoopStickingOrSliding2D) { each_touching_lane_is_the_scalar_loop<2>(); }
TEST(ContactLanes, EachTouchingLaneIsTheScalarLoopStickingOrSliding3D) { each_touching_lane_is_the_scalar_loop<3>(); }

// A bond of the four failing (Moment: the moment spring's share too).
template <int D, bool Moment>
void bond_kernel_declines_exactly_when_a_bond_fails(const CimneBonded<D>& law) {
  int declined = 0, went_through = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const Contacts<D> s(8, seed, 1.0, Moment);
    const LawTally t = compute<D>(law, s, 0, 4, true).tally;
    const bool fails = t.broke_tension + t.broke_shear > 0;
    const int ks[4] = {0, 1, 2, 3};
    LaneOutcome lanes;
    std::vector<double> history = s.history;
    const bool taken =
        bonded_lanes<D, Moment>(s.p, s.pairs.data(), history.data(), ks, law.lane_constants(1e-6), lanes);
    EXPECT_EQ(taken, !fails) << "seed " << seed;
    if (fails) {
      EXPECT_EQ(history, s.history) << "a kernel that declines must write nothing";
    }
    ++(fails ? declined : went_through);
  }
  EXPECT_GT(declined, 0);
  EXPECT_GT(went_through, 0);
}

template <int D>
void kernels_decline_exactly_when_a_lane_would_branch() {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2";
  LanesSwitch keep;
  set_bonded_lanes_enabled(false);
  const CimneBonded<D> law(weak(), 1.0);
  bond_kernel_declines_exactly_when_a_bond_fails<D, false>(law);
  LawParams weak_moments = with_moments(kParams);  // the moment adds up to ~30 N to F_n, ~15 N to |F_T|
  weak_moments["rn"] = 60.0;
  weak_moments["rt"] = 60.0;
  bond_kernel_declines_exactly_when_a_bond_fails<D, true>(CimneBonded<D>(weak_moments, 1.0));
  // one of four unbonded contacts apart (contact 1: particles 0 and 2, 4 r apart)
  const Contacts<D> s(8, 1, 0.0);
  const int ks[4] = {0, 1, 2, 4};
  ASSERT_FALSE(s.touching(1));
  std::vector<double> history = s.history;
  LaneOutcome lanes;
  EXPECT_FALSE(touching_lanes<D>(s.p, s.pairs.data(), history.data(), s.stride, ks,
                                 law.lane_constants(1e-6), lanes));
  EXPECT_EQ(history, s.history) << "a kernel that declines must write nothing";
}

TEST(ContactLanes, TheKernelsDeclineExactlyWhenALaneWouldTakeAnotherBranch2D) {
  kernels_decline_exactly_when_a_lane_would_branch<2>();
}
TEST(ContactLanes, TheKernelsDeclineExactlyWhenALaneWouldTakeAnotherBranch3D) {
  kernels_decline_exactly_when_a_lane_would_branch<3>();
}

template <int D>
void batches_give_the_scalar_loops_bits(bool moment) {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2: both runs would be the scalar loop";
  LanesSwitch keep;
  const auto make = [](const LawParams& params, bool lanes) {
    set_bonded_lanes_enabled(lanes);
    return std::make_unique<CimneBonded<D>>(params, 1.0);
  };
  const LawParams strong = moment ? with_moments(kParams) : kParams, fragile = moment ? with_moments(weak()) : weak();
  LawParams mohr_coulomb = fragile;  // compression adds to the shear strength (the std::max(0, -F_n) term)
  mohr_coulomb["mub"] = 0.5;
  mohr_coulomb["rt"] = 20.0;
  const auto scalar = make(strong, false), lanes = make(strong, true);
  const auto weak_scalar = make(fragile, false), weak_lanes = make(fragile, true);
  const auto mc_scalar = make(mohr_coulomb, false), mc_lanes = make(mohr_coulomb, true);
  int broke = 0, sheared = 0;
  for (double bonded : {0.0, 0.5, 0.9, 1.0})
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(testing::Message() << "bonded fraction " << bonded << ", seed " << seed);
      const Contacts<D> s(60, seed, bonded, moment);  // 117 contacts
      const int n = static_cast<int>(s.pairs.size());
      for (bool instant : {true, false}) {
        expect_same<D>(compute<D>(*scalar, s, 0, n, instant), compute<D>(*lanes, s, 0, n, instant));
        expect_same<D>(compute<D>(*scalar, s, 3, n - 2, instant), compute<D>(*lanes, s, 3, n - 2, instant));
        const Outcome<D> weak_one = compute<D>(*weak_scalar, s, 0, n, instant);
        broke += weak_one.tally.broke_tension;
        expect_same<D>(weak_one, compute<D>(*weak_lanes, s, 0, n, instant));
        const Outcome<D> mc_one = compute<D>(*mc_scalar, s, 0, n, instant);
        sheared += mc_one.tally.broke_shear;
        expect_same<D>(mc_one, compute<D>(*mc_lanes, s, 0, n, instant));
      }
    }
  EXPECT_GT(broke, 0);
  EXPECT_GT(sheared, 0);
}

TEST(ContactLanes, BatchesGiveTheScalarLoopsBits2D) { batches_give_the_scalar_loops_bits<2>(false); }
TEST(ContactLanes, BatchesGiveTheScalarLoopsBits3D) { batches_give_the_scalar_loops_bits<3>(false); }
TEST(ContactLanes, BatchesWithMomentBondsGiveTheScalarLoopsBits2D) { batches_give_the_scalar_loops_bits<2>(true); }
TEST(ContactLanes, BatchesWithMomentBondsGiveTheScalarLoopsBits3D) { batches_give_the_scalar_loops_bits<3>(true); }

// A crushed bonded block, the whole state after the run.
template <int D>
std::unique_ptr<Simulation<D>> crush(bool lanes, int threads, const LawParams& extra) {
  set_bonded_lanes_enabled(lanes);
  auto sim = std::make_unique<Simulation<D>>();
  sim->set_threads(threads);
  test::bonded_crush(*sim, D == 2 ? std::array<int, 3>{60, 1, 40} : std::array<int, 3>{16, 12, 14}, 7, false, extra);
  sim->step(D == 2 ? 800 : 1200);
  return sim;
}

template <int D>
void expect_crush_keeps_its_bits(const LawParams& extra) {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2: both runs would be the scalar loop";
  LanesSwitch keep;
  const auto reference = crush<D>(false, 1, extra);
  ASSERT_GT(reference->stats().broken_tension + reference->stats().broken_shear, 0)
      << "no bond broke: the test sees too little";
  for (int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    EXPECT_EQ(first_difference(reference->digest(), crush<D>(true, threads, extra)->digest()), "");
  }
}

// A granular bed (no bond: the lane loop's chunks) pressed by a falling lid of
// particles under gravity, on 1 and 2 threads against the scalar loop.
template <int D>
std::unique_ptr<Simulation<D>> granular(bool lanes, int threads) {
  using Vec = VecT<D>;
  set_bonded_lanes_enabled(lanes);
  auto sim = std::make_unique<Simulation<D>>();
  sim->set_threads(threads);
  sim->add_material(test::cimne("sand", 2600, 1e7, 1e7, 3e6, 0.0, 0.0, 0.5, 0.1));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.04e-3, 0.04e-3), size(0.96e-3, 1.0e-3);
  const int na = D == 2 ? 60 : 16, nb = D == 2 ? 1 : 12, nc = D == 2 ? 40 : 14;
  std::vector<int> top;
  for (int c = 0; c < nc; ++c)
    for (int b = 0; b < nb; ++b)
      for (int a = 0; a < na; ++a) {
        Vec x = Vec::Zero();
        x[0] = 2e-3 * a + jitter(rng);
        x[D - 1] = 2e-3 * c + jitter(rng);
        if constexpr (D == 3) x[1] = 2e-3 * b + jitter(rng);
        const int i = sim->add_particle(x, size(rng), 0);
        if (c == nc - 1) top.push_back(i);
      }
  Vec up = Vec::Zero(), floor = Vec::Zero(), g = Vec::Zero();
  up[D - 1] = 1.0;
  floor[D - 1] = -1e-3;
  g[D - 1] = -9.81;
  sim->add_wall(floor, up, Vec::Zero(), "floor");
  sim->add_group("top", top, -0.5 * up);
  sim->set_gravity(g);
  sim->set_skin(0.02e-3);
  sim->step(800);
  return sim;
}

template <int D>
void expect_granular_keeps_its_bits() {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2: both runs would be the scalar loop";
  LanesSwitch keep;
  const auto reference = granular<D>(false, 1);
  ASSERT_EQ(reference->stats().bonds_intact, 0);
  ASSERT_GT(reference->stats().rebuilds, 5);
  for (int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    EXPECT_EQ(first_difference(reference->digest(), granular<D>(true, threads)->digest()), "");
  }
}

TEST(ContactLanes, AGranularBedKeepsItsBitsOnAnyThreadCount2D) { expect_granular_keeps_its_bits<2>(); }
TEST(ContactLanes, AGranularBedKeepsItsBitsOnAnyThreadCount3D) { expect_granular_keeps_its_bits<3>(); }

TEST(ContactLanes, ACrushedBlockKeepsItsBitsOnAnyThreadCount2D) { expect_crush_keeps_its_bits<2>({}); }
TEST(ContactLanes, ACrushedBlockKeepsItsBitsOnAnyThreadCount3D) { expect_crush_keeps_its_bits<3>({}); }
TEST(ContactLanes, ACrushedBlockWithMomentBondsKeepsItsBits2D) { expect_crush_keeps_its_bits<2>({{"kr", 1.0}, {"mr", 10.0}}); }
TEST(ContactLanes, ACrushedBlockWithMomentBondsKeepsItsBits3D) { expect_crush_keeps_its_bits<3>({{"kr", 1.0}, {"mr", 10.0}}); }

}  // namespace
}  // namespace demlab
