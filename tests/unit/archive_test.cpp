// One member list per part (engine/core/archive.hpp): what ArchiveWriter
// writes, ArchiveReader reads back into an equal part, and StateDigest tells
// two states apart by the first member that differs — for each part and for
// a whole Simulation, whose digest after save → load equals the original's.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/io/archive.hpp"
#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

template <class Part>
StateDigest digest_of(Part& part) {
  StateDigest d;
  part.serialize(d);
  return d;
}

template <class Part>
Part round_trip(Part& part, size_t* bytes = nullptr) {
  ByteWriter w;
  ArchiveWriter out(w);
  part.serialize(out);
  ByteReader r(w.buffer().data(), w.size(), "test");
  ArchiveReader in(r);
  Part back;
  back.serialize(in);
  EXPECT_EQ(r.remaining(), 0u);
  if (bytes) *bytes = w.size();
  return back;
}

template <int D>
ParticleStore<D> some_particles() {
  ParticleStore<D> p;
  for (int i = 0; i < 5; ++i) {
    const int k = p.add(Dim<D>::Vec::Constant(0.1 * i), 0.01 * (i + 1), static_cast<uint16_t>(i % 2));
    p.v[k] = Dim<D>::Vec::Constant(-0.3 * i);
    p.m[k] = 1.5 + i;
    p.flags[k] = static_cast<uint8_t>(i % 3);
    p.density_factor[k] = 1.0 + 0.25 * i;
  }
  if constexpr (D == 3) p.q[2] = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  else p.q[2] = {std::cos(0.7), std::sin(0.7), 0.7};
  return p;
}

template <int D>
void particles_round_trip() {
  ParticleStore<D> p = some_particles<D>();
  size_t bytes = 0;
  ParticleStore<D> q = round_trip(p, &bytes);
  EXPECT_TRUE(test::same_bits(p.x, q.x));
  EXPECT_TRUE(test::same_bits(p.v, q.v));
  EXPECT_TRUE(test::same_bits(p.q, q.q));
  EXPECT_EQ(p.id, q.id);
  EXPECT_TRUE(test::same_bits(p.density_factor, q.density_factor));
  EXPECT_EQ(p.next_id, q.next_id);
  EXPECT_TRUE(digest_of(p) == digest_of(q));
  // the checkpoint format: counts, D doubles per vector, 3 (2D) or 4 (3D: w, x, y, z) per orientation
  const size_t n = 5, ang = D == 2 ? 1 : 3, rot = D == 2 ? 3 : 4;
  // (r, m, inv_m, inertia, inv_inertia, density_factor: 6 doubles each)
  EXPECT_EQ(bytes, 16 * 8 + n * 8 * (3 * D + 2 * ang + rot + 6) + n * (2 + 1 + 4 + 8) + 8);
}

TEST(Archive, ParticleStoreRoundTrip2D) { particles_round_trip<2>(); }
TEST(Archive, ParticleStoreRoundTrip3D) { particles_round_trip<3>(); }

TEST(Archive, QuaternionsAreStoredWxyz) {
  ParticleStore<3> p;
  p.add(Eigen::Vector3d::Zero(), 1.0, 0);
  p.q[0] = Eigen::Quaterniond(0.5, 0.1, 0.2, 0.3);  // w, x, y, z
  ByteWriter w;
  ArchiveWriter out(w);
  p.serialize(out);
  // after x, v, f (count + 3 doubles each), w, t (likewise), the orientations' count
  const size_t at = 5 * (8 + 24) + 8;
  double wxyz[4];
  std::memcpy(wxyz, w.buffer().data() + at, sizeof wxyz);
  EXPECT_EQ(wxyz[0], 0.5);
  EXPECT_EQ(wxyz[1], 0.1);
  EXPECT_EQ(wxyz[3], 0.3);
}

TEST(Archive, DigestNamesTheChangedMember) {
  ParticleStore<2> a = some_particles<2>(), b = a;
  EXPECT_EQ(first_difference(digest_of(a), digest_of(b)), "");
  b.v[4].y() = std::nextafter(b.v[4].y(), 1.0);  // one bit
  EXPECT_EQ(first_difference(digest_of(a), digest_of(b)), "particles.v");
  b = a;
  b.flags[0] ^= 1;
  EXPECT_EQ(first_difference(digest_of(a), digest_of(b)), "particles.flags");
  b = a;
  b.next_id += 1;
  EXPECT_EQ(first_difference(digest_of(a), digest_of(b)), "particles.next_id");
}

TEST(Archive, BoundariesRoundTripAndDigest) {
  ParticleStore<2> p = some_particles<2>();
  Boundaries<2> a;
  a.add_wall(Eigen::Vector2d(0, -1), Eigen::Vector2d(0, 2), Eigen::Vector2d(0.1, 0), "floor");
  a.add_wall(Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d::Zero(), "");
  a.set_wall_active(1, false);
  a.add_group(p, "platen", {1, 3}, Eigen::Vector2d(0, -0.5));
  Boundaries<2> b = round_trip(a);
  ASSERT_EQ(b.wall_count(), 2);
  EXPECT_EQ(b.walls()[0].name, "floor");
  EXPECT_EQ(b.walls()[1].name, "wall1");
  EXPECT_EQ(b.walls()[0].normal, Eigen::Vector2d(0, 1));
  EXPECT_EQ(b.active(), (std::vector<uint8_t>{1, 0}));
  ASSERT_EQ(b.groups().size(), 1u);
  EXPECT_EQ(b.groups()[0].members, (std::vector<int>{1, 3}));
  EXPECT_TRUE(digest_of(a) == digest_of(b));
  b.walls()[1].work = 1e-9;
  EXPECT_EQ(first_difference(digest_of(a), digest_of(b)), "walls.wall[1].work");
}

TEST(Archive, SmallPartsRoundTrip) {
  TimeStep t;
  t.set(3e-7, true);
  TimeStep u = round_trip(t);
  EXPECT_EQ(u.dt, 3e-7);
  EXPECT_TRUE(u.forced);
  EXPECT_FALSE(u.automatic);
  SortSchedule s;
  s.set_interval(4);
  s.rebuilt(), s.sorted(), s.rebuilt();
  SortSchedule v = round_trip(s);
  EXPECT_EQ(v.interval, 4);
  EXPECT_EQ(v.since, 1);
  Energy e;
  e.friction = 0.25, e.wall_work = -1.5;
  Energy f = round_trip(e);
  EXPECT_TRUE(test::same_bits(e, f));
}

TEST(Archive, ATruncatedPartIsRefusedNamingTheSource) {
  ParticleStore<3> p = some_particles<3>();
  ByteWriter w;
  ArchiveWriter out(w);
  p.serialize(out);
  for (size_t cut : {size_t(0), size_t(9), w.size() / 2, w.size() - 1}) {
    ByteReader r(w.buffer().data(), cut, "checkpoint 'cut.ckpt'");
    ArchiveReader in(r);
    ParticleStore<3> q;
    try {
      q.serialize(in);
      FAIL() << "cut at " << cut << " accepted";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("checkpoint 'cut.ckpt'"), std::string::npos) << e.what();
    }
  }
}

template <int D>
void simulation_digest() {
  Simulation<D> a;
  test::bonded_crush(a, D == 2 ? std::array<int, 3>{12, 1, 10} : std::array<int, 3>{5, 4, 5});
  a.set_sort_interval(2);
  a.step(60);
  ByteWriter w;
  a.save_state(w);
  Simulation<D> b;
  ByteReader r(w.buffer().data(), w.size(), "test");
  b.load_state(r);
  EXPECT_EQ(first_difference(a.digest(), b.digest()), "");
  // The digest hashes exactly what the checkpoint holds.
  ByteWriter w2;
  b.save_state(w2);
  EXPECT_TRUE(w.buffer() == w2.buffer());
  b.particles().r[7] *= 1.0 + 1e-15;
  EXPECT_EQ(first_difference(a.digest(), b.digest()), "particles.r");
  {
    ByteReader again(w.buffer().data(), w.size(), "test");
    b.load_state(again);
    b.set_gravity(Dim<D>::Vec::Constant(-1e-9));
    EXPECT_EQ(first_difference(a.digest(), b.digest()), "gravity");
    b.set_time_step(1e-12);
    EXPECT_EQ(first_difference(a.digest(), b.digest()), "gravity") << "the first difference is named";
  }
  a.step(1);
  ByteReader again(w.buffer().data(), w.size(), "test");
  b.load_state(again);
  EXPECT_NE(first_difference(a.digest(), b.digest()), "") << "one step later";
}

TEST(Archive, SimulationDigestAfterSaveLoad2D) { simulation_digest<2>(); }
TEST(Archive, SimulationDigestAfterSaveLoad3D) { simulation_digest<3>(); }

}  // namespace
}  // namespace demlab
