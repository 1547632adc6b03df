// The VTK files are for ParaView, which is not here to ask; so these tests
// check what ParaView relies on: well-formed XML, the declared point count
// matching the data, z = 0 in 2D, exact numbers, and a .pvd that lists every
// snapshot with its time and points at files that exist.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/io/vtk.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

class VtkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("demlab_vtk_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A small well-formedness check: every tag closed in order, attribute
// quotes balanced, one root element, nothing but whitespace outside it.
// Returns "" when well formed, else what is wrong.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> open;
  int roots = 0;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] != '<') {
      if (open.empty() && !std::isspace(static_cast<unsigned char>(s[i])))
        return "text outside the root at " + std::to_string(i);
      if (s[i] == '&' && s.compare(i, 5, "&amp;") && s.compare(i, 4, "&lt;") &&
          s.compare(i, 4, "&gt;") && s.compare(i, 6, "&quot;") && s.compare(i, 6, "&apos;"))
        return "bare & at " + std::to_string(i);
      ++i;
      continue;
    }
    if (s.compare(i, 2, "<?") == 0) {
      const auto e = s.find("?>", i);
      if (e == std::string::npos) return "unterminated <?";
      i = e + 2;
      continue;
    }
    const auto e = s.find('>', i);
    if (e == std::string::npos) return "unterminated tag at " + std::to_string(i);
    std::string tag = s.substr(i + 1, e - i - 1);
    i = e + 1;
    if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes in <" + tag + ">";
    if (tag.find('<') != std::string::npos) return "'<' inside <" + tag + ">";
    if (!tag.empty() && tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return "mismatched </" + tag.substr(1) + ">";
      open.pop_back();
      continue;
    }
    const bool self_closing = !tag.empty() && tag.back() == '/';
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (name.empty()) return "empty tag name";
    if (open.empty()) {
      if (++roots > 1) return "more than one root element";
    }
    if (!self_closing) open.push_back(name);
  }
  return open.empty() ? (roots == 1 ? "" : "no root element") : "unclosed <" + open.back() + ">";
}

// The numbers inside the first DataArray after `anchor` (e.g. "<Points>" or
// "Name=\"radius\"").
std::vector<double> numbers_after(const std::string& s, const std::string& anchor) {
  auto a = s.find(anchor);
  if (a == std::string::npos) return {};
  // An element anchor: its first DataArray; an attribute anchor: its own tag.
  if (anchor[0] == '<') a = s.find("<DataArray", a);
  const auto open = s.find('>', a);
  auto close = s.find("</DataArray>", open);
  std::istringstream in(s.substr(open + 1, close - open - 1));
  std::vector<double> out;
  std::string tok;
  while (in >> tok) out.push_back(std::strtod(tok.c_str(), nullptr));
  return out;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

Snapshot snap2d(int n, double time) {
  Snapshot s;
  s.dim = 2;
  s.step = static_cast<long>(time * 1000);
  s.time = time;
  for (int i = 0; i < n; ++i) {
    s.x.push_back(0.1 * i + 1.0 / 3.0);
    s.x.push_back(-0.2 * i);
    s.v.push_back(i);
    s.v.push_back(-i * 1e-300);
    s.r.push_back(1e-3 + i * 1e-5);
    s.fields["temperature"].push_back(300.0 + i);
    s.fields["a<b&c"].push_back(i);  // a field name that needs escaping
  }
  return s;
}

TEST_F(VtkTest, VtuIsWellFormedWithTheRightPointsAndExactValues) {
  const Snapshot s = snap2d(7, 0.25);
  const std::string p = path("s.vtu");
  write_vtu(p, s);
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  const std::string text = slurp(p);
  EXPECT_EQ(xml_problem(text), "");
  EXPECT_NE(text.find("type=\"UnstructuredGrid\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPoints=\"7\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfCells=\"7\""), std::string::npos);
  EXPECT_NE(text.find("a&lt;b&amp;c"), std::string::npos);

  const auto pts = numbers_after(text, "<Points>");
  ASSERT_EQ(pts.size(), 21u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(pts[3 * i], s.x[2 * i]);  // shortest round-trip decimals read back exactly
    EXPECT_EQ(pts[3 * i + 1], s.x[2 * i + 1]);
    EXPECT_EQ(pts[3 * i + 2], 0.0);  // 2D: z = 0
  }
  EXPECT_EQ(numbers_after(text, "Name=\"radius\""), s.r);
  const auto vel = numbers_after(text, "Name=\"velocity\"");
  ASSERT_EQ(vel.size(), 21u);
  EXPECT_EQ(vel[3 * 6 + 1], s.v[13]);
  EXPECT_EQ(vel[3 * 6 + 2], 0.0);
  EXPECT_EQ(numbers_after(text, "Name=\"temperature\""), s.fields.at("temperature"));
  EXPECT_EQ(numbers_after(text, "Name=\"connectivity\"").size(), 7u);
  EXPECT_EQ(numbers_after(text, "Name=\"offsets\"").back(), 7.0);
  EXPECT_EQ(numbers_after(text, "Name=\"types\""), std::vector<double>(7, 1.0));  // VTK_VERTEX
  EXPECT_EQ(numbers_after(text, "Name=\"TimeValue\""), std::vector<double>{0.25});
}

TEST_F(VtkTest, ThreeDimensionalWithoutVelocities) {
  Snapshot s;
  s.dim = 3;
  s.x = {1, 2, 3, 4, 5, 6};
  s.r = {0.5, 0.5};
  write_vtu(path("s3.vtu"), s);
  const std::string text = slurp(path("s3.vtu"));
  EXPECT_EQ(xml_problem(text), "");
  EXPECT_EQ(numbers_after(text, "<Points>"), s.x);
  EXPECT_EQ(text.find("velocity"), std::string::npos);
}

TEST_F(VtkTest, EmptySnapshotIsStillValid) {
  Snapshot s;
  s.dim = 2;
  write_vtu(path("e.vtu"), s);
  const std::string text = slurp(path("e.vtu"));
  EXPECT_EQ(xml_problem(text), "");
  EXPECT_NE(text.find("NumberOfPoints=\"0\""), std::string::npos);
}

TEST_F(VtkTest, BadSizesThrowNamingTheFile) {
  Snapshot s = snap2d(3, 0.0);
  s.fields["temperature"].pop_back();
  const std::string p = path("bad.vtu");
  try {
    write_vtu(p, s);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'temperature'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_THROW(write_vtu(path("no_dir/x.vtu"), snap2d(2, 0.0)), InputError);
}

TEST_F(VtkTest, SeriesPvdListsEverySnapshotWithItsTime) {
  const std::string out = path("vtk");  // created by the writer
  VtkSeriesWriter w(out, "run");
  const std::vector<double> times = {0.0, 1e-4, 2.5e-4, 1.0 / 3.0};
  for (double t : times) {
    const std::string vtu = w.add(snap2d(4, t));
    EXPECT_TRUE(fs::exists(vtu));
    // Rewritten after each snapshot: readable at every moment of a run.
    EXPECT_EQ(count(slurp(w.pvd_path()), "<DataSet "), w.size());
  }
  EXPECT_EQ(w.pvd_path(), (fs::path(out) / "run.pvd").string());
  const std::string pvd = slurp(w.pvd_path());
  EXPECT_EQ(xml_problem(pvd), "");
  EXPECT_NE(pvd.find("type=\"Collection\""), std::string::npos);
  ASSERT_EQ(count(pvd, "<DataSet "), times.size());
  std::size_t pos = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    pos = pvd.find("<DataSet ", pos);
    const auto ts = pvd.find("timestep=\"", pos) + 10;
    EXPECT_EQ(std::strtod(pvd.c_str() + ts, nullptr), times[k]);
    const auto fq = pvd.find("file=\"", pos) + 6;
    const std::string file = pvd.substr(fq, pvd.find('"', fq) - fq);
    EXPECT_TRUE(fs::exists(fs::path(out) / file)) << file;  // relative to the .pvd
    ++pos;
  }
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST_F(VtkTest, WriteVtkSeriesAtOnce) {
  std::vector<Snapshot> snaps = {snap2d(3, 0.0), snap2d(3, 0.5), snap2d(5, 1.0)};
  const std::string pvd = write_vtk_series(path("all"), "spec", snaps);
  EXPECT_EQ(count(slurp(pvd), "<DataSet "), 3u);
  EXPECT_TRUE(fs::exists(path("all/spec_000002.vtu")));
  EXPECT_NE(slurp(path("all/spec_000002.vtu")).find("NumberOfPoints=\"5\""), std::string::npos);

  const std::string empty = write_vtk_series(path("none"), "spec", {});
  EXPECT_EQ(xml_problem(slurp(empty)), "");
  EXPECT_EQ(count(slurp(empty), "<DataSet "), 0u);
}

// Broken bonds as line cells after the particles' vertices: 7 discs, bonds
// 1–2 (tension, step 30) and 5–3 (shear, step 44) broken.
TEST_F(VtkTest, BrokenBondsAreLineCellsWithTheirModeAndStep) {
  Snapshot s = snap2d(7, 0.25);
  s.step = 50;
  s.broken = {{1, 2, 0, 30}, {5, 3, 1, 44}};
  const std::string p = path("b.vtu");
  write_vtu(p, s);
  const std::string text = slurp(p);
  EXPECT_EQ(xml_problem(text), "");
  EXPECT_NE(text.find("NumberOfPoints=\"7\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfCells=\"9\""), std::string::npos);
  const auto conn = numbers_after(text, "Name=\"connectivity\"");
  ASSERT_EQ(conn.size(), 11u);  // 7 vertices + 2 lines of 2 points
  EXPECT_EQ(std::vector<double>(conn.begin() + 7, conn.end()), (std::vector<double>{1, 2, 5, 3}));
  const auto off = numbers_after(text, "Name=\"offsets\"");
  ASSERT_EQ(off.size(), 9u);
  EXPECT_EQ(off[7], 9.0);
  EXPECT_EQ(off[8], 11.0);
  std::vector<double> types(7, 1.0);  // VTK_VERTEX
  types.push_back(3.0), types.push_back(3.0);  // VTK_LINE
  EXPECT_EQ(numbers_after(text, "Name=\"types\""), types);
  std::vector<double> mode(7, -1.0), step(7, -1.0);
  mode.push_back(0), mode.push_back(1), step.push_back(30), step.push_back(44);
  EXPECT_EQ(numbers_after(text, "Name=\"bond_mode\""), mode);
  EXPECT_EQ(numbers_after(text, "Name=\"bond_step\""), step);

  s.broken[1].j = 7;  // no such particle
  EXPECT_THROW(write_vtu(path("bad.vtu"), s), InputError);
}

}  // namespace
}  // namespace demlab
