#include "lua/checkpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "engine/core/error.hpp"
#include "engine/core/version.hpp"
#include "engine/io/archive.hpp"
#include "engine/io/checkpoint.hpp"
#include "lua/bind_common.hpp"
#include "lua/guarded.hpp"
#include "lua/sandbox.hpp"
#include "lua/sim_handle.hpp"

extern "C" {
#include <lauxlib.h>
#include <lua.h>
}

namespace demlab::lua {
namespace {

constexpr char kMagic[8] = {'D', 'E', 'M', 'L', 'A', 'B', 'C', 'K'};
constexpr uint32_t kFormat = 1;
constexpr uint8_t kOk = 0, kError = 1;

// The names of the journaled functions, for messages (hash → name).
std::map<uint32_t, std::string>& names() {
  static std::map<uint32_t, std::string> n;
  return n;
}
uint32_t name_hash(const std::string& s) { return static_cast<uint32_t>(fnv1a(s) >> 32); }
std::string name_of(uint32_t h) {
  auto it = names().find(h);
  return it == names().end() ? "an unknown call" : it->second;
}

int stack_level(lua_State* L) {
  lua_Debug ar;
  int n = 0;
  while (lua_getstack(L, n, &ar)) ++n;
  return n;
}

uint64_t mix(uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A hash of a Lua value that does not depend on the order pairs() visits a
// table in (that order changes from process to process).
uint64_t hash_value(lua_State* L, int idx, int depth) {
  idx = lua_absindex(L, idx);
  switch (lua_type(L, idx)) {
    case LUA_TNIL: return mix(1);
    case LUA_TBOOLEAN: return mix(2 + lua_toboolean(L, idx));
    case LUA_TNUMBER: {
      if (lua_isinteger(L, idx)) return mix(4 ^ mix(static_cast<uint64_t>(lua_tointeger(L, idx))));
      const double d = lua_tonumber(L, idx);
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      return mix(5 ^ mix(bits));
    }
    case LUA_TSTRING: {
      size_t n = 0;
      const char* s = lua_tolstring(L, idx, &n);
      return mix(6 ^ fnv1a(s, n));
    }
    case LUA_TTABLE: {
      uint64_t h = mix(7);
      if (depth > 12) return h;
      luaL_checkstack(L, 4, "checkpoint: hashing arguments");
      lua_pushnil(L);
      while (lua_next(L, idx) != 0) {
        const uint64_t v = hash_value(L, -1, depth + 1);
        const uint64_t k = hash_value(L, -2, depth + 1);
        h += mix(k ^ (v * 0x9e3779b97f4a7c15ull));
        lua_pop(L, 1);
      }
      return h;
    }
    case LUA_TUSERDATA: {
      if (auto* s = static_cast<SimHandle*>(luaL_testudata(L, idx, kSimulationType))) return mix(8 ^ mix(s->serial));
      return mix(9);
    }
    default: return mix(10 + lua_type(L, idx));  // functions: by kind only
  }
}

template <class T>
void put(std::vector<uint8_t>& b, const T& v) {
  const size_t at = b.size();
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}

}  // namespace

// Short strings (table keys, wall names) are stored once and then by number:
// ids follow the order of first appearance, so reading the journal from its
// start rebuilds the same table.
struct Checkpointing::Strings {
  std::vector<std::string> list;
  std::unordered_map<std::string, uint32_t> ids;
  void add(std::string s) {
    ids.emplace(s, static_cast<uint32_t>(list.size()));
    list.push_back(std::move(s));
  }
};

namespace {

// The values a call returned, as they were (integers stay integers, doubles bit for bit).
void put_value(lua_State* L, int idx, std::vector<uint8_t>& b, int depth, Checkpointing::Strings& strings) {
  idx = lua_absindex(L, idx);
  switch (lua_type(L, idx)) {
    case LUA_TNIL: b.push_back('n'); return;
    case LUA_TBOOLEAN: b.push_back(lua_toboolean(L, idx) ? 't' : 'f'); return;
    case LUA_TNUMBER:
      if (lua_isinteger(L, idx)) {
        b.push_back('i');
        put<int64_t>(b, lua_tointeger(L, idx));
      } else {
        b.push_back('d');
        put<double>(b, lua_tonumber(L, idx));
      }
      return;
    case LUA_TSTRING: {
      size_t n = 0;
      const char* s = lua_tolstring(L, idx, &n);
      if (n <= 64) {
        const std::string key(s, n);
        auto it = strings.ids.find(key);
        if (it != strings.ids.end()) {
          b.push_back('k');
          put<uint32_t>(b, it->second);
          return;
        }
        strings.add(key);
        b.push_back('S');
      } else {
        b.push_back('s');
      }
      put<uint32_t>(b, static_cast<uint32_t>(n));
      b.insert(b.end(), s, s + n);
      return;
    }
    case LUA_TTABLE: {
      if (depth > 12 || lua_getmetatable(L, idx)) {
        if (depth <= 12) lua_pop(L, 1);
        throw InputError("checkpoint: an engine call returned a table the journal cannot store");
      }
      luaL_checkstack(L, 4, "checkpoint: journal");
      b.push_back('T');
      const lua_Integer len = static_cast<lua_Integer>(lua_rawlen(L, idx));
      put<uint32_t>(b, static_cast<uint32_t>(len));
      for (lua_Integer k = 1; k <= len; ++k) {
        lua_rawgeti(L, idx, k);
        put_value(L, -1, b, depth + 1, strings);
        lua_pop(L, 1);
      }
      const size_t count_at = b.size();
      put<uint32_t>(b, 0);
      uint32_t others = 0;
      lua_pushnil(L);
      while (lua_next(L, idx) != 0) {
        const bool in_seq = lua_isinteger(L, -2) && lua_tointeger(L, -2) >= 1 && lua_tointeger(L, -2) <= len;
        if (!in_seq) {
          put_value(L, -2, b, depth + 1, strings);
          put_value(L, -1, b, depth + 1, strings);
          ++others;
        }
        lua_pop(L, 1);
      }
      std::memcpy(b.data() + count_at, &others, sizeof others);
      return;
    }
    default:
      throw InputError(cat("checkpoint: an engine call returned a ", lua_typename(L, lua_type(L, idx)),
                           ", which the journal cannot store"));
  }
}

// Pushes one value stored by put_value.
void push_value(lua_State* L, ByteReader& r, Checkpointing::Strings& strings) {
  luaL_checkstack(L, 4, "checkpoint: replay");
  const char tag = r.get<char>();
  switch (tag) {
    case 'n': lua_pushnil(L); return;
    case 't': lua_pushboolean(L, 1); return;
    case 'f': lua_pushboolean(L, 0); return;
    case 'i': lua_pushinteger(L, r.get<int64_t>()); return;
    case 'd': lua_pushnumber(L, r.get<double>()); return;
    case 's':
    case 'S': {
      const uint32_t n = r.get<uint32_t>();
      const uint8_t* p = r.take(n);
      lua_pushlstring(L, reinterpret_cast<const char*>(p), n);
      if (tag == 'S') strings.add(std::string(reinterpret_cast<const char*>(p), n));
      return;
    }
    case 'k': {
      const uint32_t id = r.get<uint32_t>();
      if (id >= strings.list.size()) r.fail("damaged journal (unknown string)");
      lua_pushlstring(L, strings.list[id].data(), strings.list[id].size());
      return;
    }
    case 'T': {
      const uint32_t len = r.get<uint32_t>();
      if (len > r.remaining()) r.fail("damaged journal (a table longer than the file)");
      lua_createtable(L, static_cast<int>(len), 0);
      for (uint32_t k = 1; k <= len; ++k) {
        push_value(L, r, strings);
        lua_rawseti(L, -2, static_cast<lua_Integer>(k));
      }
      const uint32_t others = r.get<uint32_t>();
      for (uint32_t k = 0; k < others; ++k) {
        push_value(L, r, strings);
        push_value(L, r, strings);
        lua_rawset(L, -3);
      }
      return;
    }
    default: r.fail("damaged journal (unknown value tag)");
  }
}

// What the run is, as one member list for writing and reading.
void serialize_identity(Archive& ar, RunIdentity& id) {
  ar.string("program_version", id.program_version), ar.string("git_revision", id.git_revision);
  ar.string("protocol", id.protocol);
  ar.value("protocol_hash", id.protocol_hash), ar.value("library_hash", id.library_hash);
  ar.string("material", id.material), ar.value("material_hash", id.material_hash);
  string_map(ar, "sets", id.sets, [&](std::string& v) { ar.text(v); });
  ar.value("seed", id.seed), ar.value_as<uint8_t>("sandboxed", id.sandboxed), ar.string("vtk_dir", id.vtk_dir);
  ar.string("out", id.out), ar.string("checkpoint_every", id.checkpoint_every);
  ar.string("checkpoint_path", id.checkpoint_path);
}

// guarded<> entry of every journaled function: the checkpointing object does the work.
int journal_entry(lua_State* L) { return context(L).checkpoint->journaled_call(L); }

// Replaces the function t[field] by its journaled wrapper, known as `name`.
void wrap_field(lua_State* L, int t, const char* field, const std::string& name) {
  const uint32_t h = name_hash(name);
  names()[h] = name;
  lua_getfield(L, t, field);
  lua_pushinteger(L, h);
  lua_pushcclosure(L, guarded<journal_entry>, 2);  // upvalues: the original function, the name hash
  lua_setfield(L, t, field);
}

}  // namespace

Checkpointing::Checkpointing() : strings_(std::make_shared<Strings>()) {}

Checkpointing::Checkpointing(std::string path, int64_t every_steps, double every_seconds, RunIdentity id)
    : id_(std::move(id)), strings_(std::make_shared<Strings>()) {
  set_trigger(std::move(path), every_steps, every_seconds);
  interrupt_deferred() = true;
}

void Checkpointing::set_trigger(std::string path, int64_t every_steps, double every_seconds) {
  path_ = std::move(path);
  every_steps_ = every_steps;
  every_seconds_ = every_seconds;
  next_due_ = every_steps_ > 0 ? (steps_saved_ / every_steps_ + 1) * every_steps_ : INT64_MAX;
  last_time_ = std::chrono::steady_clock::now();
}

void Checkpointing::install(lua_State* L) {
  auto wrap_table = [&](int t, const char* prefix) {
    std::vector<std::string> keys;
    lua_pushnil(L);
    while (lua_next(L, t) != 0) {
      if (lua_type(L, -2) == LUA_TSTRING && lua_iscfunction(L, -1)) keys.push_back(lua_tostring(L, -2));
      lua_pop(L, 1);
    }
    std::sort(keys.begin(), keys.end());
    for (const std::string& k : keys) wrap_field(L, t, k.c_str(), prefix + k);
  };
  luaL_getmetatable(L, kSimulationType);
  const int mt = lua_gettop(L);
  lua_getfield(L, mt, "__index");
  wrap_table(lua_gettop(L), "sim:");
  lua_pop(L, 1);
  wrap_field(L, mt, "__tostring", "tostring(sim)");  // reads the particle count
  lua_pop(L, 1);
  lua_getglobal(L, "demlab");
  wrap_field(L, lua_gettop(L), "steps_taken", "demlab.steps_taken");  // reads the step counter
  lua_pop(L, 1);
}

void Checkpointing::append_error_entry() {
  put<uint32_t>(journal_, active_.name);
  put<uint64_t>(journal_, active_.args);
  journal_.push_back(kError);
  put<uint32_t>(journal_, 0);
  ++entries_;
}

bool Checkpointing::is_top_call(lua_State* L) const { return active_.level >= 0 && active_.level == stack_level(L); }

int Checkpointing::journaled_call(lua_State* L) {
  const lua_CFunction f = lua_tocfunction(L, lua_upvalueindex(1));
  const uint32_t name = static_cast<uint32_t>(lua_tointeger(L, lua_upvalueindex(2)));
  const int level = stack_level(L);
  // a call still marked running at this level or above ended in an error (caught by pcall)
  if (active_.level >= 0 && active_.level >= level) {
    append_error_entry();
    active_.level = -1;
  }
  if (active_.level >= 0) return f(L);  // inside a callback of the running call: its values stay inside it
  // the arguments, in order (a table's content whatever order pairs() visits it in)
  uint64_t all = mix(name);
  for (int i = 1; i <= lua_gettop(L); ++i) all = mix(all ^ hash_value(L, i, 0));
  if (restart_pending_) {
    if (replayed_ < switch_at_) {
      ByteReader r(journal_.data() + cursor_, journal_.size() - cursor_, "checkpoint '" + file_ + "'");
      const uint32_t j_name = r.get<uint32_t>();
      const uint64_t j_args = r.get<uint64_t>();
      const uint8_t status = r.get<uint8_t>();
      const uint32_t n = r.get<uint32_t>();
      const uint64_t call = replayed_ + 1;
      const char* hint =
          "; the restart must run the same protocol the same way (a protocol that depends on pairs() order, the "
          "clock or an unseeded math.random cannot be restarted)";
      if (j_name != name)
        throw CheckpointError(cat("restart from '", file_, "': engine call ", call, " is ", name_of(name),
                                  ", but the checkpointed run called ", name_of(j_name), " there", hint));
      if (j_args != all)
        throw CheckpointError(cat("restart from '", file_, "': engine call ", call, " (", name_of(name),
                                  ") has other arguments than in the checkpointed run", hint));
      if (status != kOk)
        throw CheckpointError(cat("restart from '", file_, "': engine call ", call, " (", name_of(name),
                                  ") raised an error that the checkpointed run caught with pcall; such a run cannot "
                                  "be restarted"));
      const int base = lua_gettop(L);
      for (uint32_t k = 0; k < n; ++k) push_value(L, r, *strings_);
      cursor_ = journal_.size() - r.remaining();
      ++replayed_;
      return lua_gettop(L) - base;
    }
    if (name != switch_name_ || all != switch_args_)
      throw CheckpointError(cat("restart from '", file_, "': engine call ", replayed_ + 1, " is ", name_of(name),
                                " with these arguments, but the checkpoint was written during ", name_of(switch_name_),
                                "; the protocol does not follow the checkpointed run"));
    restore(L);
  }
  if (interrupt_requested()) {
    write(L, CallPosition{CallPosition::kEntry, 0}, name, all);
    throw InputError(cat("interrupted (", interrupt_signal_name(), ") before ", name_of(name), "; checkpoint written to ",
                         last_written_));
  }
  active_ = Active{level, name, all};
  const int n = f(L);  // no C++ object with a destructor is alive here (f may raise a Lua error)
  put<uint32_t>(journal_, name);
  put<uint64_t>(journal_, all);
  journal_.push_back(kOk);
  put<uint32_t>(journal_, static_cast<uint32_t>(n));
  for (int k = n; k >= 1; --k) put_value(L, -k, journal_, 0, *strings_);
  ++entries_;
  active_.level = -1;
  return n;
}

int64_t Checkpointing::take_resume(CallPosition::Kind kind) {
  if (!resume_set_) return 0;
  resume_set_ = false;
  return resume_.kind == kind ? resume_.done : 0;
}

bool Checkpointing::at_step_boundary(lua_State* L, CallPosition pos, bool force) {
  if (restart_pending_ || !is_top_call(L)) return false;
  const RunContext& rc = context(L);
  const auto now = std::chrono::steady_clock::now();
  const bool due = force || (every_steps_ > 0 && rc.steps >= next_due_) ||
                   (every_seconds_ > 0 && std::chrono::duration<double>(now - last_time_).count() >= every_seconds_);
  if (!due) return false;
  write(L, pos, active_.name, active_.args);
  return true;
}

void Checkpointing::write(lua_State* L, const CallPosition& pos, uint32_t name, uint64_t args) {
  const auto t0 = std::chrono::steady_clock::now();
  RunContext& rc = context(L);
  ByteWriter w;  // the payload, deflated below
  {
    ArchiveWriter ar(w);
    RunIdentity id = id_;
    serialize_identity(ar, id);
  }
  // where the protocol stands
  w.put<uint64_t>(entries_), w.put(name), w.put(args), w.put<uint8_t>(pos.kind), w.put<int64_t>(pos.done);
  w.put<int64_t>(rc.steps), w.put<uint64_t>(rc.rows());
  w.put<double>(elapsed_saved_ + std::chrono::duration<double>(t0 - start_).count());
  w.vec(journal_);
  save_record(w, rc.record);
  // The file: header, the part above deflated (the journal shrinks about
  // tenfold), the simulations raw (their doubles hardly compress, and
  // deflating them took most of a checkpoint's time), a checksum of it all.
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<uint8_t> packed = deflate_bytes(w.buffer().data(), w.size());
  const auto t2 = std::chrono::steady_clock::now();
  ByteWriter f;
  f.bytes(kMagic, sizeof kMagic);
  f.put(kFormat);
  f.put<uint64_t>(w.size());
  f.put<uint64_t>(packed.size());
  f.bytes(packed.data(), packed.size());
  std::vector<const SimHandle*> live;
  for (const SimHandle* h : rc.sims)
    if (h) live.push_back(h);
  f.put<uint64_t>(live.size());
  for (const SimHandle* h : live) {
    f.put<int32_t>(h->serial), f.put<int32_t>(h->dim);
    const size_t sec = f.begin(0x4d495353u);
    if (h->dim == 2) h->s2->save_state(f);
    else h->s3->save_state(f);
    f.end(sec);
  }
  f.put(fnv1a(f.buffer().data(), f.size()));
  const auto t3 = std::chrono::steady_clock::now();
  write_file_atomic(path_, f.buffer());
  last_written_ = path_;
  last_step_ = rc.steps;
  last_size_ = f.size();
  last_raw_size_ = f.size() - packed.size() + w.size();
  last_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++written_;
  last_time_ = std::chrono::steady_clock::now();
  if (every_steps_ > 0) next_due_ = (rc.steps / every_steps_ + 1) * every_steps_;
  if (std::getenv("DEMLAB_CHECKPOINT_VERBOSE"))
    std::fprintf(stderr,
                 "demlab run: checkpoint %s at step %lld: %zu bytes (%zu before deflate, journal %zu) in %.3f s "
                 "(journal and record %.3f, deflate %.3f, simulations %.3f, write+fsync+rename %.3f)\n",
                 path_.c_str(), static_cast<long long>(rc.steps), last_size_, last_raw_size_, journal_.size(),
                 last_seconds_, std::chrono::duration<double>(t1 - t0).count(),
                 std::chrono::duration<double>(t2 - t1).count(), std::chrono::duration<double>(t3 - t2).count(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t3).count());
}

Checkpointing Checkpointing::read(const std::string& file) {
  const std::string what = "checkpoint '" + file + "'";
  const std::vector<uint8_t> bytes = read_whole_file(file, what);
  if (bytes.size() < sizeof kMagic + sizeof(uint32_t) + 2 * sizeof(uint64_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError(what + ": not a demlab checkpoint (no DEMLABCK header; empty or another kind of file)");
  uint64_t sum;
  std::memcpy(&sum, bytes.data() + bytes.size() - sizeof sum, sizeof sum);
  if (fnv1a(bytes.data(), bytes.size() - sizeof sum) != sum)
    throw CheckpointError(what + ": damaged or truncated (checksum mismatch over its " + std::to_string(bytes.size()) +
                          " bytes)");
  ByteReader head(bytes.data() + sizeof kMagic, bytes.size() - sizeof kMagic - sizeof sum, what);
  const uint32_t format = head.get<uint32_t>();
  if (format != kFormat)
    head.fail(cat("checkpoint format ", format, ", this demlab reads format ", kFormat));
  const uint64_t raw = head.get<uint64_t>();
  const uint64_t packed = head.get<uint64_t>();
  const std::vector<uint8_t> payload = inflate_bytes(head.take(packed), packed, raw, what);
  ByteReader r(payload.data(), payload.size(), what);
  Checkpointing c;
  c.file_ = file;
  {
    ArchiveReader ar(r);
    serialize_identity(ar, c.id_);
  }
  c.switch_at_ = r.get<uint64_t>();
  c.switch_name_ = r.get<uint32_t>();
  c.switch_args_ = r.get<uint64_t>();
  c.switch_pos_.kind = static_cast<CallPosition::Kind>(r.get<uint8_t>());
  c.switch_pos_.done = r.get<int64_t>();
  if (c.switch_pos_.kind > CallPosition::kRunUntil || c.switch_pos_.done < 0) r.fail("damaged position");
  c.steps_saved_ = r.get<int64_t>();
  c.rows_saved_ = r.get<uint64_t>();
  c.elapsed_saved_ = r.get<double>();
  c.journal_ = r.vec<uint8_t>();
  c.entries_ = c.switch_at_;
  c.record_saved_ = load_record(r);
  if (r.remaining() != 0) r.fail("unexpected bytes after the run record");
  for (uint64_t k = 0, n = head.get<uint64_t>(); k < n; ++k) {
    const int serial = head.get<int32_t>();
    const int dim = head.get<int32_t>();
    const uint8_t* end = head.begin(0x4d495353u, "simulation");
    const size_t len = static_cast<size_t>(end - head.pos());
    const uint8_t* p = head.take(len);
    c.sims_saved_.emplace_back(serial, std::vector<uint8_t>(p, p + len));
    c.sims_dim_.push_back(dim);
  }
  if (head.remaining() != 0) head.fail("unexpected bytes after the last section");
  c.restart_pending_ = true;
  return c;
}

void Checkpointing::restore(lua_State* L) {
  RunContext& rc = context(L);
  const std::string what = "checkpoint '" + file_ + "'";
  for (size_t k = 0; k < sims_saved_.size(); ++k) {
    const int serial = sims_saved_[k].first;
    if (serial < 0 || serial >= static_cast<int>(rc.sims.size()) || rc.sims[serial] == nullptr) {
      if (serial >= static_cast<int>(rc.sims.size()))
        throw CheckpointError(cat(what, ": it holds simulation ", serial + 1, " but the restarted protocol made only ",
                                  rc.sims.size()));
      continue;  // collected since: unreachable in the protocol as well
    }
    SimHandle& h = *rc.sims[serial];
    if (h.dim != sims_dim_[k])
      throw CheckpointError(cat(what, ": simulation ", serial + 1, " is ", sims_dim_[k], "D in the checkpoint, ",
                                h.dim, "D in the restarted protocol"));
    const std::vector<uint8_t>& b = sims_saved_[k].second;
    ByteReader r(b.data(), b.size(), what);
    if (h.dim == 2) h.s2->load_state(r);
    else h.s3->load_state(r);
  }
  sims_saved_.clear();
  rc.record = std::move(record_saved_);
  rc.set_rows(rows_saved_);
  rc.steps = steps_saved_;
  restart_pending_ = false;
  resume_ = switch_pos_;
  resume_set_ = true;
  cursor_ = journal_.size();
  set_trigger(path_, every_steps_, every_seconds_);
  start_ = std::chrono::steady_clock::now();
  interrupt_deferred() = true;
}

void Checkpointing::check_finished() const {
  if (restart_pending_)
    throw CheckpointError(cat("restart from '", file_, "': the protocol ended after ", replayed_, " engine calls, but the "
                              "checkpoint was written during call ", switch_at_ + 1,
                              "; the protocol does not follow the checkpointed run"));
}

void parse_checkpoint_every(const std::string& text, int64_t& steps, double& seconds) {
  steps = 0;
  seconds = 0.0;
  const auto bad = [&] {
    input_error("--checkpoint-every ", text, ": expected a number of steps (e.g. 5000) or of wall seconds, minutes "
                "or hours (30s, 10m, 1h), > 0");
  };
  if (text.empty()) bad();
  const char unit = text.back();
  try {
    size_t used = 0;
    if (unit == 's' || unit == 'm' || unit == 'h') {
      const std::string num = text.substr(0, text.size() - 1);
      const double v = std::stod(num, &used);
      if (used != num.size() || !(v > 0) || !std::isfinite(v)) bad();
      seconds = v * (unit == 's' ? 1 : unit == 'm' ? 60 : 3600);
    } else {
      const long long v = std::stoll(text, &used);
      if (used != text.size() || v <= 0) bad();
      steps = v;
    }
  } catch (const std::logic_error&) {
    bad();
  }
}

uint64_t file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::ostringstream os;
  os << in.rdbuf();
  return fnv1a(os.str());
}

uint64_t library_hash(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "demlab", ec))
    if (e.path().extension() == ".lua") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  uint64_t h = fnv1a("demlab library");
  for (const fs::path& f : files) {
    h = fnv1a(f.filename().string(), h);
    h = mix(h ^ file_hash(f.string()));
  }
  return h;
}

}  // namespace demlab::lua
