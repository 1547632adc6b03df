// VTK XML writers (see vtk.hpp). Text is assembled in one std::string with
// std::to_chars, which is several times faster than iostreams for the
// hundreds of thousands of numbers a 3D snapshot holds, and gives the
// shortest decimal form that reads back to the same double.
#include "engine/io/vtk.hpp"

#include <charconv>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

void put(std::string& out, double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, end);
}

void put(std::string& out, long long v) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, end);
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// tmp + rename, so a reader never sees half a file.
void write_atomic(const std::string& path, const std::string& content, const char* what) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) input_error(what, " '", path, "': cannot write '", tmp, "': ", std::strerror(errno));
    f.write(content.data(), static_cast<std::streamsize>(content.size()));
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      input_error(what, " '", path, "': writing '", tmp, "' failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    input_error(what, " '", path, "': cannot rename '", tmp, "' onto it: ", std::strerror(err));
  }
}

// One Float64 DataArray of n tuples; comps components taken from src with
// stride dim (missing components, z in 2D, written as 0).
void data_array(std::string& out, const std::string& name, const std::vector<double>& src,
                std::size_t n, int dim, int comps) {
  out += "        <DataArray type=\"Float64\"";
  if (!name.empty()) out += " Name=\"" + xml_escape(name) + "\"";
  out += " NumberOfComponents=\"" + std::to_string(comps) + "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    out += "          ";
    for (int c = 0; c < comps; ++c) {
      if (c) out += ' ';
      put(out, c < dim ? src[i * static_cast<std::size_t>(dim) + c] : 0.0);
    }
    out += '\n';
  }
  out += "        </DataArray>\n";
}

// One integer DataArray, per_line values to a line.
void int_array(std::string& out, const char* type, const char* name, const std::vector<long long>& v,
               std::size_t per_line) {
  out += std::string("        <DataArray type=\"") + type + "\" Name=\"" + name + "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < v.size(); ++i) {
    out += i % per_line == 0 ? "          " : " ";
    put(out, v[i]);
    if (i % per_line == per_line - 1 || i + 1 == v.size()) out += '\n';
  }
  out += "        </DataArray>\n";
}

}  // namespace

void write_vtu(const std::string& path, const Snapshot& s) {
  if (s.dim != 2 && s.dim != 3) input_error("vtu file '", path, "': dim ", s.dim, ", expected 2 or 3");
  const std::size_t n = s.r.size(), nd = n * static_cast<std::size_t>(s.dim);
  if (s.x.size() != nd)
    input_error("vtu file '", path, "': x has ", s.x.size(), " values, expected ", nd);
  if (!s.v.empty() && s.v.size() != nd)
    input_error("vtu file '", path, "': v has ", s.v.size(), " values, expected ", nd, " or none");
  for (const auto& [name, values] : s.fields)
    if (values.size() != n)
      input_error("vtu file '", path, "': field '", name, "' has ", values.size(),
                  " values, expected ", n);
  for (const SnapshotBond& b : s.broken)
    if (b.i < 0 || b.j < 0 || static_cast<std::size_t>(b.i) >= n || static_cast<std::size_t>(b.j) >= n)
      input_error("vtu file '", path, "': broken bond between particles ", b.i, " and ", b.j, ", expected rows below ", n);

  std::string out;
  out.reserve(64 * n * (3 + s.fields.size()) + 1024);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <UnstructuredGrid>\n";
  // Time and step as field data, so a single .vtu still says when it is.
  out += "    <FieldData>\n";
  out += "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">";
  put(out, s.time);
  out += "</DataArray>\n";
  out += "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">";
  put(out, static_cast<long long>(s.step));
  out += "</DataArray>\n";
  out += "    </FieldData>\n";
  const std::size_t m = s.broken.size();
  out += "    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfCells=\"" +
         std::to_string(n + m) + "\">\n";

  out += "      <Points>\n";
  data_array(out, "", s.x, n, s.dim, 3);
  out += "      </Points>\n";

  // Cells: one vertex per particle, then one line per broken bond between
  // its two particles' centres.
  out += "      <Cells>\n";
  std::vector<long long> cells;
  cells.reserve(n + 2 * m);
  for (std::size_t i = 0; i < n; ++i) cells.push_back(static_cast<long long>(i));
  for (const SnapshotBond& b : s.broken) cells.push_back(b.i), cells.push_back(b.j);
  int_array(out, "Int64", "connectivity", cells, 16);
  cells.clear();
  for (std::size_t i = 0; i < n; ++i) cells.push_back(static_cast<long long>(i + 1));
  for (std::size_t k = 0; k < m; ++k) cells.push_back(static_cast<long long>(n + 2 * (k + 1)));
  int_array(out, "Int64", "offsets", cells, 16);
  cells.assign(n, 1);  // VTK_VERTEX
  cells.resize(n + m, 3);  // VTK_LINE
  int_array(out, "UInt8", "types", cells, 32);
  out += "      </Cells>\n";
  // Per cell: the broken bond's mode (-1 on a particle's vertex) and the step it failed in.
  if (m > 0) {
    out += "      <CellData Scalars=\"bond_mode\">\n";
    cells.assign(n, -1);
    for (const SnapshotBond& b : s.broken) cells.push_back(b.mode);
    int_array(out, "Int64", "bond_mode", cells, 32);
    cells.assign(n, -1);
    for (const SnapshotBond& b : s.broken) cells.push_back(b.step);
    int_array(out, "Int64", "bond_step", cells, 16);
    out += "      </CellData>\n";
  }

  out += "      <PointData Scalars=\"radius\"";
  if (!s.v.empty()) out += " Vectors=\"velocity\"";
  out += ">\n";
  data_array(out, "radius", s.r, n, 1, 1);
  if (!s.v.empty()) data_array(out, "velocity", s.v, n, s.dim, 3);
  for (const auto& [name, values] : s.fields) data_array(out, name, values, n, 1, 1);
  out += "      </PointData>\n";

  out += "    </Piece>\n";
  out += "  </UnstructuredGrid>\n";
  out += "</VTKFile>\n";
  write_atomic(path, out, "vtu file");
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const auto& e : entries) {
    out += "    <DataSet timestep=\"";
    put(out, e.time);
    out += "\" group=\"\" part=\"0\" file=\"" + xml_escape(e.file) + "\"/>\n";
  }
  out += "  </Collection>\n";
  out += "</VTKFile>\n";
  write_atomic(path, out, "pvd file");
}

VtkSeriesWriter::VtkSeriesWriter(std::string dir, std::string prefix)
    : dir_(std::move(dir)), prefix_(std::move(prefix)) {
  if (prefix_.empty() || prefix_.find('/') != std::string::npos)
    input_error("vtk series: prefix '", prefix_, "' must be a non-empty file name without '/'");
  std::error_code ec;
  if (!dir_.empty()) fs::create_directories(dir_, ec);
  if (ec) input_error("vtk series: cannot create directory '", dir_, "': ", ec.message());
  pvd_path_ = (fs::path(dir_) / (prefix_ + ".pvd")).string();
}

std::string VtkSeriesWriter::add(const Snapshot& snap) {
  char index[16];
  std::snprintf(index, sizeof index, "%06zu", entries_.size());
  const std::string file = prefix_ + "_" + index + ".vtu";
  const std::string path = (fs::path(dir_) / file).string();
  write_vtu(path, snap);
  entries_.push_back({snap.time, file});
  write_pvd(pvd_path_, entries_);
  return path;
}

std::string write_vtk_series(const std::string& dir, const std::string& prefix,
                             const std::vector<Snapshot>& snapshots) {
  VtkSeriesWriter w(dir, prefix);
  for (const auto& s : snapshots) w.add(s);
  if (snapshots.empty()) write_pvd(w.pvd_path(), {});  // an empty but valid series
  return w.pvd_path();
}

}  // namespace demlab
