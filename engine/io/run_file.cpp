// The HDF5 run file, written and read with the HDF5 C API (see run_file.hpp
// for the layout). Two concerns shape this file:
//   - a run file that looks complete must be complete, so writing goes to
//     "<path>.tmp", is closed (which flushes), fsynced and only then renamed
//     onto <path>; every failure removes the .tmp;
//   - a bad file must stop the report stage with a sentence, not with HDF5's
//     stack dump, so HDF5's own error printing is silenced while we work and
//     every failure becomes an InputError that names the file and the object.
#include "engine/io/run_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/version.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSeriesOrderAttr = "series_order";
// The unit attribute of a dataset, and the group of the root attributes' units.
constexpr const char* kUnitsAttr = "units";
constexpr const char* kUnitsGroup = "units";

struct UnitRow {
  const char* name;
  const char* unit;
};
// The standard series (run_file.hpp) and what demlab itself writes; a
// protocol declares the units of what it adds (RunRecord::series_units).
constexpr UnitRow kStandardSeriesUnits[] = {
    {"time", "s"},           {"strain_axial", "1"}, {"strain_lateral", "1"}, {"stress_axial", "Pa"},
    {"bonds_intact", "1"},   {"broken_tension", "1"}, {"broken_shear", "1"}, {"e_kinetic", "J"},
    {"e_elastic", "J"},      {"e_dissipated", "J"},   {"e_external", "J"},   {"unbalanced", "1"},
};
constexpr UnitRow kStandardAttrUnits[] = {
    {"dim", "1"}, {"seed", "1"}, {"meta.wall_time", "s"}, {"meta.steps_total", "1"},
};
// The columns of /snapshots/<k>/broken, in the order written.
constexpr std::pair<const char*, int64_t SnapshotBond::*> kBrokenColumns[] = {
    {"i", &SnapshotBond::i}, {"j", &SnapshotBond::j}, {"mode", &SnapshotBond::mode}, {"step", &SnapshotBond::step}};
// Snapshot datasets, and the per-particle fields demlab writes.
constexpr UnitRow kSnapshotUnits[] = {
    {"x", "m"}, {"r", "m"}, {"v", "m/s"}, {"id", "1"}, {"material", "1"}, {"group", "1"}, {"bonds", "1"},
    {"temperature", "K"}, {"wear", "m"}, {"tool", "1"},
};

template <std::size_t N>
std::string standard_unit(const UnitRow (&table)[N], const std::string& name) {
  for (const UnitRow& row : table)
    if (name == row.name) return row.unit;
  return {};
}
const std::string kParamPrefix = "param.";
const std::string kMetaPrefix = "meta.";
const std::string kTextPrefix = "text.";
const std::string kSetPrefix = "set.";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The digest of the record's content (see content_digest), a root attribute.
constexpr const char* kDigestAttr = "content_digest";
constexpr const char* kDigestScheme = "fnv1a64:";
// Values per chunk of a dataset: 512 KiB, so a reader checks and converts a
// snapshot of a million particles piecewise.
constexpr hsize_t kChunkValues = hsize_t(1) << 16;
// Links or attributes an object keeps in its header (compact storage).
constexpr unsigned kMaxCompact = 65535;
// The reader's bounds: a damaged or foreign file cannot make it allocate
// without limit. A run file holds protocol and material sources as text
// attributes (kilobytes); snapshots of millions of particles are datasets.
constexpr std::size_t kMaxTextBytes = std::size_t(1) << 26;  // 64 MiB
constexpr std::size_t kMaxUnitBytes = 64;
constexpr std::size_t kMaxNames = 100000;                      // attributes or links of one object

// Owns one HDF5 identifier; the closer matches its kind (file, group, ...).
class H5Id {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Id() = default;
  H5Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  H5Id& operator=(H5Id&& o) noexcept {
    if (this != &o) {
      close();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = -1;
    }
    return *this;
  }
  ~H5Id() { close(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Returns the closer's status: closing a file flushes it, and a failed
  // flush (disk full) must not be mistaken for a finished file.
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_) status = closer_(id_);
    id_ = -1;
    return status;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

// HDF5 prints its error stack to stderr by default; we turn each failure
// into one message instead. The previous handler is restored afterwards so
// that other code using HDF5 in the process keeps its own choice.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

herr_t first_error_cb(unsigned n, const H5E_error2_t* err, void* data) {
  if (n == 0 && err && err->desc) *static_cast<std::string*>(data) = err->desc;
  return 0;
}

// The innermost HDF5 error description (the most specific one), as a
// parenthesised suffix, or "" when HDF5 recorded nothing. Clears the stack.
std::string hdf5_reason() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, first_error_cb, &desc);
  H5Eclear2(H5E_DEFAULT);
  return desc.empty() ? std::string() : " (HDF5: " + desc + ")";
}

// A 64-bit FNV-1a digest of a record's content, in a canonical order (every
// string length-prefixed, every double by its bits). HDF5's checksums cover
// the object headers, B-trees and chunk data, but not every byte a value can
// sit in (a text attribute over 4 KiB is a "huge" heap object, stored
// unchecked): the digest, written with the file and recomputed from what was
// read, is the last word on whether what was read is what was written.
class Digest {
 public:
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 0x100000001b3ULL;
  }
  void count(std::size_t n) {
    const std::uint64_t v = n;
    bytes(&v, sizeof v);
  }
  void text(const std::string& s) {
    count(s.size());
    bytes(s.data(), s.size());
  }
  void number(double v) { bytes(&v, sizeof v); }
  void numbers(const std::vector<double>& v) {
    count(v.size());
    bytes(v.data(), v.size() * sizeof(double));
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return kDigestScheme + std::string(buf);
  }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

// order: the column order as stored (series_order).
std::string content_digest(const RunRecord& run, const std::vector<std::string>& order) {
  Digest d;
  d.count(run.text.size());
  for (const auto& [k, v] : run.text) d.text(k), d.text(v);
  d.count(run.number.size());
  for (const auto& [k, v] : run.number) d.text(k), d.number(v), d.text(run.attr_unit(k));
  d.count(order.size());
  for (const auto& name : order) d.text(name), d.numbers(run.series.at(name)), d.text(run.series_unit(name));
  d.count(run.snapshots.size());
  for (const Snapshot& s : run.snapshots) {
    d.count(static_cast<std::size_t>(s.dim));
    d.count(static_cast<std::size_t>(s.step));
    d.number(s.time);
    d.numbers(s.x);
    d.numbers(s.r);
    d.numbers(s.v);
    d.count(s.fields.size());
    for (const auto& [k, v] : s.fields) d.text(k), d.numbers(v);
    // Only when there are any: a file written before snapshots held them
    // keeps its digest.
    if (!s.broken.empty()) {
      d.text("broken");
      d.count(s.broken.size());
      d.bytes(s.broken.data(), s.broken.size() * sizeof(SnapshotBond));
    }
  }
  return d.hex();
}

// What makes a record's values unusable, or "": the numbers that must be
// finite and in range (dim, seed, micro parameters, snapshot radii, times and
// steps). Series may hold NaN (a sample not taken) and a diverged run's
// snapshot may hold non-finite positions, so those are not checked.
std::string value_problem(const RunRecord& run) {
  if (auto it = run.number.find("dim"); it != run.number.end() && it->second != 2.0 && it->second != 3.0)
    return "attribute 'dim' is " + std::to_string(it->second) + ", expected 2 or 3";
  if (auto it = run.number.find("seed"); it != run.number.end()) {
    const double s = it->second;
    if (!(s >= 0.0 && s <= 9007199254740992.0 && std::floor(s) == s))
      return "attribute 'seed' is " + std::to_string(s) + ", expected a whole number in [0, 2^53]";
  }
  for (const auto& [key, value] : run.params())
    if (!std::isfinite(value)) return "micro parameter '" + key + "' is " + std::to_string(value) + ", expected a finite number";
  for (std::size_t k = 0; k < run.snapshots.size(); ++k) {
    const Snapshot& s = run.snapshots[k];
    const std::string where = "snapshot " + std::to_string(k) + ": ";
    if (!std::isfinite(s.time)) return where + "time is not finite";
    if (s.step < 0) return where + "step " + std::to_string(s.step) + ", expected >= 0";
    for (double r : s.r)
      if (!(r > 0.0 && std::isfinite(r))) return where + "radius " + std::to_string(r) + ", expected > 0 and finite";
  }
  return {};
}

// What makes a snapshot's broken-bond list unusable, or "": rows out of
// range or equal, a mode other than 0 or 1, a step after the snapshot's.
std::string broken_problem(const Snapshot& s) {
  const auto n = static_cast<int64_t>(s.r.size());
  for (std::size_t m = 0; m < s.broken.size(); ++m) {
    const SnapshotBond& b = s.broken[m];
    const std::string row = "broken bond " + std::to_string(m) + ": ";
    if (b.i < 0 || b.i >= n || b.j < 0 || b.j >= n || b.i == b.j)
      return row + "particles " + std::to_string(b.i) + ", " + std::to_string(b.j) + ", expected two rows in [0, " +
             std::to_string(n) + ")";
    if (b.mode != 0 && b.mode != 1) return row + "mode " + std::to_string(b.mode) + ", expected 0 (tension) or 1 (shear)";
    if (b.step < 0 || b.step > s.step)
      return row + "step " + std::to_string(b.step) + ", expected in [0, " + std::to_string(s.step) + "] (the snapshot's)";
  }
  return {};
}

bool is_group(hid_t loc, const std::string& name) {
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) <= 0) return false;
  H5Id obj(H5Oopen(loc, name.c_str(), H5P_DEFAULT), H5Oclose);
  return obj.valid() && H5Iget_type(obj.get()) == H5I_GROUP;
}

// A name that is one path component: HDF5 would read '/' as a separator,
// and series_order is newline-joined.
bool valid_component(const std::string& name) {
  return !name.empty() && name != "." && name.find('/') == std::string::npos &&
         name.find('\n') == std::string::npos && name.find('\0') == std::string::npos;
}

// ---------------------------------------------------------------- writing

class Writer {
 public:
  explicit Writer(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    input_error("run file '", path_, "': cannot write ", what, hdf5_reason());
  }

  void string_attr(hid_t obj, const std::string& name, const std::string& value) const {
    // Fixed-length, so the text sits in the (checksummed) attribute message;
    // a variable-length string lives in the global heap, which has no
    // checksum, and a corrupted length there overran the reader's buffer.
    H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!type.valid() || H5Tset_size(type.get(), value.size() + 1) < 0 ||
        H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
      fail("string type for attribute '" + name + "'");
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id attr(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
    if (!attr.valid() || H5Awrite(attr.get(), type.get(), value.c_str()) < 0)
      fail("attribute '" + name + "'");
  }

  void double_attr(hid_t obj, const std::string& name, double value) const {
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id attr(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
    if (!attr.valid() || H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0)
      fail("attribute '" + name + "'");
  }

  void int64_attr(hid_t obj, const std::string& name, long long value) const {
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id attr(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
    if (!attr.valid() || H5Awrite(attr.get(), H5T_NATIVE_LLONG, &value) < 0)
      fail("attribute '" + name + "'");
  }

  // what: the object's full path, for the message.
  // unit: its "units" attribute.
  void dataset(hid_t loc, const std::string& name, const std::string& what, const double* data,
               std::vector<hsize_t> dims, const std::string& unit) const {
    H5Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    H5Id dcpl = untimed(H5P_DATASET_CREATE, "dataset '" + what + "'");
    checksummed(dcpl.get(), dims, what);
    compact(dcpl.get(), false, "dataset '" + what + "'");
    H5Id set(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(),
                        H5P_DEFAULT),
             H5Dclose);
    if (!set.valid()) fail("dataset '" + what + "'");
    hsize_t n = 1;
    for (hsize_t d : dims) n *= d;
    if (n > 0 && H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      fail("dataset '" + what + "'");
    string_attr(set.get(), kUnitsAttr, unit);
  }

  // Fletcher-32 on the data (HDF5 checks it on every read), which needs
  // chunked storage: chunks of whole rows, at most kChunkValues values each.
  // An empty dataset has no data to check and stays contiguous (a chunk
  // cannot be larger than a fixed dimension of 0).
  void checksummed(hid_t dcpl, const std::vector<hsize_t>& dims, const std::string& what) const {
    hsize_t n = 1;
    for (hsize_t d : dims) n *= d;
    if (n == 0) return;
    std::vector<hsize_t> chunk = dims;
    const hsize_t per_row = n / dims[0];
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], kChunkValues / per_row));
    if (H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()) < 0 || H5Pset_fletcher32(dcpl) < 0)
      fail("checksummed storage for dataset '" + what + "'");
  }

  H5Id group(hid_t loc, const std::string& name, const std::string& what) const {
    H5Id gcpl = untimed(H5P_GROUP_CREATE, "group '" + what + "'");
    compact(gcpl.get(), true, "group '" + what + "'");
    H5Id g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    if (!g.valid()) fail("group '" + what + "'");
    return g;
  }

  // Links and attributes kept in the object header (compact storage) however
  // many there are, not in a fractal heap with a B-tree (dense storage, by
  // default beyond 8): the header is checksummed as a whole and read in one
  // piece, whereas libhdf5 1.10.8 frees uninitialised pointers when a
  // damaged dense link table fails half-way through H5Literate (found by
  // tests/reports/run_file_corruption_test.cpp). An attribute too large for
  // a header message (64 KiB) still goes to dense storage.
  void compact(hid_t cpl, bool links, const std::string& what) const {
    if (H5Pset_attr_phase_change(cpl, kMaxCompact, kMaxCompact) < 0 ||
        (links && H5Pset_link_phase_change(cpl, kMaxCompact, kMaxCompact) < 0))
      fail("compact storage for " + what);
  }

  // HDF5 stamps every object header with its creation and modification times
  // by default; those would make two runs of the same protocol and seed
  // differ byte for byte. The only time a run file holds is the "created"
  // attribute (see creation_time).
  H5Id untimed(hid_t cls, const std::string& what) const {
    H5Id plist(H5Pcreate(cls), H5Pclose);
    if (!plist.valid() || H5Pset_obj_track_times(plist.get(), 0) < 0) fail("creation properties of " + what);
    return plist;
  }

 private:
  std::string path_;
};

// Checks everything that can be checked before touching the disk, and
// returns the column order to write: series_order, then any series it does
// not list, in name order.
std::vector<std::string> validate_record(const std::string& path, const RunRecord& run) {
  const std::string ctx = "run file '" + path + "': ";
  auto status = run.text.find("status");
  if (status == run.text.end())
    input_error(ctx, "no 'status' attribute (expected \"complete\" or \"incomplete\")");
  if (status->second != "complete" && status->second != "incomplete")
    input_error(ctx, "status '", status->second, "', expected \"complete\" or \"incomplete\"");

  for (const auto& [key, value] : run.text) {
    if (key.empty() || key == kSeriesOrderAttr || key == kDigestAttr)
      input_error(ctx, "text attribute name '", key, "' is reserved or empty");
    if (run.number.count(key))
      input_error(ctx, "attribute '", key, "' is both a text and a number attribute");
  }
  for (const auto& [key, value] : run.number)
    if (key.empty() || key == kSeriesOrderAttr || key == kDigestAttr)
      input_error(ctx, "number attribute name '", key, "' is reserved or empty");

  std::vector<std::string> order;
  std::set<std::string> listed;
  for (const auto& name : run.series_order) {
    if (!run.series.count(name))
      input_error(ctx, "series_order lists '", name, "' but there is no such series");
    if (!listed.insert(name).second) input_error(ctx, "series_order lists '", name, "' twice");
    order.push_back(name);
  }
  for (const auto& [name, values] : run.series)
    if (!listed.count(name)) order.push_back(name);

  for (const auto& name : order) {
    if (!valid_component(name))
      input_error(ctx, "series name '", name, "' is empty or contains '/' or a newline");
    const auto& col = run.series.at(name);
    const auto& first = run.series.at(order.front());
    if (col.size() != first.size())
      input_error(ctx, "series '", name, "' has ", col.size(), " rows but '", order.front(),
                  "' has ", first.size(), " (all series must be of one length)");
  }

  if (const std::string bad = value_problem(run); !bad.empty()) input_error(ctx, bad);
  for (std::size_t k = 0; k < run.snapshots.size(); ++k) {
    const Snapshot& s = run.snapshots[k];
    const std::string where = ctx + "snapshot " + std::to_string(k) + ": ";
    if (s.dim != 2 && s.dim != 3) input_error(where, "dim ", s.dim, ", expected 2 or 3");
    const std::size_t n = s.r.size(), nd = n * static_cast<std::size_t>(s.dim);
    if (s.x.size() != nd)
      input_error(where, "x has ", s.x.size(), " values, expected ", nd, " (", n, " particles × ",
                  s.dim, ")");
    if (!s.v.empty() && s.v.size() != nd)
      input_error(where, "v has ", s.v.size(), " values, expected ", nd, " or none");
    for (const auto& [name, values] : s.fields) {
      if (!valid_component(name))
        input_error(where, "field name '", name, "' is empty or contains '/' or a newline");
      if (values.size() != n)
        input_error(where, "field '", name, "' has ", values.size(), " values, expected ", n);
    }
    if (const std::string bad = broken_problem(s); !bad.empty()) input_error(where, bad);
  }
  return order;
}

// /snapshots/<k>/broken/{i,j,mode,step}: one column per member, float64 like
// every dataset of a run file (the values are whole numbers below 2^53).
void write_broken(const Writer& w, hid_t snap, const std::string& where, const std::vector<SnapshotBond>& broken) {
  H5Id g = w.group(snap, "broken", where + "/broken");
  const hsize_t m = broken.size();
  std::vector<double> col(broken.size());
  for (const auto& [name, member] : kBrokenColumns) {
    for (std::size_t k = 0; k < broken.size(); ++k) col[k] = static_cast<double>(broken[k].*member);
    w.dataset(g.get(), name, where + "/broken/" + name, col.data(), {m}, "1");
  }
}

void write_hdf5(const std::string& tmp, const std::string& path, const RunRecord& run,
                const std::vector<std::string>& order) {
  Writer w(path);
  // The 1.10 file format: superblock v3 and v2 object headers carry
  // checksums, so a corrupted file is refused on reading instead of being
  // parsed (a flipped byte in a v1 header crashed libhdf5 1.10.8 in H5Fclose).
  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid() || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110) < 0)
    w.fail("file access properties of '" + tmp + "'");
  // The root group's creation times too, or two writes of one record differ.
  H5Id fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  if (!fcpl.valid() || H5Pset_obj_track_times(fcpl.get(), 0) < 0) w.fail("file creation properties of '" + tmp + "'");
  w.compact(fcpl.get(), true, "the root group");
  H5Id file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
  if (!file.valid()) w.fail("'" + tmp + "'");
  const hid_t root = file.get();

  for (const auto& [key, value] : run.text) w.string_attr(root, key, value);
  for (const auto& [key, value] : run.number) w.double_attr(root, key, value);
  // Every name newline-terminated, so a single name with a comma in it is
  // not mistaken for a comma-joined list when read back.
  std::string joined;
  for (const auto& name : order) joined += name + "\n";
  w.string_attr(root, kSeriesOrderAttr, joined);
  w.string_attr(root, kDigestAttr, content_digest(run, order));

  {
    H5Id units = w.group(root, kUnitsGroup, "/units");
    for (const auto& [key, value] : run.number) w.string_attr(units.get(), key, run.attr_unit(key));
  }
  {
    H5Id series = w.group(root, "series", "/series");
    for (const auto& name : order) {
      const auto& col = run.series.at(name);
      w.dataset(series.get(), name, "/series/" + name, col.data(), {col.size()}, run.series_unit(name));
    }
  }

  if (!run.snapshots.empty()) {
    H5Id snaps = w.group(root, "snapshots", "/snapshots");
    for (std::size_t k = 0; k < run.snapshots.size(); ++k) {
      const Snapshot& s = run.snapshots[k];
      const std::string name = std::to_string(k), where = "/snapshots/" + name;
      H5Id g = w.group(snaps.get(), name, where);
      const hsize_t n = s.r.size(), d = static_cast<hsize_t>(s.dim);
      w.int64_attr(g.get(), "step", s.step);
      w.double_attr(g.get(), "time", s.time);
      w.double_attr(g.get(), "dim", s.dim);
      w.dataset(g.get(), "x", where + "/x", s.x.data(), {n, d}, standard_unit(kSnapshotUnits, "x"));
      w.dataset(g.get(), "r", where + "/r", s.r.data(), {n}, standard_unit(kSnapshotUnits, "r"));
      if (!s.v.empty()) w.dataset(g.get(), "v", where + "/v", s.v.data(), {n, d}, standard_unit(kSnapshotUnits, "v"));
      if (!s.fields.empty()) {
        H5Id fields = w.group(g.get(), "fields", where + "/fields");
        for (const auto& [fname, values] : s.fields)
          w.dataset(fields.get(), fname, where + "/fields/" + fname, values.data(), {n},
                    standard_unit(kSnapshotUnits, fname));
      }
      if (!s.broken.empty()) write_broken(w, g.get(), where, s.broken);
    }
  }
  if (file.close() < 0) w.fail("'" + tmp + "' (closing it failed: disk full?)");
}

// fsync so that the rename cannot reach the disk before the data does.
void fsync_path(const std::string& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// ---------------------------------------------------------------- reading

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}
  void set_file_bytes(hsize_t n) { file_bytes_ = n; }  // 0: unknown

  // Every failure past "the file exists" is a damaged (or foreign) file.
  [[noreturn]] void fail(const std::string& what) const {
    input_error("damaged run file '", path_, "': ", what, hdf5_reason());
  }

  // Names of the attributes on obj, or the links in a group.
  std::vector<std::string> attr_names(hid_t obj, const std::string& where) const {
    std::vector<std::string> names;
    hsize_t idx = 0;
    if (H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &names) < 0)
      fail("cannot list the attributes of '" + where + "'");
    if (names.size() > kMaxNames) fail("'" + where + "' has " + std::to_string(names.size()) + " attributes, more than a run file holds");
    return names;
  }
  std::vector<std::string> link_names(hid_t group, const std::string& where) const {
    std::vector<std::string> names;
    hsize_t idx = 0;
    if (H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_link, &names) < 0)
      fail("cannot list the members of '" + where + "'");
    if (names.size() > kMaxNames) fail("'" + where + "' has " + std::to_string(names.size()) + " members, more than a run file holds");
    return names;
  }

  enum class Kind { kString, kNumber };
  struct Value {
    Kind kind;
    std::string text;
    double number = 0.0;
  };

  // One scalar attribute; what: "attribute 'x'" or "attribute 'time' of '/snapshots/0'".
  Value attr(hid_t obj, const std::string& name, const std::string& what) const {
    H5Id a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!a.valid()) fail("cannot open " + what);
    H5Id type(H5Aget_type(a.get()), H5Tclose);
    H5Id space(H5Aget_space(a.get()), H5Sclose);
    if (!type.valid() || !space.valid()) fail("cannot read the type of " + what);
    const hssize_t npoints = H5Sget_simple_extent_npoints(space.get());
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_STRING && cls != H5T_FLOAT && cls != H5T_INTEGER)
      fail(what + " is neither a string nor a number");
    if (npoints != 1)
      fail(what + " holds " + std::to_string(npoints) + " values, expected one");
    Value v{cls == H5T_STRING ? Kind::kString : Kind::kNumber, {}, 0.0};
    if (cls != H5T_STRING) {
      if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v.number) < 0) fail("cannot read " + what);
      return v;
    }
    const htri_t vlen = H5Tis_variable_str(type.get());
    if (vlen < 0) fail("cannot read the string type of " + what);
    if (vlen > 0) {
      H5Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      char* p = nullptr;
      if (H5Aread(a.get(), mem.get(), &p) < 0) fail("cannot read " + what);
      if (p) {
        const std::size_t len = strnlen(p, kMaxTextBytes + 1);
        v.text.assign(p, std::min(len, kMaxTextBytes));
        H5free_memory(p);
        if (len > kMaxTextBytes) fail(what + " is a string of more than 64 MiB");
      }
    } else {
      const std::size_t size = H5Tget_size(type.get());
      if ((file_bytes_ > 0 && size > file_bytes_) || size > kMaxTextBytes)
        fail(what + " claims a string of " + std::to_string(size) + " bytes but the file has " +
             std::to_string(file_bytes_) + " (truncated or damaged)");
      std::string buf(size, '\0');
      if (size > 0 && H5Aread(a.get(), type.get(), buf.data()) < 0) fail("cannot read " + what);
      // Null-terminated and null-padded strings end at the first NUL;
      // space-padded ones (Fortran writers) drop the padding.
      const std::size_t nul = buf.find('\0');
      if (nul != std::string::npos) buf.resize(nul);
      if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD)
        buf.erase(buf.find_last_not_of(' ') + 1);
      v.text = std::move(buf);
    }
    return v;
  }

  // A unit: a short string ("Pa", "kg/m^3").
  std::string unit(hid_t obj, const std::string& name, const std::string& what) const {
    const Value v = attr(obj, name, what);
    if (v.kind != Kind::kString) fail(what + " is a number, expected a unit (a string)");
    if (v.text.size() > kMaxUnitBytes) fail(what + " is " + std::to_string(v.text.size()) + " bytes long, not a unit");
    return v.text;
  }

  double number_attr(hid_t obj, const std::string& name, const std::string& where) const {
    const std::string what = "attribute '" + name + "' of '" + where + "'";
    if (H5Aexists(obj, name.c_str()) <= 0) fail("missing " + what);
    Value v = attr(obj, name, what);
    if (v.kind != Kind::kNumber) fail(what + " is a string, expected a number");
    return v.number;
  }

  // A float or integer dataset read as doubles; dims receives its shape.
  std::vector<double> dataset(hid_t loc, const std::string& name, const std::string& what,
                              std::vector<hsize_t>& dims) const {
    H5Id set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.valid()) fail("'" + what + "' is not a dataset");
    H5Id type(H5Dget_type(set.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_FLOAT && cls != H5T_INTEGER)
      fail("dataset '" + what + "' is not numeric (expected float64)");
    H5Id space(H5Dget_space(set.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) fail("cannot read the shape of '" + what + "'");
    dims.assign(static_cast<std::size_t>(rank), 0);
    if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
      fail("cannot read the shape of '" + what + "'");
    // A damaged dataspace can claim any shape: count in a way that cannot
    // wrap (a wrapped count would let HDF5 write past the buffer) and refuse
    // more values than the file can hold before allocating them. Data without
    // a compression filter (what demlab writes: contiguous, or chunked with
    // only Fletcher-32) take their full size in the file; compressed chunks
    // may not, so only the absolute cap applies to them.
    constexpr hsize_t kMaxValues = hsize_t(1) << 31;  // 16 GiB of doubles
    hsize_t n = 1;
    for (hsize_t d : dims) {
      if (d != 0 && n > kMaxValues / d)
        fail("dataset '" + what + "' claims more than 2^31 values (a damaged shape?)");
      n *= d;
    }
    H5Id dcpl(H5Dget_create_plist(set.get()), H5Pclose);
    const H5D_layout_t layout = dcpl.valid() ? H5Pget_layout(dcpl.get()) : H5D_LAYOUT_ERROR;
    const std::size_t value_size = H5Tget_size(type.get());
    if (layout == H5D_LAYOUT_ERROR) fail("cannot read the storage layout of '" + what + "'");
    if (!compressed(dcpl.get()) && file_bytes_ > 0 && value_size > 0 && n > file_bytes_ / value_size)
      fail("dataset '" + what + "' claims " + std::to_string(n) + " values of " + std::to_string(value_size) +
           " bytes but the file has " + std::to_string(file_bytes_) + " bytes (truncated or damaged)");
    std::vector<double> out(n);
    if (n > 0 &&
        H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail("cannot read dataset '" + what + "'");
    return out;
  }

 private:
  // A filter other than Fletcher-32 (deflate, szip, a plugin's): the data
  // may take fewer bytes than its values. Unknown when the filters cannot be
  // read, which counts as compressed (only the absolute cap then applies).
  static bool compressed(hid_t dcpl) {
    const int nf = H5Pget_nfilters(dcpl);
    if (nf < 0) return true;
    for (int i = 0; i < nf; ++i) {
      unsigned flags = 0, config = 0;
      std::size_t nelmts = 0;
      if (H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &nelmts, nullptr, 0, nullptr, &config) !=
          H5Z_FILTER_FLETCHER32)
        return true;
    }
    return false;
  }

  static herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* data) {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(name);
      return 0;
    } catch (...) {
      return -1;  // never let an exception cross HDF5's C frames
    }
  }
  static herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* data) {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(name);
      return 0;
    } catch (...) {
      return -1;
    }
  }

  std::string path_;
  hsize_t file_bytes_ = 0;
};

std::vector<std::string> split_order(const std::string& joined) {
  std::vector<std::string> names;
  const char sep = joined.find('\n') != std::string::npos ? '\n' : ',';
  std::size_t start = 0;
  while (start <= joined.size()) {
    std::size_t end = joined.find(sep, start);
    if (end == std::string::npos) end = joined.size();
    std::string name = joined.substr(start, end - start);
    if (sep == ',') {  // hand-written lists may have spaces after commas
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t\r") + 1);
    }
    if (!name.empty()) names.push_back(std::move(name));
    start = end + 1;
  }
  return names;
}

// /units: one string attribute per numeric root attribute (absent in files
// written before units were stored).
void read_units(const Reader& rd, hid_t file, RunRecord& run) {
  if (H5Lexists(file, kUnitsGroup, H5P_DEFAULT) <= 0) return;
  if (!is_group(file, kUnitsGroup)) rd.fail("'/units' is not a group");
  H5Id g(H5Gopen2(file, kUnitsGroup, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) rd.fail("cannot open group '/units'");
  for (const auto& name : rd.attr_names(g.get(), "/units")) {
    if (!run.number.count(name)) rd.fail("'/units' gives a unit for '" + name + "', which is no numeric root attribute");
    run.attr_units[name] = rd.unit(g.get(), name, "attribute '" + name + "' of '/units'");
  }
}

void read_series(const Reader& rd, hid_t file, RunRecord& run, bool has_order,
                 const std::string& order_text) {
  std::vector<std::string> stored;
  if (H5Lexists(file, "series", H5P_DEFAULT) > 0) {
    if (!is_group(file, "series")) rd.fail("'/series' is not a group");
    H5Id g(H5Gopen2(file, "series", H5P_DEFAULT), H5Gclose);
    if (!g.valid()) rd.fail("cannot open group '/series'");
    stored = rd.link_names(g.get(), "/series");
    std::string first;
    for (const auto& name : stored) {
      std::vector<hsize_t> dims;
      auto values = rd.dataset(g.get(), name, "/series/" + name, dims);
      if (dims.size() != 1)
        rd.fail("series '" + name + "' has rank " + std::to_string(dims.size()) +
                ", expected a 1-D dataset");
      if (!first.empty() && values.size() != run.series.at(first).size())
        rd.fail("series '" + name + "' has " + std::to_string(values.size()) + " rows but '" +
                first + "' has " + std::to_string(run.series.at(first).size()) +
                " (all series must be of one length)");
      if (first.empty()) first = name;
      run.series.emplace(name, std::move(values));
      H5Id obj(H5Oopen(g.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
      if (!obj.valid()) rd.fail("cannot open '/series/" + name + "'");
      if (H5Aexists(obj.get(), kUnitsAttr) > 0)
        run.series_units[name] = rd.unit(obj.get(), kUnitsAttr, "attribute 'units' of '/series/" + name + "'");
    }
  }
  std::set<std::string> listed;
  if (has_order) {
    for (auto& name : split_order(order_text)) {
      if (!run.series.count(name))
        rd.fail("series_order lists '" + name + "' but there is no dataset '/series/" + name + "'");
      if (listed.insert(name).second) run.series_order.push_back(name);
    }
  }
  for (const auto& name : stored)  // name order (H5_INDEX_NAME)
    if (!listed.count(name)) run.series_order.push_back(name);
}

bool parse_index(const std::string& s, long& out) {
  if (s.empty()) return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && out >= 0;
}

// /snapshots/<k>/broken: four columns of one length, each value a whole
// number, checked against the snapshot (rows, modes, steps) before use.
void read_broken(const Reader& rd, hid_t snap, const std::string& where, Snapshot& s) {
  const std::string at = where + "/broken";
  if (!is_group(snap, "broken")) rd.fail("'" + at + "' is not a group");
  H5Id g(H5Gopen2(snap, "broken", H5P_DEFAULT), H5Gclose);
  if (!g.valid()) rd.fail("cannot open group '" + at + "'");
  bool first = true;
  for (const auto& [name, member] : kBrokenColumns) {
    const std::string what = at + "/" + name;
    if (H5Lexists(g.get(), name, H5P_DEFAULT) <= 0) rd.fail("missing dataset '" + what + "'");
    std::vector<hsize_t> dims;
    const std::vector<double> col = rd.dataset(g.get(), name, what, dims);
    if (dims.size() != 1) rd.fail("'" + what + "' must be 1-D");
    if (first) s.broken.assign(col.size(), SnapshotBond{});
    first = false;
    if (col.size() != s.broken.size())
      rd.fail("'" + what + "' has " + std::to_string(col.size()) + " values but '" + at + "/i' has " +
              std::to_string(s.broken.size()) + " (one per broken bond)");
    for (std::size_t k = 0; k < col.size(); ++k) {
      const double v = col[k];
      if (!(std::fabs(v) <= 9007199254740992.0 && std::floor(v) == v))
        rd.fail("'" + what + "' value " + std::to_string(k) + " is " + std::to_string(v) + ", expected a whole number");
      s.broken[k].*member = static_cast<int64_t>(v);
    }
  }
  if (const std::string bad = broken_problem(s); !bad.empty()) rd.fail("'" + at + "': " + bad);
}

void read_snapshots(const Reader& rd, hid_t file, RunRecord& run) {
  if (H5Lexists(file, "snapshots", H5P_DEFAULT) <= 0) return;
  if (!is_group(file, "snapshots")) rd.fail("'/snapshots' is not a group");
  H5Id snaps(H5Gopen2(file, "snapshots", H5P_DEFAULT), H5Gclose);
  if (!snaps.valid()) rd.fail("cannot open group '/snapshots'");

  std::vector<std::pair<long, std::string>> keys;
  for (auto& name : rd.link_names(snaps.get(), "/snapshots")) {
    long k = 0;
    if (!parse_index(name, k))
      rd.fail("'/snapshots/" + name + "': snapshot names must be 0, 1, 2, ...");
    keys.emplace_back(k, name);
  }
  std::sort(keys.begin(), keys.end());  // numeric, not name order ("10" after "9")

  for (const auto& [k, name] : keys) {
    const std::string where = "/snapshots/" + name;
    if (!is_group(snaps.get(), name)) rd.fail("'" + where + "' is not a group");
    H5Id g(H5Gopen2(snaps.get(), name.c_str(), H5P_DEFAULT), H5Gclose);
    Snapshot s;
    s.time = rd.number_attr(g.get(), "time", where);
    const double step = rd.number_attr(g.get(), "step", where);
    if (!(step >= 0.0 && step <= 9007199254740992.0 && std::floor(step) == step))
      rd.fail("attribute 'step' of '" + where + "' is " + std::to_string(step) + ", expected a whole number >= 0");
    s.step = static_cast<long>(step);

    std::vector<hsize_t> xd, rdims;
    if (H5Lexists(g.get(), "x", H5P_DEFAULT) <= 0) rd.fail("missing dataset '" + where + "/x'");
    if (H5Lexists(g.get(), "r", H5P_DEFAULT) <= 0) rd.fail("missing dataset '" + where + "/r'");
    s.x = rd.dataset(g.get(), "x", where + "/x", xd);
    s.r = rd.dataset(g.get(), "r", where + "/r", rdims);
    if (xd.size() != 2 || (xd[1] != 2 && xd[1] != 3))
      rd.fail("'" + where + "/x' must be N×2 or N×3");
    s.dim = static_cast<int>(xd[1]);
    if (H5Aexists(g.get(), "dim") > 0 && rd.number_attr(g.get(), "dim", where) != s.dim)
      rd.fail("'" + where + "': attribute dim disagrees with the shape of x");
    const hsize_t n = xd[0];
    if (rdims.size() != 1 || rdims[0] != n)
      rd.fail("'" + where + "/r' must be 1-D with " + std::to_string(n) + " values (one per row of x)");
    if (H5Lexists(g.get(), "v", H5P_DEFAULT) > 0) {
      std::vector<hsize_t> vd;
      s.v = rd.dataset(g.get(), "v", where + "/v", vd);
      if (vd != xd) rd.fail("'" + where + "/v' must have the shape of x");
    }
    if (H5Lexists(g.get(), "fields", H5P_DEFAULT) > 0) {
      if (!is_group(g.get(), "fields")) rd.fail("'" + where + "/fields' is not a group");
      H5Id fg(H5Gopen2(g.get(), "fields", H5P_DEFAULT), H5Gclose);
      for (const auto& fname : rd.link_names(fg.get(), where + "/fields")) {
        std::vector<hsize_t> fd;
        const std::string what = where + "/fields/" + fname;
        auto values = rd.dataset(fg.get(), fname, what, fd);
        if (fd.size() != 1 || fd[0] != n)
          rd.fail("'" + what + "' must be 1-D with " + std::to_string(n) + " values");
        s.fields.emplace(fname, std::move(values));
      }
    }
    if (H5Lexists(g.get(), "broken", H5P_DEFAULT) > 0) read_broken(rd, g.get(), where, s);
    run.snapshots.push_back(std::move(s));
  }
}

}  // namespace

// ---------------------------------------------------------------- RunRecord

const std::vector<double>& RunRecord::column(const std::string& name) const {
  auto it = series.find(name);
  if (it == series.end()) {
    std::string known;
    for (const auto& n : series_order) known += (known.empty() ? "" : ", ") + n;
    input_error("run file '", source.empty() ? "<in memory>" : source, "': no series '", name,
                "' (has: ", known.empty() ? "none" : known, ")");
  }
  return it->second;
}

double RunRecord::number_attr(const std::string& key) const {
  auto it = number.find(key);
  if (it == number.end())
    input_error("run file '", source.empty() ? "<in memory>" : source,
                "': no numeric attribute '", key, "'");
  return it->second;
}

const std::string& RunRecord::text_attr(const std::string& key) const {
  auto it = text.find(key);
  if (it == text.end())
    input_error("run file '", source.empty() ? "<in memory>" : source, "': no text attribute '",
                key, "'");
  return it->second;
}

void RunRecord::set_param(const std::string& key, double value, const std::string& unit) {
  const std::string name = kParamPrefix + key;
  text.erase(name);
  number[name] = value;
  if (!unit.empty()) attr_units[name] = unit;
}

void RunRecord::set_meta(const std::string& key, double value, const std::string& unit) {
  const std::string name = kMetaPrefix + key;
  text.erase(name);
  number[name] = value;
  if (!unit.empty()) attr_units[name] = unit;
}

std::string RunRecord::series_unit(const std::string& name) const {
  if (auto it = series_units.find(name); it != series_units.end()) return it->second;
  return standard_unit(kStandardSeriesUnits, name);
}

std::string RunRecord::attr_unit(const std::string& name) const {
  if (auto it = attr_units.find(name); it != attr_units.end()) return it->second;
  return standard_unit(kStandardAttrUnits, name);
}

void RunRecord::set_setting(const std::string& name, const std::string& value) {
  number.erase(kSetPrefix + name);
  text[kSetPrefix + name] = value;
}

void RunRecord::set_text(const std::string& key, const std::string& value) {
  const std::string name = kTextPrefix + key;
  number.erase(name);
  text[name] = value;
}

double RunRecord::param(const std::string& key) const {
  auto it = number.find(kParamPrefix + key);
  if (it == number.end())
    input_error("run file '", source.empty() ? "<in memory>" : source, "': no micro parameter '", key, "' (attribute '",
                kParamPrefix, key, "')");
  return it->second;
}

double RunRecord::meta(const std::string& key) const {
  auto it = number.find(kMetaPrefix + key);
  if (it == number.end())
    input_error("run file '", source.empty() ? "<in memory>" : source, "': no numeric attribute '", kMetaPrefix, key,
                "'");
  return it->second;
}

const std::string& RunRecord::text_value(const std::string& key) const {
  const std::string* t = find_text(key);
  if (!t)
    input_error("run file '", source.empty() ? "<in memory>" : source, "': no text attribute '", kTextPrefix, key, "'");
  return *t;
}

double RunRecord::meta_or_nan(const std::string& key) const {
  auto it = number.find(kMetaPrefix + key);
  return it == number.end() ? kNaN : it->second;
}

const std::string* RunRecord::find_text(const std::string& key) const {
  auto it = text.find(kTextPrefix + key);
  return it == text.end() ? nullptr : &it->second;
}

namespace {
template <class Map>
Map family(const Map& all, const std::string& prefix) {
  Map out;
  for (auto it = all.lower_bound(prefix); it != all.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it)
    if (it->first.size() > prefix.size()) out.emplace(it->first.substr(prefix.size()), it->second);
  return out;
}
}  // namespace

std::map<std::string, double> RunRecord::params() const { return family(number, kParamPrefix); }
std::map<std::string, std::string> RunRecord::settings() const { return family(text, kSetPrefix); }
std::map<std::string, double> RunRecord::metas() const { return family(number, kMetaPrefix); }
std::map<std::string, std::string> RunRecord::texts() const { return family(text, kTextPrefix); }

std::size_t RunRecord::rows() const {
  std::size_t n = 0;
  for (const auto& [name, col] : series) n = std::max(n, col.size());
  return n;
}

void RunRecord::add_row(const std::vector<std::pair<std::string, double>>& row) {
  // Check first, so that a bad row leaves the record as it was.
  std::set<std::string> names;
  for (const auto& [name, value] : row)
    if (!names.insert(name).second) input_error("add_row: column '", name, "' given twice");
  const std::size_t n = rows();
  for (const auto& [name, value] : row) {
    auto it = series.find(name);
    if (it == series.end()) {
      if (std::find(series_order.begin(), series_order.end(), name) == series_order.end())
        series_order.push_back(name);
      it = series.emplace(name, std::vector<double>(n, kNaN)).first;
    }
    it->second.resize(n, kNaN);
    it->second.push_back(value);
  }
  for (auto& [name, col] : series) col.resize(n + 1, kNaN);
}

void RunRecord::add_row(const std::map<std::string, double>& row) {
  add_row(std::vector<std::pair<std::string, double>>(row.begin(), row.end()));
}

// ---------------------------------------------------------------- files

void skip_hdf5_exit_cleanup() { H5dont_atexit(); }

void write_run_file(const std::string& path, const RunRecord& run) {
  QuietHdf5 quiet;
  const std::vector<std::string> order = validate_record(path, run);

  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec))
    input_error("run file '", path, "': cannot write: directory '", dir.string(),
                "' does not exist");

  const std::string tmp = path + ".tmp";
  try {
    write_hdf5(tmp, path, run, order);
    fsync_path(tmp, false);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    input_error("run file '", path, "': cannot rename '", tmp, "' onto it: ", std::strerror(err));
  }
  fsync_path(dir.empty() ? std::string(".") : dir.string(), true);
}

RunRecord read_run_file(const std::string& path) {
  QuietHdf5 quiet;
  Reader rd(path);
  std::error_code ec;
  if (!fs::exists(path, ec)) input_error("run file '", path, "': no such file");
  if (fs::is_directory(path, ec))
    input_error("run file '", path, "': is a directory, expected an HDF5 file");
  const auto bytes = fs::file_size(path, ec);
  rd.set_file_bytes(ec ? 0 : static_cast<hsize_t>(bytes));
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    input_error("run file '", path, "': cannot open: ", std::strerror(errno));
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    input_error("damaged run file '", path, "': not an HDF5 file (no HDF5 signature)");
  }
  H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) rd.fail("an HDF5 file that cannot be opened (truncated or corrupt?)");

  RunRecord run;
  run.source = path;
  bool has_order = false;
  std::string order_text, digest;
  for (const auto& name : rd.attr_names(file.get(), "/")) {
    const auto v = rd.attr(file.get(), name, "attribute '" + name + "'");
    if (name == kSeriesOrderAttr) {
      if (v.kind != Reader::Kind::kString) rd.fail("attribute 'series_order' is not a string");
      has_order = true;
      order_text = v.text;
    } else if (name == kDigestAttr) {
      if (v.kind != Reader::Kind::kString) rd.fail("attribute 'content_digest' is not a string");
      digest = v.text;
    } else if (v.kind == Reader::Kind::kString) {
      run.text[name] = v.text;
    } else {
      run.number[name] = v.number;
    }
  }
  auto status = run.text.find("status");
  if (status == run.text.end())
    rd.fail("no 'status' attribute: not a demlab run file, or one whose writer never finished");
  if (status->second != "complete" && status->second != "incomplete")
    rd.fail("status '" + status->second + "', expected \"complete\" or \"incomplete\"");

  read_units(rd, file.get(), run);
  read_series(rd, file.get(), run, has_order, order_text);
  read_snapshots(rd, file.get(), run);
  if (const std::string bad = value_problem(run); !bad.empty()) rd.fail(bad);
  // Files written before the digest existed have none and are read as they are.
  if (!digest.empty() && digest != content_digest(run, run.series_order))
    rd.fail("the content read does not match the file's content_digest (" + digest +
            "): a changed byte that HDF5's checksums do not cover");
  if (file.close() < 0) rd.fail("closing the file failed");
  return run;
}

bool reproducible_time() {
  const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
  return epoch && *epoch;
}

std::string creation_time() {
  std::time_t when = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch && *epoch) {
    long long seconds = 0;
    const char* end = epoch + std::strlen(epoch);
    const auto [ptr, ec] = std::from_chars(epoch, end, seconds);
    if (ec != std::errc() || ptr != end || seconds < 0)
      input_error("SOURCE_DATE_EPOCH = '", epoch, "', expected a whole number of seconds since 1970-01-01 UTC");
    when = static_cast<std::time_t>(seconds);
  }
  std::tm utc{};
  gmtime_r(&when, &utc);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

void stamp_provenance(RunRecord& run) {
  run.text["program_version"] = kVersion;
  run.text["git_revision"] = kGitRevision;
  run.text["created"] = creation_time();
}

}  // namespace demlab
