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
#include "engine/laws/registry.hpp"
#include "engine/sim/simulation.hpp"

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

// Eigen vectors and quaternions as raw doubles (no reliance on their layout).
template <class V>
void put_fixed(ByteWriter& w, const V& v) {
  for (int c = 0; c < v.size(); ++c) w.put<double>(v[c]);
}
template <class V>
V get_fixed(ByteReader& r) {
  V v;
  for (int c = 0; c < v.size(); ++c) v[c] = r.get<double>();
  return v;
}
template <class V>
void put_fixed_vec(ByteWriter& w, const std::vector<V>& a) {
  w.put<uint64_t>(a.size());
  for (const V& v : a) put_fixed(w, v);
}
template <class V>
std::vector<V> get_fixed_vec(ByteReader& r, size_t n_expected = SIZE_MAX) {
  const uint64_t n = r.get<uint64_t>();
  if (n > r.remaining() / (sizeof(double) * V::SizeAtCompileTime)) r.fail("truncated (an array of vectors)");
  if (n_expected != SIZE_MAX && n != n_expected) r.fail("particle arrays of different lengths");
  std::vector<V> a(n);
  for (V& v : a) v = get_fixed<V>(r);
  return a;
}

void put_ang(ByteWriter& w, double a) { w.put(a); }
void put_ang(ByteWriter& w, const Eigen::Vector3d& a) { put_fixed(w, a); }
template <class A>
A get_ang(ByteReader& r) {
  if constexpr (std::is_same_v<A, double>) return r.get<double>();
  else return get_fixed<A>(r);
}

void put_rot(ByteWriter& w, const Dim<2>::Rot& q) {
  w.put(q.c), w.put(q.s), w.put(q.theta);
}
void put_rot(ByteWriter& w, const Dim<3>::Rot& q) {
  w.put(q.w()), w.put(q.x()), w.put(q.y()), w.put(q.z());
}
template <class R>
R get_rot(ByteReader& r) {
  R q;
  if constexpr (std::is_same_v<R, Dim<2>::Rot>) {
    q.c = r.get<double>(), q.s = r.get<double>(), q.theta = r.get<double>();
  } else {
    q.w() = r.get<double>(), q.x() = r.get<double>(), q.y() = r.get<double>(), q.z() = r.get<double>();
  }
  return q;
}

void put_params(ByteWriter& w, const LawParams& p) {
  w.put<uint64_t>(p.size());
  for (const auto& [k, v] : p) w.str(k), w.put(v);
}
LawParams get_params(ByteReader& r) {
  LawParams p;
  const uint64_t n = r.get<uint64_t>();
  for (uint64_t k = 0; k < n; ++k) {
    std::string key = r.str();
    p[key] = r.get<double>();
  }
  return p;
}

template <class T>
std::vector<T> get_vec_n(ByteReader& r, size_t n) {
  std::vector<T> v = r.vec<T>();
  if (v.size() != n) r.fail("particle arrays of different lengths");
  return v;
}

}  // namespace

template <int D>
void Simulation<D>::save_state(ByteWriter& w) const {
  if (thermal_)
    input_error("checkpoint: the thermal module (sim:enable_thermal) is on; its state is not stored in a "
                "checkpoint yet, so this run cannot be checkpointed");
  size_t contacts = 0;
  for (const LawSlot& s : laws_)
    contacts += s.contacts.history.size() + s.wall_contacts.history.size() + 2 * (s.contacts.size() + s.wall_contacts.size());
  w.reserve_more(static_cast<size_t>(p_.size()) * (16 * D * sizeof(double) + 64) + contacts * sizeof(double) + 4096);
  const size_t sec = w.begin(tag("SIMS"));
  w.put<int32_t>(D);
  w.put(thickness_);
  // materials and the law slots (name and parameters; the law objects hold no other state)
  w.put<uint64_t>(materials_.size());
  for (const Material& m : materials_) {
    w.str(m.name), w.put(m.density), w.str(m.law);
    put_params(w, m.params);
  }
  w.vec(material_law_);
  w.put<uint64_t>(interaction_.size());
  for (const auto& row : interaction_) w.vec(row);
  w.put<uint64_t>(laws_.size());
  for (const LawSlot& s : laws_) {
    w.str(s.law->name());
    put_params(w, s.law->params());
    w.vec(s.contacts.pairs), w.vec(s.contacts.history);
    w.put<int32_t>(s.contacts.stride), w.put<int32_t>(s.contacts.persistent);
    w.vec(s.wall_contacts.pairs), w.vec(s.wall_contacts.history);
    w.put<int32_t>(s.wall_contacts.stride), w.put<int32_t>(s.wall_contacts.persistent);
  }
  // particles: every field of the store
  const ParticleStore<D>& p = p_;
  put_fixed_vec(w, p.x), put_fixed_vec(w, p.v), put_fixed_vec(w, p.f);
  w.put<uint64_t>(p.w.size());
  for (const Ang& a : p.w) put_ang(w, a);
  w.put<uint64_t>(p.t.size());
  for (const Ang& a : p.t) put_ang(w, a);
  w.put<uint64_t>(p.q.size());
  for (const auto& q : p.q) put_rot(w, q);
  w.vec(p.r), w.vec(p.m), w.vec(p.inv_m), w.vec(p.inertia), w.vec(p.inv_inertia);
  w.vec(p.material), w.vec(p.flags), w.vec(p.group), w.vec(p.id);
  w.put(p.next_id);
  // walls
  w.put<uint64_t>(walls_.size());
  for (const PlaneWall<D>& wall : walls_) {
    put_fixed(w, wall.point), put_fixed(w, wall.normal), put_fixed(w, wall.velocity), put_fixed(w, wall.force);
    w.put(wall.work);
    w.str(wall.name);
  }
  w.vec(wall_active_);
  // clamp groups
  w.put<uint64_t>(groups_.size());
  for (const ClampGroup<D>& g : groups_) {
    w.str(g.name);
    w.vec(g.members);
    put_fixed(w, g.velocity), put_fixed(w, g.force);
  }
  // Verlet bookkeeping: when the list is rebuilt next
  put_fixed_vec(w, x_at_build_), put_fixed_vec(w, wall_at_build_);
  w.put(max_disp2_);
  // settings and clocks
  put_fixed(w, gravity_);
  w.put<int32_t>(damping_.kind), w.put(damping_.alpha_t), w.put(damping_.alpha_r);
  w.put(skin_), w.put(skin_set_), w.put(inertia_scale_), w.put(dt_), w.put(dt_fraction_);
  w.put<uint8_t>(dt_forced_), w.put<uint8_t>(dt_auto_), w.put<uint8_t>(dirty_);
  w.put(time_), w.put(steps_);
  w.put(energy_);
  w.put(stats_);
  w.put<int32_t>(sort_interval_), w.put<int32_t>(rebuilds_since_sort_);
  w.end(sec);
}

template <int D>
void Simulation<D>::load_state(ByteReader& r) {
  const uint8_t* sec = r.begin(tag("SIMS"), "simulation");
  const int dim = r.get<int32_t>();
  if (dim != D) r.fail(cat("a ", dim, "D simulation where a ", D, "D one was expected"));
  const double thickness = r.get<double>();
  Simulation<D> s(thickness);  // built aside, swapped in only once complete
  const uint64_t nm = r.get<uint64_t>();
  for (uint64_t k = 0; k < nm; ++k) {
    Material m;
    m.name = r.str(), m.density = r.get<double>(), m.law = r.str();
    m.params = get_params(r);
    s.materials_.push_back(m);
  }
  s.material_law_ = r.vec<int>();
  const uint64_t ni = r.get<uint64_t>();
  for (uint64_t k = 0; k < ni; ++k) s.interaction_.push_back(r.vec<int>());
  const uint64_t nl = r.get<uint64_t>();
  for (uint64_t k = 0; k < nl; ++k) {
    LawSlot slot;
    const std::string name = r.str();
    const LawParams params = get_params(r);
    try {
      slot.law = make_law<D>(name, params, s.thickness_);
    } catch (const InputError& e) {
      r.fail(cat("contact law '", name, "' cannot be made again: ", e.what()));
    }
    slot.contacts.pairs = r.vec<Pair>(), slot.contacts.history = r.vec<double>();
    slot.contacts.stride = r.get<int32_t>(), slot.contacts.persistent = r.get<int32_t>();
    slot.wall_contacts.pairs = r.vec<WallPair>(), slot.wall_contacts.history = r.vec<double>();
    slot.wall_contacts.stride = r.get<int32_t>(), slot.wall_contacts.persistent = r.get<int32_t>();
    if (slot.contacts.stride != slot.law->history_size() ||
        slot.wall_contacts.stride != slot.law->wall_history_size() ||
        slot.contacts.history.size() != slot.contacts.pairs.size() * size_t(slot.contacts.stride) ||
        slot.wall_contacts.history.size() != slot.wall_contacts.pairs.size() * size_t(slot.wall_contacts.stride))
      r.fail(cat("contact list of law '", name, "' does not match its history size"));
    s.laws_.push_back(std::move(slot));
  }
  if (s.material_law_.size() != nm || s.interaction_.size() != nm) r.fail("material tables of different sizes");
  ParticleStore<D>& p = s.p_;
  p.x = get_fixed_vec<Vec>(r);
  const size_t n = p.x.size();
  p.v = get_fixed_vec<Vec>(r, n), p.f = get_fixed_vec<Vec>(r, n);
  auto count = [&] {
    if (r.get<uint64_t>() != n) r.fail("particle arrays of different lengths");
  };
  count();
  p.w.resize(n);
  for (Ang& a : p.w) a = get_ang<Ang>(r);
  count();
  p.t.resize(n);
  for (Ang& a : p.t) a = get_ang<Ang>(r);
  count();
  p.q.resize(n);
  for (auto& q : p.q) q = get_rot<typename T::Rot>(r);
  p.r = get_vec_n<double>(r, n), p.m = get_vec_n<double>(r, n), p.inv_m = get_vec_n<double>(r, n);
  p.inertia = get_vec_n<double>(r, n), p.inv_inertia = get_vec_n<double>(r, n);
  p.material = get_vec_n<uint16_t>(r, n), p.flags = get_vec_n<uint8_t>(r, n);
  p.group = get_vec_n<int>(r, n), p.id = get_vec_n<int64_t>(r, n);
  p.next_id = r.get<int64_t>();
  const uint64_t nw = r.get<uint64_t>();
  for (uint64_t k = 0; k < nw; ++k) {
    PlaneWall<D> wall;
    wall.point = get_fixed<Vec>(r), wall.normal = get_fixed<Vec>(r), wall.velocity = get_fixed<Vec>(r);
    wall.force = get_fixed<Vec>(r);
    wall.work = r.get<double>();
    wall.name = r.str();
    s.walls_.push_back(wall);
  }
  s.wall_active_ = r.vec<uint8_t>();
  if (s.wall_active_.size() != nw) r.fail("wall tables of different sizes");
  const uint64_t ng = r.get<uint64_t>();
  for (uint64_t k = 0; k < ng; ++k) {
    ClampGroup<D> g;
    g.name = r.str();
    g.members = r.vec<int>();
    g.velocity = get_fixed<Vec>(r), g.force = get_fixed<Vec>(r);
    s.groups_.push_back(std::move(g));
  }
  s.x_at_build_ = get_fixed_vec<Vec>(r), s.wall_at_build_ = get_fixed_vec<Vec>(r);
  s.max_disp2_ = r.get<double>();
  s.gravity_ = get_fixed<Vec>(r);
  s.damping_.kind = static_cast<GlobalDamping::Kind>(r.get<int32_t>());
  s.damping_.alpha_t = r.get<double>(), s.damping_.alpha_r = r.get<double>();
  s.skin_ = r.get<double>(), s.skin_set_ = r.get<double>(), s.inertia_scale_ = r.get<double>();
  s.dt_ = r.get<double>(), s.dt_fraction_ = r.get<double>();
  s.dt_forced_ = r.get<uint8_t>(), s.dt_auto_ = r.get<uint8_t>(), s.dirty_ = r.get<uint8_t>();
  s.time_ = r.get<double>(), s.steps_ = r.get<int64_t>();
  s.energy_ = r.get<Energy>();
  s.stats_ = r.get<StepStats>();
  s.sort_interval_ = r.get<int32_t>(), s.rebuilds_since_sort_ = r.get<int32_t>();
  r.end(sec, "simulation");
  // indices must be in range, or a damaged file that passed the checksum could crash a step
  const int np = static_cast<int>(n);
  for (uint16_t m : p.material)
    if (m >= nm) r.fail("particle material index out of range");
  for (int l : s.material_law_)
    if (l < 0 || l >= static_cast<int>(nl)) r.fail("material law slot out of range");
  for (const auto& row : s.interaction_) {
    if (row.size() != nm) r.fail("material tables of different sizes");
    for (int l : row)
      if (l < -1 || l >= static_cast<int>(nl)) r.fail("interaction law slot out of range");
  }
  for (const LawSlot& slot : s.laws_) {
    for (const Pair& pr : slot.contacts.pairs)
      if (pr.i < 0 || pr.j >= np || pr.i >= pr.j) r.fail("contact pair index out of range");
    for (const WallPair& pr : slot.wall_contacts.pairs)
      if (pr.i < 0 || pr.i >= np || pr.wall < 0 || pr.wall >= static_cast<int>(nw))
        r.fail("wall contact index out of range");
  }
  for (const ClampGroup<D>& g : s.groups_)
    for (int i : g.members)
      if (i < 0 || i >= np) r.fail("clamp group member out of range");
  for (int g : p.group)
    if (g < -1 || g >= static_cast<int>(ng)) r.fail("particle group index out of range");
  if ((!s.x_at_build_.empty() && s.x_at_build_.size() != n) || (!s.wall_at_build_.empty() && s.wall_at_build_.size() != nw))
    r.fail("Verlet reference positions of the wrong length");
  thickness_ = s.thickness_;
  p_ = std::move(s.p_);
  materials_ = std::move(s.materials_);
  material_law_ = std::move(s.material_law_);
  interaction_ = std::move(s.interaction_);
  laws_ = std::move(s.laws_);
  walls_ = std::move(s.walls_);
  wall_active_ = std::move(s.wall_active_);
  groups_ = std::move(s.groups_);
  x_at_build_ = std::move(s.x_at_build_);
  wall_at_build_ = std::move(s.wall_at_build_);
  max_disp2_ = s.max_disp2_;
  gravity_ = s.gravity_;
  damping_ = s.damping_;
  skin_ = s.skin_, skin_set_ = s.skin_set_, inertia_scale_ = s.inertia_scale_;
  dt_ = s.dt_, dt_fraction_ = s.dt_fraction_, dt_forced_ = s.dt_forced_, dt_auto_ = s.dt_auto_, dirty_ = s.dirty_;
  time_ = s.time_, steps_ = s.steps_;
  energy_ = s.energy_;
  stats_ = s.stats_;
  thermal_.reset();
  sort_interval_ = s.sort_interval_, rebuilds_since_sort_ = s.rebuilds_since_sort_;
  // scratch and caches: rebuilt on use
  all_pairs_.clear();
  wall_force_.clear();
  wall_work_.clear();
  order_.clear();
  rank_.clear();
  index_by_id_.clear();
  gather_stale_ = true;  // the parallel passes' per-particle index; the thread count stays this simulation's
}

template void Simulation<2>::save_state(ByteWriter&) const;
template void Simulation<3>::save_state(ByteWriter&) const;
template void Simulation<2>::load_state(ByteReader&);
template void Simulation<3>::load_state(ByteReader&);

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
