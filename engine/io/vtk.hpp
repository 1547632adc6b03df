#pragma once
// VTK XML output of particle snapshots, so that a run can be looked at in
// ParaView without any demlab code on the viewing side: one UnstructuredGrid
// file (.vtu) per snapshot, and a collection index (.pvd) that lists each
// file with its simulated time so ParaView opens the whole series as one
// time-dependent data set.
//
// Each .vtu holds one vertex cell per particle (so filters that want cells,
// e.g. Glyph with "cell" data, work), the points (z = 0 in 2D), and point
// data: "radius" [m], "velocity" [m/s] (3 components, z = 0 in 2D; left out
// when the snapshot has no velocities) and every scalar field of the
// snapshot. The snapshot's broken bonds follow the particles' vertices as
// line cells between the two centres, with cell data "bond_mode" (0 tension,
// 1 shear; -1 on the particles' vertex cells) and "bond_step" (the step
// count after the step it failed in; -1 on vertices): in ParaView, Threshold
// bond_mode >= 0 shows the cracks. The files are ASCII with shortest round-trip decimal numbers:
// bigger than base64, but readable, diffable and exact (non-finite values
// are written as nan / inf / -inf).
//
// Every file is written to "<file>.tmp" and renamed, so that ParaView, which
// may re-read the .pvd while a run is still going, never sees half a file.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/io/run_file.hpp"

namespace demlab {

// Throws InputError naming the path when the snapshot's arrays have the
// wrong sizes or the file cannot be written.
void write_vtu(const std::string& path, const Snapshot& snap);

struct PvdEntry {
  double time = 0.0;  // simulated time [s]
  std::string file;   // the .vtu, relative to the directory of the .pvd
};
void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);

// Writes a series one snapshot at a time: <dir>/<prefix>_<k>.vtu (k zero-
// padded to six digits, counted from 0) and <dir>/<prefix>.pvd, which is
// rewritten after every snapshot so that a long run can be watched while it
// runs and an interrupted one is still a valid series. Creates dir.
class VtkSeriesWriter {
 public:
  VtkSeriesWriter(std::string dir, std::string prefix);
  // Returns the path of the .vtu written.
  std::string add(const Snapshot& snap);
  const std::string& pvd_path() const { return pvd_path_; }
  std::size_t size() const { return entries_.size(); }

 private:
  std::string dir_, prefix_, pvd_path_;
  std::vector<PvdEntry> entries_;
};

// All snapshots at once (e.g. a run file's); returns the path of the .pvd.
std::string write_vtk_series(const std::string& dir, const std::string& prefix,
                             const std::vector<Snapshot>& snapshots);

}  // namespace demlab
