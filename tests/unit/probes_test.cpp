// Probes (engine/probes/probe_set.hpp): a probe over particles follows them
// by identity, so after the particles are re-sorted and some removed it
// still reads the mean of the same particles, checked against a brute-force
// mean that finds each particle by scanning the ids (not through the
// engine's index map) and adds them up in the order given. The scene is the
// bonded block crushed between two clamped layers (tests/support), re-sorted
// every second Verlet rebuild. Ids are refused once their probe is removed
// (also when the slot is reused), when they come from another simulation,
// and when they are not ids at all; a restored checkpoint answers the ids
// the saved simulation gave.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/checkpoint.hpp"
#include "engine/sim/measure.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

template <int D>
int brute_index(const Simulation<D>& sim, int64_t id) {
  const auto& p = sim.particles();
  for (int i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  return -1;
}

// Mean of component `axis` over the particles still there, in the order of `ids`.
template <int D>
double brute_mean(const Simulation<D>& sim, const std::vector<int64_t>& ids, int axis) {
  double sum = 0.0;
  int n = 0;
  for (int64_t id : ids) {
    const int i = brute_index(sim, id);
    if (i < 0) continue;
    sum += sim.particles().x[i][axis];
    ++n;
  }
  return sum / n;
}

// Mean distance from the line along `axis` through the centroid of the same particles.
template <int D>
double brute_radial(const Simulation<D>& sim, const std::vector<int64_t>& ids, int axis) {
  std::vector<typename Dim<D>::Vec> x;
  for (int64_t id : ids)
    if (const int i = brute_index(sim, id); i >= 0) x.push_back(sim.particles().x[i]);
  typename Dim<D>::Vec c = Dim<D>::Vec::Zero();
  for (const auto& xi : x) c += xi;
  c /= static_cast<double>(x.size());
  double sum = 0.0;
  for (const auto& xi : x) {
    typename Dim<D>::Vec d = xi - c;
    d[axis] = 0.0;
    sum += d.norm();
  }
  return sum / x.size();
}

// Every third particle, in a scrambled order (the mean must follow the order given).
template <int D>
std::vector<int> some_particles(const Simulation<D>& sim) {
  std::vector<int> out;
  for (int i = sim.particles().size() - 1; i >= 0; i -= 3) out.push_back(i);
  return out;
}

template <int D>
std::vector<int64_t> ids_of(const Simulation<D>& sim, const std::vector<int>& indices) {
  std::vector<int64_t> out;
  for (int i : indices) out.push_back(sim.particles().id[i]);
  return out;
}

template <int D>
void follows_sort_and_removal() {
  Simulation<D> sim;
  test::bonded_crush(sim, {12, D == 2 ? 1 : 6, 14});
  sim.set_sort_interval(2);
  const std::vector<int> set = some_particles(sim);
  const std::vector<int64_t> ids = ids_of(sim, set);
  const int axis = D - 1;
  ProbeSpec mean{ProbeKind::kPosition, ProbeSource::kParticles, -1, 0, set, ""};
  const ProbeId mx = sim.add_probe(mean);
  mean.axis = axis;
  const ProbeId mz = sim.add_probe(mean);
  const ProbeId ring = sim.add_probe({ProbeKind::kRadial, ProbeSource::kParticles, -1, axis, set, ""});
  const ProbeId top_force = sim.add_probe({ProbeKind::kForce, ProbeSource::kGroup, 1, axis, {}, ""});
  const ProbeId bonds = sim.add_probe({ProbeKind::kStat, ProbeSource::kNone, -1, 0, {}, "bonds_intact"});
  const ProbeId kinetic = sim.add_probe({ProbeKind::kEnergy, ProbeSource::kNone, -1, 0, {}, "kinetic"});
  const ProbeId overlap = sim.add_probe({ProbeKind::kOverlap, ProbeSource::kNone, -1, 0, {}, ""});
  EXPECT_EQ(sim.read_probe(mz), brute_mean(sim, ids, axis));

  sim.step(150);
  sim.sort_particles();  // at least once, whatever the rebuilds did
  bool moved = false;
  for (size_t k = 0; k < set.size(); ++k) moved = moved || sim.particles().id[set[k]] != ids[k];
  ASSERT_TRUE(moved) << "no particle of the set was re-sorted: the test tests nothing";
  EXPECT_EQ(sim.read_probe(mx), brute_mean(sim, ids, 0));
  EXPECT_EQ(sim.read_probe(mz), brute_mean(sim, ids, axis));
  EXPECT_NEAR(sim.read_probe(ring), brute_radial(sim, ids, axis), 1e-15);
  EXPECT_GT(std::abs(sim.read_probe(top_force)), 0.0) << "the top layer is pushed into the block";
  EXPECT_EQ(sim.read_probe(top_force), sim.groups()[1].force[axis]);
  EXPECT_EQ(sim.read_probe(bonds), static_cast<double>(sim.stats().bonds_intact));
  EXPECT_EQ(sim.read_probe(kinetic), sim.energy().kinetic());
  EXPECT_EQ(sim.read_probe(overlap), max_overlap(sim).depth);

  // remove a third of the set (by their indices now) and some others
  std::vector<int> gone;
  for (size_t k = 0; k < ids.size(); k += 3) gone.push_back(brute_index(sim, ids[k]));
  for (int i = 0; i < sim.particles().size(); i += 7) gone.push_back(i);
  const double before = sim.read_probe(mz);
  sim.remove_particles(gone);
  const double after = sim.read_probe(mz);
  EXPECT_EQ(after, brute_mean(sim, ids, axis));
  EXPECT_NE(after, before) << "the removed particles must have dropped out of the mean";
  EXPECT_EQ(sim.read_probe(mx), brute_mean(sim, ids, 0));
  EXPECT_NEAR(sim.read_probe(ring), brute_radial(sim, ids, axis), 1e-15);
  sim.step(50);  // sorted again with the removal behind it
  EXPECT_EQ(sim.read_probe(mz), brute_mean(sim, ids, axis));
}

TEST(Probes, FollowSortAndRemoval2D) { follows_sort_and_removal<2>(); }
TEST(Probes, FollowSortAndRemoval3D) { follows_sort_and_removal<3>(); }

template <int D>
void expect_refused(const Simulation<D>& sim, ProbeId id, const std::string& why) {
  try {
    sim.read_probe(id);
    ADD_FAILURE() << "read a probe with id " << id.key();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(Probes, StaleAndForeignIdsRefused) {
  Simulation<2> a, b;
  test::bonded_crush(a, {6, 1, 6});
  test::bonded_crush(b, {6, 1, 6});
  const ProbeSpec time{ProbeKind::kStat, ProbeSource::kNone, -1, 0, {}, "time"};
  const ProbeSpec steps{ProbeKind::kStat, ProbeSource::kNone, -1, 0, {}, "steps"};
  const ProbeId t = a.add_probe(time);
  const ProbeId bt = b.add_probe(time);
  EXPECT_EQ(ProbeId::from_key(t.key()), t);
  EXPECT_GT(t.key(), 0);
  EXPECT_EQ(t.index, bt.index) << "the same slot in two sets: only the owner tells them apart";
  a.step(3);
  EXPECT_EQ(a.read_probe(t), a.time());
  expect_refused(a, bt, "another simulation");
  expect_refused(b, t, "another simulation");

  a.remove_probe(t);
  expect_refused(a, t, "removed");
  const ProbeId s = a.add_probe(steps);  // reuses the slot
  EXPECT_EQ(s.index, t.index);
  expect_refused(a, t, "removed");
  EXPECT_EQ(a.read_probe(s), 3.0);
  EXPECT_THROW(a.remove_probe(t), InputError);
  expect_refused(a, ProbeId::from_key(0), "not a probe id");
  expect_refused(a, ProbeId::from_key(-5), "not a probe id");
  ProbeId far = s;
  far.index = 1000;
  expect_refused(a, far, "not a probe of this simulation");
}

TEST(Probes, BadSpecsRefused) {
  Simulation<3> sim;
  test::bonded_crush(sim, {3, 3, 3});
  auto refused = [&](const ProbeSpec& spec, const std::string& why) {
    try {
      sim.add_probe(spec);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused({ProbeKind::kPosition, ProbeSource::kParticles, -1, 3, {0}, ""}, "axis 4, expected 1 to 3");
  refused({ProbeKind::kPosition, ProbeSource::kParticles, -1, 0, {}, ""}, "no particles");
  refused({ProbeKind::kPosition, ProbeSource::kParticles, -1, 0, {0, 27}, ""}, "particle index 27 out of range");
  refused({ProbeKind::kForce, ProbeSource::kWall, 0, 0, {}, ""}, "wall index 0 out of range [0, 0)");
  refused({ProbeKind::kForce, ProbeSource::kGroup, 2, 0, {}, ""}, "group index 2 out of range [0, 2)");
  refused({ProbeKind::kForce, ProbeSource::kParticles, -1, 0, {0}, ""}, "give a wall or a group");
  refused({ProbeKind::kRadial, ProbeSource::kWall, 0, 0, {}, ""}, "give particles");
  refused({ProbeKind::kEnergy, ProbeSource::kNone, -1, 0, {}, "kinetik"}, "unknown quantity 'kinetik'");
}

TEST(Probes, AllParticlesRemovedIsAnError) {
  Simulation<2> sim;
  test::bonded_crush(sim, {4, 1, 4});
  const ProbeId id = sim.add_probe({ProbeKind::kPosition, ProbeSource::kParticles, -1, 0, {3, 5}, ""});
  sim.remove_particles({3, 5});
  EXPECT_THROW(sim.read_probe(id), SimulationError);
}

TEST(Probes, SurviveCheckpointRestore) {
  Simulation<2> a;
  test::bonded_crush(a, {8, 1, 8});
  a.set_sort_interval(2);
  const std::vector<int> set = some_particles(a);
  const std::vector<int64_t> ids = ids_of(a, set);
  const ProbeId m = a.add_probe({ProbeKind::kPosition, ProbeSource::kParticles, -1, 1, set, ""});
  const ProbeId gone = a.add_probe({ProbeKind::kStat, ProbeSource::kNone, -1, 0, {}, "time"});
  a.remove_probe(gone);
  a.step(40);
  ByteWriter w;
  a.save_state(w);
  Simulation<2> b;
  ByteReader r(w.buffer().data(), w.buffer().size(), "probes test");
  b.load_state(r);
  a.step(40);
  b.step(40);
  EXPECT_EQ(b.read_probe(m), a.read_probe(m)) << "the restored simulation answers the saved one's ids";
  EXPECT_EQ(b.read_probe(m), brute_mean(b, ids, 1));
  expect_refused(b, gone, "removed");
  // a set made after the restore gets a tag of its own
  Simulation<2> c;
  test::bonded_crush(c, {4, 1, 4});
  const ProbeId t = c.add_probe({ProbeKind::kStat, ProbeSource::kNone, -1, 0, {}, "time"});
  EXPECT_NE(t.owner, m.owner);
  expect_refused(b, t, "another simulation");
}

}  // namespace
}  // namespace demlab
