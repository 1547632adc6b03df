// The CIMNE law's 3D contacts four at a time (materials/laws/cimne_bonded_lanes.hpp)
// against the scalar loop, which is the reference: the same operations lane
// by lane must give the same bits. First each kernel alone on four random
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

using Vec = Eigen::Vector3d;
using Law = CimneBonded<3>;
constexpr int kStride = Law::kHist;

// Restores the process-wide switch after a test that turns it.
struct LanesSwitch {
  bool was = bonded_lanes_enabled();
  ~LanesSwitch() { set_bonded_lanes_enabled(was); }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec& a, const Vec& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

// Strong enough that no bond of the specimens below fails.
const LawParams kParams{{"knc", 1e7}, {"knt", 5e6}, {"kt", 3e6}, {"rn", 1e3}, {"rt", 1e3}, {"mu", 0.5}, {"xi", 0.1}};

LawParams weak() {  // bonds stretched by more than 8 µm fail in tension
  LawParams w = kParams;
  w["rn"] = 40.0;
  return w;
}

// Particles along x, moving and spinning, each in contact with the next two:
// a neighbour at about 2 r (touching or just apart), the one after far apart.
// A bonded contact's points start near the midpoint, each up to 1e-5 m
// (1 % of r) off it, so the bond is stretched or pressed and sheared by up to
// K × 1e-5 m; an unbonded one carries a friction spring of up to 100 N a
// component (its Coulomb limit is at most about 100 N: both stick and slip),
// zero on every fifth.
struct Contacts {
  ParticleStore<3> p;
  std::vector<Pair> pairs;
  std::vector<double> history;

  Contacts(int n, uint64_t seed, double bonded_fraction) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double r0 = 1e-3;
    for (int i = 0; i < n; ++i) {
      const int id = p.add(Vec(1.98 * r0 * i, 0.05 * r0 * u(rng), 0.05 * r0 * u(rng)), r0 * (1.0 + 0.02 * u(rng)), 0);
      p.v[id] = Vec(u(rng), u(rng), u(rng)) * 1e-2;
      p.w[id] = Vec(u(rng), u(rng), u(rng)) * 5.0;
      p.q[id] = Eigen::Quaterniond(1.0, 0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)).normalized();
      p.m[id] = 2600 * 4.0 / 3.0 * M_PI * std::pow(p.r[id], 3);
    }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < std::min(n, i + 3); ++j) {
        double h[kStride] = {};
        if (unit(rng) < bonded_fraction) {
          const Vec d = p.x[j] - p.x[i], mid = 0.5 * d;
          const Vec rc1 = p.q[i].conjugate() * (mid + Vec(u(rng), u(rng), u(rng)) * 1e-5);
          const Vec rc2 = p.q[j].conjugate() * (mid - d + Vec(u(rng), u(rng), u(rng)) * 1e-5);
          h[Law::kBeta] = 1.0;
          for (int c = 0; c < 3; ++c) h[Law::kRc1 + c] = rc1[c], h[Law::kRc2 + c] = rc2[c];
        } else if (pairs.size() % 5 != 0) {
          for (int c = 0; c < 3; ++c) h[Law::kFt + c] = 100.0 * u(rng);
        }
        pairs.push_back({i, j});
        history.insert(history.end(), h, h + kStride);
      }
  }

  bool touching(int k) const {
    const Pair pr = pairs[k];
    return (p.x[pr.j] - p.x[pr.i]).norm() - p.r[pr.i] - p.r[pr.j] <= 0.0;
  }
  bool bonded(int k) const { return history[size_t(k) * kStride] != 0.0; }
};

struct Outcome {
  std::vector<Vec> f, t;
  LawTally tally;
  std::vector<ContactBreak> breaks;
  std::vector<double> history;
};

Outcome compute(const Law& law, Contacts s, int begin, int end, bool instant) {
  Outcome o;
  o.f.assign(s.p.size(), Vec::Zero());
  o.t.assign(s.p.size(), Vec::Zero());
  ContactBatch<3> b{&s.p, s.pairs.data(), s.history.data(), begin, end, 1e-6, {o.f.data(), o.t.data()}, &o.tally};
  b.instant = instant;
  b.breaks = &o.breaks;
  law.compute(b);
  o.history = s.history;
  return o;
}

void expect_same(const Outcome& a, const Outcome& b) {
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
void expect_lanes_are_the_scalar_loop(const Law& scalar, const Contacts& s, const int* ks, const LaneOutcome& lanes,
                                      const std::vector<double>& lane_history) {
  for (int l = 0; l < 4; ++l) {
    SCOPED_TRACE(testing::Message() << "lane " << l << ", contact " << ks[l]);
    const Outcome one = compute(scalar, s, ks[l], ks[l] + 1, true);
    const Pair pr = s.pairs[ks[l]];
    const auto col = [l](const double (&a)[3][4]) { return Vec(a[0][l], a[1][l], a[2][l]); };
    EXPECT_TRUE(same_bits(col(lanes.f), one.f[pr.i]));
    EXPECT_TRUE(same_bits(col(lanes.ti), one.t[pr.i]));
    EXPECT_TRUE(same_bits(col(lanes.tj), one.t[pr.j]));
    EXPECT_TRUE(same_bits(lanes.damping_work[l], one.tally.damping_work));
    EXPECT_TRUE(same_bits(lanes.elastic_energy[l], one.tally.elastic_energy));
    EXPECT_TRUE(same_bits(lanes.force_norm[l], one.tally.force_sum));
    if (!s.bonded(ks[l])) {
      EXPECT_TRUE(same_bits(lanes.friction_work[l], one.tally.friction_work));
    }
    EXPECT_EQ(std::memcmp(lane_history.data() + size_t(ks[l]) * kStride, one.history.data() + size_t(ks[l]) * kStride,
                          kStride * sizeof(double)),
              0);
    EXPECT_NE(one.f[pr.i].norm(), 0.0);
  }
}

TEST(ContactLanes, EachBondLaneIsTheScalarLoopOnItsContact) {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2";
  LanesSwitch keep;
  set_bonded_lanes_enabled(false);
  const Law scalar(kParams, 1.0);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const Contacts s(8, seed, 1.0);
    const int ks[4] = {4, 5, 6, 7};
    LaneOutcome lanes;
    ASSERT_TRUE(bonded_lanes_3d(s.p, s.pairs.data(), s.history.data(), ks, scalar.lane_constants(1e-6), lanes));
    expect_lanes_are_the_scalar_loop(scalar, s, ks, lanes, s.history);
  }
}

TEST(ContactLanes, EachTouchingLaneIsTheScalarLoopOnItsContactStickingOrSliding) {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2";
  LanesSwitch keep;
  set_bonded_lanes_enabled(false);
  const Law scalar(kParams, 1.0);
  int slid = 0, stuck = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    Contacts s(30, seed, 0.0);
    std::vector<int> ks;
    for (int k = 0; k < static_cast<int>(s.pairs.size()) && ks.size() < 4; ++k)
      if (s.touching(k)) ks.push_back(k);
    ASSERT_EQ(ks.size(), 4u);
    LaneOutcome lanes;
    std::vector<double> history = s.history;
    ASSERT_TRUE(touching_lanes_3d(s.p, s.pairs.data(), history.data(), kStride, ks.data(), scalar.lane_constants(1e-6),
                                  lanes));
    expect_lanes_are_the_scalar_loop(scalar, s, ks.data(), lanes, history);
    for (int l = 0; l < 4; ++l) ++(lanes.friction_work[l] != 0.0 ? slid : stuck);
  }
  EXPECT_GT(slid, 10);
  EXPECT_GT(stuck, 10);
}

TEST(ContactLanes, TheKernelsDeclineExactlyWhenALaneWouldTakeAnotherBranch) {
  if (!bonded_lanes_supported()) GTEST_SKIP() << "this CPU has no AVX2";
  LanesSwitch keep;
  set_bonded_lanes_enabled(false);
  const Law law(weak(), 1.0);
  int declined = 0, taken = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {  // a bond of the four failing
    const Contacts s(8, seed, 1.0);
    const bool fails = [&] {
      const LawTally t = compute(law, s, 0, 4, true).tally;
      return t.broke_tension + t.broke_shear > 0;
    }();
    const int ks[4] = {0, 1, 2, 3};
    LaneOutcome lanes;
    EXPECT_EQ(bonded_lanes_3d(s.p, s.pairs.data(), s.history.data(), ks, law.lane_constants(1e-6), lanes), !fails)
        << "seed " << seed;
    ++(fails ? declined : taken);
  }
  EXPECT_GT(declined, 0);
  EXPECT_GT(taken, 0);
  // one of four unbonded contacts apart (contact 1: particles 0 and 2, 4 r apart)
  Contacts s(8, 1, 0.0);
  const int ks[4] = {0, 1, 2, 4};
  ASSERT_FALSE(s.touching(1));
  std::vector<double> history = s.history;
  LaneOutcome lanes;
  EXPECT_FALSE(touching_lanes_3d(s.p, s.pairs.data(), history.data(), kStride, ks, law.lane_constants(1e-6), lanes));
  EXPECT_EQ(history, s.history) << "a kernel that declines must write nothing";
}

TEST(ContactLanes, BatchesGiveTheScalarLoopsBits) {
  LanesSwitch keep;
  const auto make = [](const LawParams& params, bool lanes) {
    set_bonded_lanes_enabled(lanes);
    return std::make_unique<Law>(params, 1.0);
  };
  const auto scalar = make(kParams, false), lanes = make(kParams, true);
  const auto weak_scalar = make(weak(), false), weak_lanes = make(weak(), true);
  int broke = 0;
  for (double bonded : {0.0, 0.5, 0.9, 1.0})
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(testing::Message() << "bonded fraction " << bonded << ", seed " << seed);
      const Contacts s(60, seed, bonded);  // 117 contacts
      const int n = static_cast<int>(s.pairs.size());
      for (bool instant : {true, false}) {
        expect_same(compute(*scalar, s, 0, n, instant), compute(*lanes, s, 0, n, instant));
        expect_same(compute(*scalar, s, 3, n - 2, instant), compute(*lanes, s, 3, n - 2, instant));
        const Outcome weak_one = compute(*weak_scalar, s, 0, n, instant);
        broke += weak_one.tally.broke_tension;
        expect_same(weak_one, compute(*weak_lanes, s, 0, n, instant));
      }
    }
  EXPECT_GT(broke, 0);
}

// A crushed bonded block, the whole state after the run.
std::unique_ptr<Simulation<3>> crush(bool lanes, int threads, const LawParams& extra) {
  set_bonded_lanes_enabled(lanes);
  auto sim = std::make_unique<Simulation<3>>();
  sim->set_threads(threads);
  test::bonded_crush(*sim, {16, 12, 14}, 7, false, extra);
  sim->step(1200);
  return sim;
}

void expect_crush_keeps_its_bits(const LawParams& extra) {
  LanesSwitch keep;
  const auto reference = crush(false, 1, extra);
  ASSERT_GT(reference->stats().broken_tension + reference->stats().broken_shear, 0)
      << "no bond broke: the test sees too little";
  for (int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    EXPECT_EQ(first_difference(reference->digest(), crush(true, threads, extra)->digest()), "");
  }
}

TEST(ContactLanes, ACrushedBlockKeepsItsBitsOnAnyThreadCount) { expect_crush_keeps_its_bits({}); }

TEST(ContactLanes, ACrushedBlockWithMomentBondsKeepsItsBits) {  // its unbonded contacts go through the lanes
  expect_crush_keeps_its_bits({{"kr", 1.0}, {"mr", 10.0}});
}

}  // namespace
}  // namespace demlab
