// Particle files (engine/io/particle_file): the rows a hand-written file
// holds come back as written, and every malformed line is refused with the
// file name and the line number it stands on.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/io/particle_file.hpp"

namespace demlab {
namespace {

using ::testing::HasSubstr;

template <int D>
std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    parse_particle_file<D>(in, "pack.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ParticleFile, RowsCommentsAndBlankLines2D) {
  std::istringstream in(
      "# a packing of three discs\n"
      "\n"
      "0 0 0.5\n"
      "  1.5\t-2 0.25   # the second\n"
      "-1e-3 3e2 1\n");
  const ParticleRows<2> p = parse_particle_file<2>(in, "pack.txt");
  ASSERT_EQ(p.r.size(), 3u);
  ASSERT_EQ(p.x.size(), 3u);
  EXPECT_EQ(p.x[0], Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(p.x[1], Eigen::Vector2d(1.5, -2.0));
  EXPECT_EQ(p.x[2], Eigen::Vector2d(-0.001, 300.0));
  EXPECT_EQ(p.r[0], 0.5);
  EXPECT_EQ(p.r[1], 0.25);
  EXPECT_EQ(p.r[2], 1.0);
}

TEST(ParticleFile, Rows3DAndNoFinalNewline) {
  std::istringstream in("1 2 3 0.125\n-4 5 -6 2");
  const ParticleRows<3> p = parse_particle_file<3>(in, "pack.txt");
  ASSERT_EQ(p.r.size(), 2u);
  EXPECT_EQ(p.x[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(p.x[1], Eigen::Vector3d(-4, 5, -6));
  EXPECT_EQ(p.r[0], 0.125);
  EXPECT_EQ(p.r[1], 2.0);
}

TEST(ParticleFile, MalformedLinesNameFileAndLine) {
  EXPECT_EQ(error_of<2>("0 0 1\n0 0\n"), "pack.txt:2: expected 3 numbers (x y r), got 2");
  EXPECT_EQ(error_of<2>("0 0 1 1\n"), "pack.txt:1: expected 3 numbers (x y r), got 4");
  EXPECT_EQ(error_of<3>("# x y z r\n0 0 1\n"), "pack.txt:2: expected 4 numbers (x y z r), got 3");
  EXPECT_EQ(error_of<2>("0 zero 1\n"), "pack.txt:1: 'zero' is not a number");
  EXPECT_EQ(error_of<2>("\n\n0 0 1.0x\n"), "pack.txt:3: '1.0x' is not a number");
  EXPECT_EQ(error_of<2>("0 0 1e999\n"), "pack.txt:1: '1e999' is not a number");  // out of double range
  EXPECT_EQ(error_of<2>("0,0,1\n"), "pack.txt:1: '0,0,1' is not a number");
  const std::string bad_value = ": expected finite coordinates and a radius > 0";
  EXPECT_EQ(error_of<2>("0 0 0\n"), "pack.txt:1" + bad_value);
  EXPECT_EQ(error_of<2>("0 0 1\n0 0 -0.5\n"), "pack.txt:2" + bad_value);
  EXPECT_EQ(error_of<2>("nan 0 1\n"), "pack.txt:1" + bad_value);
  EXPECT_EQ(error_of<3>("0 0 inf 1\n"), "pack.txt:1" + bad_value);
  EXPECT_EQ(error_of<2>("0 0 inf\n"), "pack.txt:1" + bad_value);
}

TEST(ParticleFile, NoParticles) {
  EXPECT_EQ(error_of<2>(""), "particle file 'pack.txt': no particles in it");
  EXPECT_EQ(error_of<3>("# only a comment\n\n   \n"), "particle file 'pack.txt': no particles in it");
}

TEST(ParticleFile, MissingFileAndFileOnDisk) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("demlab_particle_file_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string missing = (dir / "none.txt").string();
  try {
    read_particle_file<2>(missing);
    ADD_FAILURE() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "particle file '" + missing + "': cannot open it (missing or unreadable)");
  }
  const std::string path = (dir / "pack.txt").string();
  std::ofstream(path) << "0 0 0.5\n1 0 0.5\n0 0 x\n";
  try {
    read_particle_file<2>(path);
    ADD_FAILURE() << "a malformed file was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3: 'x' is not a number");
  }
  std::ofstream(path) << "0 0 0.5\n1 0 0.5\n";
  EXPECT_EQ(read_particle_file<2>(path).r.size(), 2u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
