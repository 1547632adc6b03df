#include "engine/io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "engine/core/error.hpp"
#include "engine/io/archive.hpp"

namespace demlab {

uint64_t fnv1a(const void* data, size_t n, uint64_t h) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t k = 0; k < n; ++k) {
    h ^= p[k];
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

constexpr uint32_t tag(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
         uint32_t(uint8_t(s[3])) << 24;
}

}  // namespace

// --- the run record ---

// The run record as one member list, for saving and loading alike.
void serialize_record(Archive& ar, RunRecord& rec) {
  ar.begin_section(tag("RECD"), "run record");
  string_map(ar, "text", rec.text, [&](std::string& v) { ar.text(v); });
  string_map(ar, "number", rec.number, [&](double& v) { ar.raw(&v, sizeof v); });
  {
    Archive::Name n(ar, "series_order");
    const uint64_t k = ar.count(rec.series_order.size(), sizeof(uint64_t));
    if (ar.loading()) rec.series_order.assign(k, std::string());
    for (std::string& name : rec.series_order) ar.text(name);
  }
  string_map(ar, "series", rec.series, [&](std::vector<double>& v) { ar.array("values", v); });
  string_map(ar, "series_units", rec.series_units, [&](std::string& v) { ar.text(v); });
  string_map(ar, "attr_units", rec.attr_units, [&](std::string& v) { ar.text(v); });
  Archive::Name n(ar, "snapshots");
  const uint64_t k = ar.count(rec.snapshots.size(), sizeof(int32_t) + sizeof(int64_t) + 6 * sizeof(uint64_t));
  if (ar.loading()) rec.snapshots.assign(k, Snapshot{});
  for (Snapshot& s : rec.snapshots) {
    ar.value_as<int32_t>("dim", s.dim), ar.value_as<int64_t>("step", s.step), ar.value("time", s.time);
    ar.array("x", s.x), ar.array("r", s.r), ar.array("v", s.v);
    string_map(ar, "fields", s.fields, [&](std::vector<double>& v) { ar.array("values", v); });
    ar.array("broken", s.broken);
  }
  ar.end_section("run record");
}

void save_record(ByteWriter& w, const RunRecord& rec) {
  ArchiveWriter ar(w);
  serialize_record(ar, const_cast<RunRecord&>(rec));  // the writer only reads it
}

RunRecord load_record(ByteReader& r) {
  RunRecord rec;
  ArchiveReader ar(r);
  serialize_record(ar, rec);
  return rec;
}

// --- files ---

std::vector<uint8_t> deflate_bytes(const uint8_t* data, size_t n) {
  uLongf size = compressBound(n);
  std::vector<uint8_t> out(size);
  if (compress2(out.data(), &size, data, n, 1) != Z_OK) throw std::runtime_error("checkpoint: deflate failed");
  out.resize(size);
  return out;
}

std::vector<uint8_t> inflate_bytes(const uint8_t* data, size_t n, size_t raw_size, const std::string& what) {
  if (raw_size > (size_t(1) << 40)) throw CheckpointError(what + ": damaged (an impossible size)");
  std::vector<uint8_t> out(raw_size);
  uLongf size = raw_size;
  if (uncompress(out.data(), &size, data, n) != Z_OK || size != raw_size)
    throw CheckpointError(what + ": damaged (its compressed content does not inflate)");
  return out;
}

void write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  namespace fs = std::filesystem;
  const fs::path target = fs::absolute(path);
  const std::string tmp = target.string() + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) input_error("checkpoint '", path, "': cannot create '", tmp, "': ", std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t k = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      input_error("checkpoint '", path, "': write failed: ", std::strerror(e));
    }
    done += static_cast<size_t>(k);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    input_error("checkpoint '", path, "': fsync failed: ", std::strerror(e));
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    input_error("checkpoint '", path, "': rename failed: ", std::strerror(e));
  }
  const int dfd = ::open(target.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {  // the rename itself made durable
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::vector<uint8_t> read_whole_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(what + ": cannot open it (missing or unreadable)");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError(what + ": read error");
  return bytes;
}

}  // namespace demlab
