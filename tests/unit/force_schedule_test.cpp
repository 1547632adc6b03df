// The force schedule (engine/schedule) on its own: a specimen of two
// particle blocks with its contact lists and wall contacts, one contact pass
// on 1, 2 and 3 threads. One thread is the plain scatter in contact order;
// more threads take a particle's contributions from later blocks through
// slots, gathered in contact order. After the late additions every force
// and torque must be the scatter's to the bit, and each particle's late
// additions must come slots first, then walls, each in contact order.
#include <gtest/gtest.h>

#include "engine/laws/registry.hpp"
#include "engine/schedule/blocks.hpp"
#include "engine/schedule/force_schedule.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

using test::same_bits;

struct Scene {
  Simulation<2> sim;
  std::vector<LawSlot<2>> laws;
  Scene() {
    sim.set_threads(1);
    test::bonded_crush(sim, {60, 1, 40});
    sim.add_wall(Eigen::Vector2d(-0.98e-3, 0), Eigen::Vector2d::UnitX(), Eigen::Vector2d::Zero(), "side");
    sim.step(30);  // bonds stretched, some contacts sliding
    for (int k = 0; k < sim.law_count(); ++k) {
      LawSlot<2> s;
      s.law = make_law<2>(sim.law(k).name(), sim.law(k).params(), sim.thickness());
      s.contacts = sim.contacts(k);
      s.wall_contacts = sim.wall_contacts(k);
      laws.push_back(std::move(s));
    }
  }
};

struct Forces {
  std::vector<Eigen::Vector2d> f;
  std::vector<double> t;
  LawTally tally;
  std::vector<Eigen::Vector2d> wall_force;
};

Forces pass(Scene& scene, ForceSchedule<2>& schedule, ThreadPool* pool) {
  ParticleStore<2> p = scene.sim.particles();
  std::vector<LawSlot<2>> laws;
  for (const LawSlot<2>& s : scene.laws) {  // fresh histories: each pass starts from the same state
    LawSlot<2> c;
    c.law = make_law<2>(s.law->name(), s.law->params(), scene.sim.thickness());
    c.contacts = s.contacts;
    c.wall_contacts = s.wall_contacts;
    laws.push_back(std::move(c));
  }
  Forces out;
  const double dt = 1e-8;
  schedule.contact_pass(laws, p, scene.sim.walls().data(), dt, pool, out.tally, true);
  out.wall_force.assign(scene.sim.walls().size(), Eigen::Vector2d::Zero());
  std::vector<double> work(scene.sim.walls().size(), 0.0);
  schedule.sum_wall_results(laws, scene.sim.walls(), dt, out.wall_force.data(), work.data(), out.tally, true);
  const LateAdds<2> late = schedule.late_adds();
  for (int i = 0; i < p.size(); ++i) late.add(i, p.f[i], p.t[i]);
  out.f = p.f;
  out.t = p.t;
  return out;
}

TEST(ForceSchedule, SameForcesAndGatherOrderForOneTwoThreeThreads) {
  Scene scene;
  ASSERT_GT(blocks_of(scene.sim.particles().size()), 1) << "the specimen must span two particle blocks";
  int wall_contacts = 0;
  for (const LawSlot<2>& s : scene.laws) wall_contacts += s.wall_contacts.size();
  ASSERT_GT(wall_contacts, 0);

  ForceSchedule<2> serial;
  const Forces ref = pass(scene, serial, nullptr);
  EXPECT_EQ(serial.slots(), 0) << "one thread scatters straight into the particles";
  for (int threads : {2, 3}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    ThreadPool pool(threads);
    ForceSchedule<2> schedule;
    const Forces got = pass(scene, schedule, &pool);
    EXPECT_GT(schedule.slots(), 0) << "particles on a block edge take forces through slots";
    EXPECT_TRUE(same_bits(ref.f, got.f));
    EXPECT_TRUE(same_bits(ref.t, got.t));
    EXPECT_TRUE(same_bits(ref.wall_force, got.wall_force));
    EXPECT_EQ(ref.tally.active, got.tally.active);
    EXPECT_TRUE(same_bits(ref.tally.elastic_energy, got.tally.elastic_energy));
    // Gather order: slots (entries >= 0) in increasing slot order, then the
    // wall contacts (~k) in increasing contact order.
    for (int i = 0; i < scene.sim.particles().size(); ++i) {
      const std::vector<int> e = schedule.late_entries(i);
      for (size_t k = 1; k < e.size(); ++k) {
        const bool both_slots = e[k - 1] >= 0 && e[k] >= 0, both_walls = e[k - 1] < 0 && e[k] < 0;
        if (both_slots) EXPECT_LT(e[k - 1] >> 1, e[k] >> 1) << "particle " << i;
        else if (both_walls) EXPECT_LT(~e[k - 1], ~e[k]) << "particle " << i;
        else EXPECT_TRUE(e[k - 1] >= 0 && e[k] < 0) << "particle " << i << ": a slot after a wall contact";
      }
    }
  }
}

TEST(ForceSchedule, RebuildsItsIndexWhenTheListsChange) {
  Scene scene;
  ThreadPool pool(2);
  ForceSchedule<2> schedule;
  const Forces a = pass(scene, schedule, &pool);
  // One contact fewer: the index must follow (a stale one would gather the
  // wrong slots).
  scene.laws[0].contacts.pairs.pop_back();
  scene.laws[0].contacts.history.resize(scene.laws[0].contacts.history.size() - scene.laws[0].contacts.stride);
  schedule.invalidate();
  const Forces b = pass(scene, schedule, &pool);
  ForceSchedule<2> serial;
  const Forces ref = pass(scene, serial, nullptr);
  EXPECT_TRUE(same_bits(ref.f, b.f));
  EXPECT_FALSE(same_bits(a.f, b.f));
}

}  // namespace
}  // namespace demlab
