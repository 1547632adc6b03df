#include "reports/specimen.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace demlab::report {
namespace {

constexpr double kMm = 1e3;  // the picture's unit: mm

// Which particles are drawn and where, in the picture's plane [mm].
struct Plane {
  int h = 0, v = 1;             // the snapshot's coordinates drawn across and up
  int normal = -1;              // 3D: the coordinate normal to the section; -1 in 2D
  double at = 0.0;              // 3D: where the section lies along it [m]
  double reach = INFINITY;      // 3D: broken bonds with both centres this close to the plane [m]
};

const char kAxis[] = "xyz";

Plane plane_of(const Snapshot& s, int normal) {
  Plane pl;
  if (s.dim == 2) return pl;  // x across, y (the loading axis) up
  // x across, the other coordinate up (the loading axis: z with the section
  // normal to y, y with it normal to z)
  pl.h = 0, pl.v = normal == 1 ? 2 : 1, pl.normal = normal;
  const std::size_t n = s.r.size();
  double sum = 0.0, r_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += s.x[3 * i + normal], r_sum += s.r[i];
  pl.at = sum / static_cast<double>(n);
  pl.reach = 2.0 * r_sum / static_cast<double>(n);  // one mean diameter
  return pl;
}

double coord(const Snapshot& s, std::size_t i, int c) { return s.x[i * static_cast<std::size_t>(s.dim) + c]; }

PlotSeries bonds_series(const Snapshot& s, const Plane& pl, int mode, const char* title, const char* colour,
                        long& count) {
  PlotSeries b;
  b.style = std::string("vectors nohead lc rgb '") + colour + "' lw 2.5";
  b.more.assign(2, {});
  count = 0;
  for (const SnapshotBond& bond : s.broken) {
    if (bond.mode != mode) continue;
    const auto i = static_cast<std::size_t>(bond.i), j = static_cast<std::size_t>(bond.j);
    if (pl.normal >= 0 && (std::abs(coord(s, i, pl.normal) - pl.at) > pl.reach ||
                           std::abs(coord(s, j, pl.normal) - pl.at) > pl.reach))
      continue;
    b.x.push_back(kMm * coord(s, i, pl.h));
    b.y.push_back(kMm * coord(s, i, pl.v));
    b.more[0].push_back(kMm * (coord(s, j, pl.h) - coord(s, i, pl.h)));
    b.more[1].push_back(kMm * (coord(s, j, pl.v) - coord(s, i, pl.v)));
    ++count;
  }
  b.title = std::string(title) + ": " + std::to_string(count);
  return b;
}

}  // namespace

std::optional<SpecimenPicture> specimen_picture(const RunRecord& run, const std::string& name, int width,
                                                int height, int section_normal) {
  if (run.snapshots.empty() || run.snapshots.back().r.empty()) return std::nullopt;
  if (section_normal != 1 && section_normal != 2)
    throw std::invalid_argument("specimen_picture: section_normal must be 1 (y) or 2 (z)");
  const Snapshot& s = run.snapshots.back();
  const Plane pl = plane_of(s, section_normal);
  SpecimenPicture pic;
  Figure& f = pic.figure;
  f.name = name;
  f.width = width;
  f.height = height;
  f.key = "outside right top";
  f.extra = {"set size ratio -1", "set grid front"};
  f.xlabel = "x [mm]";
  f.ylabel = std::string(1, kAxis[pl.v]) + " (loading axis) [mm]";

  PlotSeries discs;
  discs.title = s.dim == 2 ? "discs (to scale)" : "spheres cut by the section";
  discs.style = "circles lc rgb '#8c8c8c' fs transparent solid 0.35 noborder";
  discs.more.assign(1, {});
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    double r = s.r[i];
    if (pl.normal >= 0) {
      const double off = coord(s, i, pl.normal) - pl.at;
      if (std::abs(off) >= r) continue;
      r = std::sqrt(r * r - off * off);  // the circle the plane cuts the sphere in
    }
    discs.x.push_back(kMm * coord(s, i, pl.h));
    discs.y.push_back(kMm * coord(s, i, pl.v));
    discs.more[0].push_back(kMm * r);
  }
  f.series.push_back(std::move(discs));
  f.series.push_back(bonds_series(s, pl, 0, "broken in tension (R_n)", "#d62728", pic.tension));
  f.series.push_back(bonds_series(s, pl, 1, "broken in shear (R_T)", "#1f77b4", pic.shear));

  char when[96];
  std::snprintf(when, sizeof when, "step %ld, t = %.4g s", s.step, s.time);
  // A short title (a long one is clipped over the narrow, equal-axes plot);
  // the counts head the legend, where a mode with none still shows.
  f.title = "Specimen after the test";
  f.extra.push_back("set key title " +
                    gnuplot_quote(std::string(when) + ": " + std::to_string(pic.tension) + " bonds broken in tension, " +
                                  std::to_string(pic.shear) + " in shear") + " noenhanced");
  if (s.dim == 2) {
    pic.caption = "The specimen at the run file's last snapshot (" + std::string(when) +
                  "): every disc to scale; broken bonds between the two centres, red in tension (" +
                  std::to_string(pic.tension) + "), blue in shear (" + std::to_string(pic.shear) + ").";
  } else {
    char sec[160];
    std::snprintf(sec, sizeof sec, "a section through the loading axis at %c = %.4g mm", kAxis[pl.normal], kMm * pl.at);
    pic.caption = "The specimen at the run file's last snapshot (" + std::string(when) + "), " + sec +
                  ": the spheres the plane cuts, as the circles it cuts them in; broken bonds whose two centres lie "
                  "within one mean diameter of the plane, projected on it, red in tension (" +
                  std::to_string(pic.tension) + "), blue in shear (" + std::to_string(pic.shear) + ") of " +
                  std::to_string(s.broken.size()) + " in the whole specimen.";
  }
  return pic;
}

}  // namespace demlab::report
