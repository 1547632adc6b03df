// The specimen picture (reports/specimen.hpp) from hand-built snapshots: the
// discs at their centres with their radii, each broken bond a segment from
// one centre to the other in its mode's colour, the 3D section's circles of
// radius √(r² − δ²), and the run report's specimen.png linked from index.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "reports/gnuplot.hpp"
#include "reports/report.hpp"
#include "reports/specimen.hpp"
#include "tests/reports/synthetic_run.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

// Three discs in 2D [m]; bond 0–1 broken in tension, 1–2 in shear.
Snapshot three_discs() {
  Snapshot s;
  s.dim = 2;
  s.step = 500;
  s.time = 2.5e-5;
  s.x = {0.0, 0.0, 2e-3, 0.5e-3, 2.5e-3, 3e-3};
  s.r = {1e-3, 1.2e-3, 0.8e-3};
  s.broken = {{0, 1, 0, 120}, {1, 2, 1, 340}};
  return s;
}

TEST(SpecimenPicture, DiscsToScaleAndBrokenBondsBetweenCentresByMode) {
  RunRecord run;
  run.snapshots.push_back(three_discs());
  const auto pic = report::specimen_picture(run, "specimen", 800, 600);
  ASSERT_TRUE(pic);
  const Figure& f = pic->figure;
  ASSERT_EQ(f.series.size(), 3u);
  const PlotSeries& discs = f.series[0];
  EXPECT_NE(discs.style.find("circles"), std::string::npos);
  EXPECT_EQ(discs.x, (std::vector<double>{0.0, 2.0, 2.5}));  // mm
  EXPECT_EQ(discs.y, (std::vector<double>{0.0, 0.5, 3.0}));
  ASSERT_EQ(discs.more.size(), 1u);
  EXPECT_EQ(discs.more[0], (std::vector<double>{1.0, 1.2, 0.8}));
  const PlotSeries &tension = f.series[1], &shear = f.series[2];
  EXPECT_NE(tension.style.find("#d62728"), std::string::npos);  // red
  EXPECT_NE(shear.style.find("#1f77b4"), std::string::npos);    // blue
  ASSERT_EQ(tension.x.size(), 1u);
  EXPECT_EQ(tension.x[0], 0.0);
  EXPECT_EQ(tension.y[0], 0.0);
  EXPECT_DOUBLE_EQ(tension.more[0][0], 2.0);  // to disc 1: (2, 0.5) mm
  EXPECT_DOUBLE_EQ(tension.more[1][0], 0.5);
  ASSERT_EQ(shear.x.size(), 1u);
  EXPECT_DOUBLE_EQ(shear.x[0], 2.0);
  EXPECT_DOUBLE_EQ(shear.more[0][0], 0.5);   // from disc 1 to disc 2: (0.5, 2.5) mm
  EXPECT_DOUBLE_EQ(shear.more[1][0], 2.5);
  EXPECT_EQ(pic->tension, 1);
  EXPECT_EQ(pic->shear, 1);
  EXPECT_NE(tension.title.find(": 1"), std::string::npos);
  EXPECT_NE(pic->caption.find("step 500"), std::string::npos);
  EXPECT_NE(pic->caption.find("to scale"), std::string::npos);

  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path dir = fs::temp_directory_path() / ("demlab_specimen_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  draw(f, dir.string(), find_gnuplot());
  const PngInfo png = read_png_header((dir / "specimen.png").string());
  EXPECT_TRUE(png.valid);
  EXPECT_EQ(png.width, 800u);
  fs::remove_all(dir);
}

// 3D: the section normal to y through the centroid (y = 0 here). Sphere 0 on
// the plane, sphere 1 at δ = 0.6 r (cut in a circle of 0.8 r), sphere 2 at
// δ = 1.5 r (not cut), sphere 3 far off (y = 10 r, not cut, its bond not
// within one mean diameter). Bonds 0–1 (tension) and 1–2 (shear) are drawn,
// 0–3 (shear) is not.
TEST(SpecimenPicture, ThreeDimensionalSectionThroughTheAxis) {
  const double r = 1e-3;
  Snapshot s;
  s.dim = 3;
  s.step = 10;
  // y values sum to 0: 0, 0.6r, 1.5r, -2.1r
  s.x = {0, 0, 0, 2 * r, 0.6 * r, 0, 0, 1.5 * r, 2 * r, 5 * r, -2.1 * r, 5 * r};
  s.r = {r, r, r, r};
  s.broken = {{0, 1, 0, 3}, {1, 2, 1, 5}, {0, 3, 1, 7}};
  RunRecord run;
  run.snapshots.push_back(s);
  const auto pic = report::specimen_picture(run, "specimen", 800, 600);
  ASSERT_TRUE(pic);
  const PlotSeries& discs = pic->figure.series[0];
  ASSERT_EQ(discs.x.size(), 2u);  // spheres 0 and 1
  EXPECT_DOUBLE_EQ(discs.more[0][0], 1.0);
  EXPECT_NEAR(discs.more[0][1], 0.8, 1e-12);  // √(1 − 0.36) mm
  EXPECT_DOUBLE_EQ(discs.x[1], 2.0);           // x across
  EXPECT_DOUBLE_EQ(discs.y[1], 0.0);           // z up
  EXPECT_EQ(pic->tension, 1);
  EXPECT_EQ(pic->shear, 1);  // 1–2 within one diameter; 0–3 is 2.1 r off, beyond 2 r
  EXPECT_NE(pic->caption.find("section through the loading axis"), std::string::npos);
  EXPECT_NE(pic->caption.find("of 3 in the whole specimen"), std::string::npos);
}

// A Brazilian cylinder's face: the section normal to z (its axis), y the
// loading axis up. The snapshot above with y and z swapped gives the same circles.
TEST(SpecimenPicture, SectionNormalToTheCylindersAxis) {
  const double r = 1e-3;
  Snapshot s;
  s.dim = 3;
  s.step = 10;
  // z values sum to 0: 0, 0.6r, 1.5r, -2.1r; y: 0, 0, 2r, 5r
  s.x = {0, 0, 0, 2 * r, 0, 0.6 * r, 0, 2 * r, 1.5 * r, 5 * r, 5 * r, -2.1 * r};
  s.r = {r, r, r, r};
  s.broken = {{0, 1, 0, 3}, {1, 2, 1, 5}, {0, 3, 1, 7}};
  RunRecord run;
  run.snapshots.push_back(s);
  const auto pic = report::specimen_picture(run, "specimen", 800, 600, 2);
  ASSERT_TRUE(pic);
  const PlotSeries& discs = pic->figure.series[0];
  ASSERT_EQ(discs.x.size(), 2u);
  EXPECT_NEAR(discs.more[0][1], 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(discs.x[1], 2.0);  // x across
  EXPECT_DOUBLE_EQ(discs.y[1], 0.0);  // y up
  EXPECT_EQ(pic->tension, 1);
  EXPECT_EQ(pic->shear, 1);
  EXPECT_EQ(pic->figure.ylabel, "y (loading axis) [mm]");
  EXPECT_NE(pic->caption.find("at z = "), std::string::npos);
  EXPECT_THROW(report::specimen_picture(run, "specimen", 800, 600, 0), std::invalid_argument);
}

TEST(SpecimenPicture, NoneWithoutASnapshot) {
  EXPECT_FALSE(report::specimen_picture(RunRecord{}, "specimen", 800, 600));
}

TEST(SpecimenPicture, TheRunReportDrawsItAndLinksIt) {
  if (find_on_path("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path dir = fs::temp_directory_path() / ("demlab_specimen_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunRecord run = testing::make_synthetic_run(testing::SyntheticCurve{});
  run.snapshots.push_back(three_discs());
  ReportRequest req;
  req.out_dir = dir.string();
  RunSet set;
  set.runs.push_back(run);
  req.sets.push_back(set);
  write_report("run", req);
  EXPECT_TRUE(read_png_header((dir / "specimen.png").string()).valid);
  std::ifstream md(dir / "index.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("](specimen.png)"), std::string::npos) << text;
  std::ifstream js(dir / "summary.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["specimen"]["broken_tension_drawn"], 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
