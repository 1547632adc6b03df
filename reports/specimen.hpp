#pragma once
// The picture of the specimen after the test, from a run file's last
// snapshot: where it cracked and how. 2D: every disc drawn to scale (gnuplot
// `with circles`, equal axes), grey; each broken bond a segment between its
// two centres, red for tension (R_n), blue for shear (R_T). 3D: a section
// through the loading axis (the plane through the particles' centroid normal
// to y, or to z for a Brazilian cylinder): the spheres the plane cuts, drawn as the circles it cuts them in,
// and the broken bonds whose two centres lie within one mean diameter of the
// plane, projected on it. The caption says which, and the counts.
#include <optional>
#include <string>

#include "engine/io/run_file.hpp"
#include "reports/gnuplot.hpp"

namespace demlab::report {

struct SpecimenPicture {
  Figure figure;
  std::string caption;      // what is drawn: the snapshot, 2D discs or the 3D section, the counts
  long tension = 0, shear = 0;  // broken bonds drawn, by mode
};

// nullopt when the run file holds no snapshot (written before every run took
// one, or by a protocol of one's own that takes none).
// section_normal (3D): the coordinate the section is normal to, 1 (y: the
// uniaxial tests, loading axis z) or 2 (z: a Brazilian cylinder's axis,
// loading axis y).
std::optional<SpecimenPicture> specimen_picture(const RunRecord& run, const std::string& name, int width, int height,
                                                int section_normal = 1);

}  // namespace demlab::report
