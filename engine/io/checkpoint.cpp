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

void save_record(ByteWriter& w, const RunRecord& rec) {
  const size_t sec = w.begin(tag("RECD"));
  w.put<uint64_t>(rec.text.size());
  for (const auto& [k, v] : rec.text) w.str(k), w.str(v);
  w.put<uint64_t>(rec.number.size());
  for (const auto& [k, v] : rec.number) w.str(k), w.put(v);
  w.put<uint64_t>(rec.series_order.size());
  for (const std::string& k : rec.series_order) w.str(k);
  w.put<uint64_t>(rec.series.size());
  for (const auto& [k, v] : rec.series) w.str(k), w.vec(v);
  w.put<uint64_t>(rec.snapshots.size());
  for (const Snapshot& s : rec.snapshots) {
    w.put<int32_t>(s.dim), w.put<int64_t>(s.step), w.put(s.time);
    w.vec(s.x), w.vec(s.r), w.vec(s.v);
    w.put<uint64_t>(s.fields.size());
    for (const auto& [k, v] : s.fields) w.str(k), w.vec(v);
  }
  w.end(sec);
}

RunRecord load_record(ByteReader& r) {
  const uint8_t* sec = r.begin(tag("RECD"), "run record");
  RunRecord rec;
  for (uint64_t k = 0, n = r.get<uint64_t>(); k < n; ++k) {
    std::string key = r.str();
    rec.text[key] = r.str();
  }
  for (uint64_t k = 0, n = r.get<uint64_t>(); k < n; ++k) {
    std::string key = r.str();
    rec.number[key] = r.get<double>();
  }
  for (uint64_t k = 0, n = r.get<uint64_t>(); k < n; ++k) rec.series_order.push_back(r.str());
  for (uint64_t k = 0, n = r.get<uint64_t>(); k < n; ++k) {
    std::string key = r.str();
    rec.series[key] = r.vec<double>();
  }
  for (uint64_t k = 0, n = r.get<uint64_t>(); k < n; ++k) {
    Snapshot s;
    s.dim = r.get<int32_t>(), s.step = r.get<int64_t>(), s.time = r.get<double>();
    s.x = r.vec<double>(), s.r = r.vec<double>(), s.v = r.vec<double>();
    for (uint64_t f = 0, nf = r.get<uint64_t>(); f < nf; ++f) {
      std::string key = r.str();
      s.fields[key] = r.vec<double>();
    }
    rec.snapshots.push_back(std::move(s));
  }
  r.end(sec, "run record");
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
