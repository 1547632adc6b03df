#pragma once
// Checkpoint files: the complete state of a run at a step boundary, written
// so that a restart continues bit for bit (cli/cmd_run.cpp, lua/journal.hpp).
//
// This file owns the byte format and the engine's part of it:
//   - ByteWriter / ByteReader: raw little-endian values, doubles bit for bit
//     (a restart must not round anything); every read is bounds-checked and
//     a short file throws CheckpointError("truncated ...") instead of
//     reading past the end;
//   - the simulation's state is written and read through the archives of
//     engine/io/archive.hpp by Simulation<D>::serialize
//     (engine/sim/simulation_state.cpp), one member list per part:
//     everything that decides later steps — particles with orientations and
//     derived masses, the law slots with their contact lists in list order
//     and their flat history (bonds and their reference state), walls and
//     their activity, clamp groups, the Verlet bookkeeping (positions at the
//     last build, max displacement²) so the list is rebuilt at the same step,
//     Δt and its mode, time, step count, energy, stats, the record of broken
//     bonds, the sort state and the probes (engine/probes).
//     Scratch buffers rebuilt every step are not stored;
//   - the run record (series, attributes, snapshots);
//   - write_file_atomic: tmp file in the same folder, fsync, rename, fsync
//     of the folder, so a crash leaves the old checkpoint or the new one,
//     never half of one.
// A file ends with an FNV-1a 64 checksum of everything before it, so damage
// anywhere is found before any of it is used.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/io/run_file.hpp"

namespace demlab {

// A damaged, truncated or mismatched checkpoint.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

uint64_t fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull);
inline uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ull) { return fnv1a(s.data(), s.size(), h); }

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const size_t at = buf_.size();
    buf_.resize(at + sizeof(T));
    std::memcpy(buf_.data() + at, &v, sizeof(T));
  }
  void str(const std::string& s) {
    put<uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  void bytes(const void* p, size_t n) {
    const size_t at = buf_.size();
    buf_.resize(at + n);
    if (n) std::memcpy(buf_.data() + at, p, n);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  // A section: a tag (checked on reading) then its byte length.
  size_t begin(uint32_t tag) {
    put(tag);
    put<uint64_t>(0);
    return buf_.size();
  }
  void end(size_t start) {
    const uint64_t n = buf_.size() - start;
    std::memcpy(buf_.data() + start - sizeof(uint64_t), &n, sizeof n);
  }
  void reserve_more(size_t n) { buf_.reserve(buf_.size() + n); }
  std::vector<uint8_t>& buffer() { return buf_; }
  size_t size() const { return buf_.size(); }

 private:
  std::vector<uint8_t> buf_;
};

class ByteReader {
 public:
  // what: named in every error ("checkpoint 'run.ckpt'")
  ByteReader(const uint8_t* data, size_t n, std::string what) : p_(data), end_(data + n), what_(std::move(what)) {}

  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), "a value");
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  std::string str() {
    const uint64_t n = get<uint64_t>();
    need(n, "a string");
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  template <class T>
  std::vector<T> vec() {
    const uint64_t n = get<uint64_t>();
    if (n > remaining() / sizeof(T)) fail(cat_size("an array of ", n, " elements"));
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), p_, n * sizeof(T));
    p_ += n * sizeof(T);
    return v;
  }
  const uint8_t* take(size_t n) {
    need(n, "a block");
    const uint8_t* at = p_;
    p_ += n;
    return at;
  }
  // Enters a section written by ByteWriter::begin; returns its end.
  const uint8_t* begin(uint32_t tag, const char* name) {
    const uint32_t t = get<uint32_t>();
    if (t != tag) fail(std::string("section '") + name + "' expected, found another tag");
    const uint64_t n = get<uint64_t>();
    need(n, name);
    return p_ + n;
  }
  void end(const uint8_t* at, const char* name) {
    if (p_ != at) fail(std::string("section '") + name + "' has an unexpected length");
  }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  const uint8_t* pos() const { return p_; }
  const std::string& what() const { return what_; }
  [[noreturn]] void fail(const std::string& why) const { throw CheckpointError(what_ + ": " + why); }

 private:
  static std::string cat_size(const char* a, uint64_t n, const char* b) { return a + std::to_string(n) + b; }
  void need(uint64_t n, const char* what) const {
    if (n > remaining()) fail(std::string("truncated (") + what + " runs past the end of the file)");
  }
  const uint8_t* p_;
  const uint8_t* end_;
  std::string what_;
};

class Archive;
void serialize_record(Archive& ar, RunRecord& r);  // the run record's one member list
void save_record(ByteWriter& w, const RunRecord& r);
RunRecord load_record(ByteReader& r);

// zlib deflate (level 1: checkpoints are written often; the journal shrinks
// about tenfold) and its inverse; inflate throws CheckpointError naming `what`.
std::vector<uint8_t> deflate_bytes(const uint8_t* data, size_t n);
std::vector<uint8_t> inflate_bytes(const uint8_t* data, size_t n, size_t raw_size, const std::string& what);

// tmp in the same folder, fsync, rename over path, fsync the folder. Throws
// InputError naming the path on any failure (and removes the tmp file).
void write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes);
// The whole file; throws CheckpointError naming it when it cannot be read.
std::vector<uint8_t> read_whole_file(const std::string& path, const std::string& what);

}  // namespace demlab
