#pragma once
// The three archives of engine/core/archive.hpp: the checkpoint writer and
// reader (the byte format of engine/io/checkpoint.hpp) and the state digest
// that compares two states member by member.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/archive.hpp"
#include "engine/io/checkpoint.hpp"

namespace demlab {

// Writes into a ByteWriter: the checkpoint format.
class ArchiveWriter final : public Archive {
 public:
  explicit ArchiveWriter(ByteWriter& w) : w_(w) {}
  bool loading() const override { return false; }
  void raw(void* data, size_t n) override { w_.bytes(data, n); }
  uint64_t count(uint64_t n, size_t) override {
    w_.put<uint64_t>(n);
    return n;
  }
  void text(std::string& s) override { w_.str(s); }
  void begin_section(uint32_t tag, const char*) override { open_.push_back(w_.begin(tag)); }
  void end_section(const char*) override {
    w_.end(open_.back());
    open_.pop_back();
  }
  [[noreturn]] void fail(const std::string& why) override;

 private:
  ByteWriter& w_;
  std::vector<size_t> open_;
};

// Reads what ArchiveWriter wrote; a short or damaged input throws
// CheckpointError naming the ByteReader's source.
class ArchiveReader final : public Archive {
 public:
  explicit ArchiveReader(ByteReader& r) : r_(r) {}
  bool loading() const override { return true; }
  void raw(void* data, size_t n) override;
  uint64_t count(uint64_t n, size_t min_bytes_each) override;
  void text(std::string& s) override { s = r_.str(); }
  void begin_section(uint32_t tag, const char* name) override { open_.push_back(r_.begin(tag, name)); }
  void end_section(const char* name) override {
    r_.end(open_.back(), name);
    open_.pop_back();
  }
  [[noreturn]] void fail(const std::string& why) override { r_.fail(why); }

 private:
  ByteReader& r_;
  std::vector<const uint8_t*> open_;
};

// The identity check: a hash (FNV-1a) of each named member's bytes, in
// serialize order. Equal digests mean byte-identical checkpoints (section
// lengths follow from the rest); first_difference names the first member
// that differs.
class StateDigest final : public Archive {
 public:
  bool loading() const override { return false; }
  void raw(void* data, size_t n) override;
  uint64_t count(uint64_t n, size_t) override;
  void text(std::string& s) override;
  void begin_section(uint32_t tag, const char* name) override;
  void end_section(const char*) override {}
  [[noreturn]] void fail(const std::string& why) override;
  void push_name(const char* name, int index) override;
  void pop_name() override;

  struct Entry {
    std::string member;
    uint64_t hash;
  };
  const std::vector<Entry>& entries() const { return entries_; }
  uint64_t hash() const;  // of everything, in order
  bool operator==(const StateDigest& o) const;

 private:
  Entry& current();
  std::vector<std::pair<std::string, size_t>> path_;  // name, length of the path string before it
  std::string path_str_;
  std::vector<Entry> entries_;
};

// "" when the digests are equal; else the first member that differs
// ("particles.v", or "the member lists differ at ..." when one state has
// members the other lacks).
std::string first_difference(const StateDigest& a, const StateDigest& b);

}  // namespace demlab
