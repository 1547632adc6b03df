#include "engine/io/archive.hpp"

#include <cstring>

namespace demlab {

void ArchiveWriter::fail(const std::string& why) { throw CheckpointError("checkpoint: " + why); }

void ArchiveReader::raw(void* data, size_t n) {
  const uint8_t* p = r_.take(n);
  if (n) std::memcpy(data, p, n);
}

uint64_t ArchiveReader::count(uint64_t, size_t min_bytes_each) {
  const uint64_t n = r_.get<uint64_t>();
  if (min_bytes_each > 0 && n > r_.remaining() / min_bytes_each)
    r_.fail("truncated (an array of " + std::to_string(n) + " elements)");
  return n;
}

StateDigest::Entry& StateDigest::current() {
  // Consecutive values of one member (an array's count and its elements)
  // share its entry.
  if (entries_.empty() || entries_.back().member != path_str_) entries_.push_back({path_str_, fnv1a(nullptr, 0)});
  return entries_.back();
}

void StateDigest::raw(void* data, size_t n) {
  Entry& e = current();
  e.hash = fnv1a(data, n, e.hash);
}

uint64_t StateDigest::count(uint64_t n, size_t) {
  Entry& e = current();
  e.hash = fnv1a(&n, sizeof n, e.hash);
  return n;
}

void StateDigest::text(std::string& s) {
  const uint64_t n = s.size();
  Entry& e = current();
  e.hash = fnv1a(&n, sizeof n, e.hash);
  e.hash = fnv1a(s.data(), s.size(), e.hash);
}

void StateDigest::begin_section(uint32_t tag, const char* name) {
  Entry& e = current();
  e.hash = fnv1a(&tag, sizeof tag, e.hash);
}

void StateDigest::fail(const std::string& why) { throw CheckpointError("state digest: " + why); }

void StateDigest::push_name(const char* name, int index) {
  path_.emplace_back(name, path_str_.size());
  if (!path_str_.empty()) path_str_ += '.';
  path_str_ += name;
  if (index >= 0) path_str_ += "[" + std::to_string(index) + "]";
}

void StateDigest::pop_name() {
  path_str_.resize(path_.back().second);
  path_.pop_back();
}

uint64_t StateDigest::hash() const {
  uint64_t h = fnv1a(nullptr, 0);
  for (const Entry& e : entries_) h = fnv1a(&e.hash, sizeof e.hash, h);
  return h;
}

bool StateDigest::operator==(const StateDigest& o) const { return first_difference(*this, o).empty(); }

std::string first_difference(const StateDigest& a, const StateDigest& b) {
  const auto& x = a.entries();
  const auto& y = b.entries();
  for (size_t k = 0; k < x.size() && k < y.size(); ++k) {
    if (x[k].member != y[k].member) return "the member lists differ at " + x[k].member + " / " + y[k].member;
    if (x[k].hash != y[k].hash) return x[k].member;
  }
  if (x.size() != y.size())
    return "the member lists differ after " + (x.size() < y.size() ? y : x)[std::min(x.size(), y.size())].member;
  return "";
}

}  // namespace demlab
