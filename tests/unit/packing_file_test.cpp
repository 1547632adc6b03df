// Packing files (engine/io/packing_file.hpp): a packing made with test
// material A, saved, and loaded into a simulation prepared with test
// material B steps on bit for bit like a simulation that was given B from
// the start and made the packing itself (the test material is not used
// while packing, so it must not matter). A file made from another key,
// another packing material, other radii, or damaged, is not loaded, says
// why, and leaves the simulation as it was.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "engine/io/archive.hpp"
#include "engine/io/packing_file.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;
using Vec2 = Dim<2>::Vec;

constexpr int kPackingSteps = 5000;  // the walls close 16 of the box's 32 mm

// A loose random 2D packing of frictionless soft discs (material 1) in a box
// of four walls closing in, the test material (0) added first and unused.
Simulation<2> prepared(double test_rn, double packing_density = 2650, double r_scale = 1.0) {
  Simulation<2> s(1.0);
  const double k = 1e9;
  s.add_material(test::cimne("rock", 2650, 100 * k, 100 * k, 30 * k, test_rn, 2 * test_rn, 0.5, 0.05));
  const int soft = s.add_material(test::cimne("rock#compaction", packing_density, k, k, 0.3 * k, 1.0, 2.0, 0.0, 0.05));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = 1e-3;
  for (int c = 0; c < 100; ++c)
    s.add_particle(Vec2((c % 10) * 3.0 * r + 0.3 * r * u(rng), (c / 10) * 3.0 * r + 0.3 * r * u(rng)),
                   r_scale * r * (0.7 + 0.3 * u(rng)), soft);
  const double L = 30 * r;
  s.add_wall(Vec2(-2 * r, 0), Vec2(1, 0), Vec2(2.0, 0), "x-");
  s.add_wall(Vec2(L, 0), Vec2(-1, 0), Vec2(-2.0, 0), "x+");
  s.add_wall(Vec2(0, -2 * r), Vec2(0, 1), Vec2(0, 2.0), "y-");
  s.add_wall(Vec2(0, L), Vec2(0, -1), Vec2(0, -2.0), "y+");
  return s;
}

// The test after packing: every particle switched to the test material, bonded, stepped on.
void test_stage(Simulation<2>& s) {
  for (int i = 0; i < s.particles().size(); ++i) s.set_particle_material(i, 0);
  s.create_bonds(2e-4);
  s.step(300);
}

class PackingFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demlab_packing_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    path_ = (dir_ / "p.dat").string();
    Simulation<2> a = prepared(50.0);
    a.step(kPackingSteps);
    write_packing_file(path_, "key 1", {{"porosity", "n0.25"}}, a);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string path_;
};

TEST_F(PackingFile, ALoadedPackingStepsAsOneMadeWithTheNewTestMaterial) {
  Simulation<2> fresh = prepared(80.0);  // another test material (R_n 80, not 50)
  fresh.step(kPackingSteps);
  ASSERT_GT(fresh.stats().contacts, 50) << "the walls have not packed the discs: t = " << fresh.time() << ", dt = " << fresh.time_step() << ", wall contacts " << fresh.stats().wall_contacts;
  test_stage(fresh);

  Simulation<2> loaded = prepared(80.0);
  const PackingLoad got = load_packing_file(path_, "key 1", loaded);
  ASSERT_TRUE(got.loaded) << got.why_not;
  EXPECT_EQ(got.report.at("porosity"), "n0.25");
  EXPECT_EQ(loaded.steps(), kPackingSteps);
  EXPECT_EQ(loaded.materials()[0].params.at("rn"), 80.0);
  test_stage(loaded);
  EXPECT_EQ(loaded.digest(), fresh.digest());
  EXPECT_GT(loaded.stats().broken_tension + loaded.stats().bonds_intact, 0);
}

TEST_F(PackingFile, AMismatchIsNotLoadedAndSaysWhy) {
  const auto refused = [&](Simulation<2> s, const std::string& key, const std::string& why) {
    const StateDigest before = s.digest();
    const PackingLoad got = load_packing_file(path_, key, s);
    EXPECT_FALSE(got.loaded) << why;
    EXPECT_NE(got.why_not.find(why), std::string::npos) << got.why_not;
    EXPECT_EQ(s.digest(), before) << why;
  };
  refused(prepared(50.0), "key 2", "its key differs");
  refused(prepared(50.0, 2600), "key 1", "material 'rock#compaction', which the packing was made with");
  refused(prepared(50.0, 2650, 1.01), "key 1", "other particle radii");
  EXPECT_EQ(load_packing_file((dir_ / "none.dat").string(), "key 1", *std::make_unique<Simulation<2>>(1.0)).why_not,
            "no packing file yet");
  // one byte flipped in the middle
  std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(0, std::ios::end);
  const auto size = static_cast<std::streamoff>(f.tellg());
  f.seekp(size / 2);
  char c = 0;
  f.seekg(size / 2);
  f.get(c);
  f.seekp(size / 2);
  f.put(static_cast<char>(c ^ 0x5a));
  f.close();
  refused(prepared(50.0), "key 1", "damaged");
}

}  // namespace
}  // namespace demlab
