#pragma once
// One member list per part of the state. Each part that must survive a
// checkpoint names its members once, in serialize(Archive&), and the same
// list serves three archives:
//   - ArchiveWriter: the checkpoint bytes (engine/io/checkpoint.hpp's format);
//   - ArchiveReader: the same bytes read back, every read bounds-checked;
//   - StateDigest: a hash per named member of the bytes the writer would
//     write, so two states compare equal exactly when their checkpoints would
//     be byte-identical, and a difference is reported by member name.
// A member added to a part's serialize is saved, loaded and compared alike;
// none can be forgotten in one of three hand-written copies. The three
// archives are in engine/io/archive.hpp; a part needs only this header.
//
// Values go through as their bytes in memory (doubles bit for bit), so only
// trivially copyable values and arrays of them are passed raw; strings and
// counts have their own calls. serialize() is not on any hot path: one
// virtual call per member or per array, never per element.
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>


namespace demlab {

class Archive {
 public:
  virtual ~Archive() = default;
  virtual bool loading() const = 0;

  // n bytes of trivially copyable values, as they are in memory.
  virtual void raw(void* data, size_t n) = 0;
  // The length of the array or map that follows: written as uint64; on
  // loading, the length read, refused when n · min_bytes_each runs past the end.
  virtual uint64_t count(uint64_t n, size_t min_bytes_each) = 0;
  virtual void text(std::string& s) = 0;
  // A section: a tag (checked on loading) and the byte length of what follows.
  virtual void begin_section(uint32_t tag, const char* name) = 0;
  virtual void end_section(const char* name) = 0;
  // A damaged input (loading only; the writer and the digest never fail).
  [[noreturn]] virtual void fail(const std::string& why) = 0;

  // Names for the digest's report ("laws[1].contacts.history"); the byte
  // archives ignore them.
  virtual void push_name(const char* name, int index = -1) {}
  virtual void pop_name() {}
  class Name {
   public:
    Name(Archive& ar, const char* name, int index = -1) : ar_(ar) { ar_.push_name(name, index); }
    ~Name() { ar_.pop_name(); }
    Name(const Name&) = delete;
    Name& operator=(const Name&) = delete;

   private:
    Archive& ar_;
  };

  template <class T>
  void value(const char* name, T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Name n(*this, name);
    raw(&v, sizeof v);
  }
  // A value stored as another type: an int as int32, a bool as uint8, an enum as int32.
  template <class Stored, class T>
  void value_as(const char* name, T& v) {
    Stored s = static_cast<Stored>(v);
    value(name, s);
    if (loading()) v = static_cast<T>(s);
  }
  template <class T>
  void array(const char* name, std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Name n(*this, name);
    const uint64_t k = count(v.size(), sizeof(T));
    if (loading()) v.resize(k);
    if (k) raw(v.data(), k * sizeof(T));
  }
  // An array whose length must be `expected` (particle arrays all have the particle count).
  template <class T>
  void array_of(const char* name, std::vector<T>& v, size_t expected) {
    array(name, v);
    if (loading() && v.size() != expected) fail("particle arrays of different lengths");
  }
  void string(const char* name, std::string& s) {
    Name n(*this, name);
    text(s);
  }
};

// Serialize helpers for the pieces every part uses.

// A map by string key: the count, then per entry (in key order) the key and
// value(v) for its value.
template <class V, class F>
void string_map(Archive& ar, const char* name, std::map<std::string, V>& m, F&& value) {
  Archive::Name n(ar, name);
  const uint64_t k = ar.count(m.size(), sizeof(uint64_t));
  if (ar.loading()) {
    m.clear();
    for (uint64_t c = 0; c < k; ++c) {
      std::string key;
      ar.text(key);
      value(m[key]);
    }
  } else {
    for (auto& [key, v] : m) {
      std::string copy = key;
      ar.text(copy);
      value(v);
    }
  }
}

// Fixed-size Eigen vectors (position, velocity, 3D angular velocity) are
// stored as their D doubles: the bytes of a contiguous array of them.
template <class V>
void fixed_array(Archive& ar, const char* name, std::vector<V>& v) {
  static_assert(sizeof(V) == sizeof(double) * V::SizeAtCompileTime, "a fixed vector must be its doubles");
  Archive::Name n(ar, name);
  const uint64_t k = ar.count(v.size(), sizeof(V));
  if (ar.loading()) v.resize(k);
  if (k) ar.raw(v.data(), k * sizeof(V));
}
template <class V>
void fixed_array_of(Archive& ar, const char* name, std::vector<V>& v, size_t expected) {
  fixed_array(ar, name, v);
  if (ar.loading() && v.size() != expected) ar.fail("particle arrays of different lengths");
}
template <class V>
void fixed(Archive& ar, const char* name, V& v) {
  static_assert(sizeof(V) == sizeof(double) * V::SizeAtCompileTime, "a fixed vector must be its doubles");
  Archive::Name n(ar, name);
  ar.raw(v.data(), sizeof(V));
}

}  // namespace demlab
