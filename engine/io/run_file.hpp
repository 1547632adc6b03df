#pragma once
// The HDF5 run file: the one artefact a protocol run leaves, read by the
// report, calibration and regression stages. docs/run-file.md is this
// layout for readers. Layout (all SI units):
//
//   /                       attributes (see below)
//   /series/<name>          1-D float64 datasets, all of one length (one row per record),
//                           each with a string attribute "units"
//   /units                  one string attribute per numeric root attribute: its unit
//   /snapshots/<k>/         optional particle snapshots: x (N×D), r (N), v (N×D),
//                           attributes step, time; broken/{i,j,mode,step} (M each)
//                           the bonds broken by then
//
// Root attributes, strings unless noted:
//   status            "complete" or "incomplete" (a failed or interrupted run)
//   error             the message that ended an incomplete run ("" otherwise)
//   program_version, git_revision, created (ISO-8601 UTC)
//   protocol          protocol name, protocol_source (the Lua text run)
//   test              "compression", "tension" or "" (what the report extracts)
//   material, law     material name and contact-law name
//   dim (double)      2 or 3
//   seed (double)     the random seed
//   param.<key>       (double) every micro parameter of the law, e.g. param.knc
//   meta.<key>        (double) anything else numeric the protocol stores
//                     (mean_radius, density, porosity, thickness, velocity, dt, ...)
//   text.<key>        (string) anything else textual
//
// Sign convention: stresses and strains are signed, tension positive,
// compression negative. Standard series names (protocols may add more):
//   time, strain_axial, strain_lateral, stress_axial, bonds_intact,
//   broken_tension, broken_shear, e_kinetic, e_elastic, e_dissipated,
//   e_external, unbalanced
//
// Writing goes to "<path>.tmp" and is renamed onto <path> only when the file
// is complete and closed, so a crash never leaves a file that looks finished.
//
// Integrity (docs/run-file.md "Integrity"): the 1.10 file format (checksummed
// superblock and object headers), links and attributes kept in the object
// headers, Fletcher-32 on every non-empty dataset (chunked), and a root
// attribute content_digest ("fnv1a64:<16 hex digits>") over the record's
// content. read_run_file checks all of them (the digest when present: files
// written before it are read without), and every size, count and value range
// before use; any failure is an InputError "damaged run file 'PATH': what".
//
// Storage details (what read_run_file accepts; other writers such as h5py may
// produce the same):
//   - text attributes are variable-length UTF-8 strings (fixed-length strings
//     are read too); numbers are float64 scalars (any integer or float scalar
//     is read as a double);
//   - "series_order" (string, newline-joined names) keeps the column order;
//     it is not exposed in RunRecord::text. Without it, series are read in
//     name order;
//   - /snapshots/<k>: k = 0, 1, ... (read in numeric order); x and v are
//     N×dim datasets (v may be absent), r is N; per-particle scalar fields
//     are /snapshots/<k>/fields/<name> (N); attributes step (int64), time,
//     dim (float64);
//   - /snapshots/<k>/broken (absent when no bond had broken): four 1-D
//     float64 datasets of one length M, row m one failed bond: i and j the
//     rows of its two particles in this snapshot (0 <= i, j < N, i != j),
//     mode 0 (tension, R_n) or 1 (shear, R_T), step the step count after the
//     step it failed in (<= the snapshot's step).
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace demlab {

// A bond that failed by the time of a snapshot, by the snapshot's rows.
// Four 64-bit members, no padding: checkpoints store the array raw.
struct SnapshotBond {
  int64_t i, j;  // rows of the two particles in the snapshot
  int64_t mode;  // 0 tension (R_n), 1 shear (R_T)
  int64_t step;  // step count after the step it failed in
};

struct Snapshot {
  int dim = 3;
  long step = 0;
  double time = 0.0;
  std::vector<double> x;  // N×dim, row-major
  std::vector<double> r;  // N
  std::vector<double> v;  // N×dim
  std::map<std::string, std::vector<double>> fields;  // optional per-particle scalars
  std::vector<SnapshotBond> broken;                   // in the order they failed
};

struct RunRecord {
  std::map<std::string, std::string> text;   // root string attributes
  std::map<std::string, double> number;      // root numeric attributes
  std::vector<std::string> series_order;     // column order as recorded
  std::map<std::string, std::vector<double>> series;
  std::vector<Snapshot> snapshots;

  bool complete() const {
    auto it = text.find("status");
    return it != text.end() && it->second == "complete";
  }
  // Throws InputError naming the run file and the series when absent.
  const std::vector<double>& column(const std::string& name) const;
  bool has_series(const std::string& name) const { return series.count(name) != 0; }
  // Root attributes by their full name; throw InputError naming the run file
  // and the name when absent (e.g. number_attr("dim"), text_attr("law")).
  double number_attr(const std::string& key) const;
  const std::string& text_attr(const std::string& key) const;

  // The three families of root attributes. Their spelling in the file
  // ("param.<key>", "meta.<key>", "text.<key>") belongs to this module alone:
  // every other part of demlab passes the bare key.
  //   param: a micro parameter of the contact law (param("knc"))
  //   meta:  any other number a protocol or demlab stores (meta("dt"));
  //          a boolean is stored as 0 or 1
  //   text:  any other string (text_value("shape"))
  // unit: SI, as units() documents; "" leaves the unit undeclared (or as it was).
  void set_param(const std::string& key, double value, const std::string& unit = "");
  void set_meta(const std::string& key, double value, const std::string& unit = "");
  void set_text(const std::string& key, const std::string& value);
  // Throw InputError naming the run file and the key when absent.
  double param(const std::string& key) const;
  double meta(const std::string& key) const;
  const std::string& text_value(const std::string& key) const;
  // NaN / nullptr when absent.
  double meta_or_nan(const std::string& key) const;
  const std::string* find_text(const std::string& key) const;
  // The --set values the run was given ("set.<name>", as typed).
  void set_setting(const std::string& name, const std::string& value);
  std::map<std::string, std::string> settings() const;
  // Each family with its keys bare.
  std::map<std::string, double> params() const;
  std::map<std::string, double> metas() const;
  std::map<std::string, std::string> texts() const;

  // Units, SI, spelled as in docs/run-file.md: "s", "m", "m/s", "Pa", "N",
  // "J", "K", "kg/m^3", "N/m", "N/m^2", and "1" for a pure number; "" is a
  // unit nobody declared. What the protocol declares (demlab.units,
  // demlab.meta's third argument, a law's schema for its parameters), keyed
  // by series name and by root attribute name ("param.knc", "dim"). The
  // standard series and the attributes demlab itself writes have theirs in
  // the module's table; series_unit/attr_unit give the declared unit, else
  // the table's, else "".
  std::map<std::string, std::string> series_units;
  std::map<std::string, std::string> attr_units;
  std::string series_unit(const std::string& name) const;
  std::string attr_unit(const std::string& name) const;

  // Appends one record (one row) to the series, for protocols that sample as
  // they go. Columns keep the order in which they first appear. A name not
  // seen before becomes a new column, back-filled with NaN for earlier rows;
  // a known column absent from this row gets NaN. So all series keep one
  // length, and a sample a protocol did not take reads as NaN, not as 0.
  void add_row(const std::vector<std::pair<std::string, double>>& row);
  // add_row({{"time", t}, {"stress_axial", s}}) picks this one, in the order written.
  void add_row(std::initializer_list<std::pair<std::string, double>> row) {
    add_row(std::vector<std::pair<std::string, double>>(row));
  }
  // Same, for callers that hold a map (Lua tables): new columns of this row
  // are appended in name order.
  void add_row(const std::map<std::string, double>& row);
  // Number of rows: the common length of the series (0 when there are none).
  std::size_t rows() const;

  std::string source;  // path it was read from, for messages
};

// Atomic write (tmp + rename). Throws InputError naming the path when the
// record is malformed (series of unequal length, a series_order entry without
// its series, a name with '/' or a newline, a key both text and number,
// snapshot arrays of the wrong size) or the file cannot be written; on any
// failure neither <path> nor <path>.tmp is left behind.
void write_run_file(const std::string& path, const RunRecord& run);
// Throws InputError naming the file when it is unreadable, not a run file, or malformed.
RunRecord read_run_file(const std::string& path);

// A program calls this first, before any other HDF5 use: it turns off
// HDF5's clean-up at exit. After libhdf5 1.10 fails to close a damaged file
// (a flipped checksummed byte: the open succeeds, a later read fails), that
// clean-up loops over the internal state the failed close left behind (no
// identifier is left open: H5Fget_obj_count is 0) and prints "HDF5: infinite
// loop closing library" and a line of interface names under demlab's own
// error message. Every file demlab opens is closed by its owner before the
// program ends, so the clean-up has nothing to flush.
void skip_hdf5_exit_cleanup();

// Sets program_version and git_revision (from the build) and created
// (creation_time()) in run.text, so every run file says what made it and when.
void stamp_provenance(RunRecord& run);

// Reproducibility: the writer leaves no time in a file but the "created"
// attribute (HDF5's object timestamps are switched off), so the same
// protocol, material, seed and program give byte-identical run files when
// the clock is pinned. The standard way to pin it is the environment variable
// SOURCE_DATE_EPOCH (https://reproducible-builds.org/specs/source-date-epoch/):
// when set, "created" is that instant instead of now, and writers leave out
// what they measured on the clock (meta.wall_time of demlab run).
//
// now, or SOURCE_DATE_EPOCH, as ISO-8601 UTC; throws InputError when
// SOURCE_DATE_EPOCH is set but not a whole number of seconds.
std::string creation_time();
// SOURCE_DATE_EPOCH is set (and non-empty).
bool reproducible_time();

}  // namespace demlab
