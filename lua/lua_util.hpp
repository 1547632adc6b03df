#pragma once
// Reading Lua values from C++ without longjmp: every helper here throws
// InputError (turned into a Lua error at the caller's script line by
// guarded<>), so a binding may hold C++ objects while it reads a table.
// `what` names the argument or field in the message.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/dim.hpp"
#include "engine/core/error.hpp"
#include "engine/laws/contact_law.hpp"
#include "engine/specimen/generate.hpp"

extern "C" {
#include <lauxlib.h>
#include <lua.h>
}

namespace demlab::lua {

inline std::string type_of(lua_State* L, int idx) { return luaL_typename(L, idx); }

inline double to_number(lua_State* L, int idx, const std::string& what) {
  int ok = 0;
  const double v = lua_tonumberx(L, idx, &ok);
  if (!ok || lua_type(L, idx) != LUA_TNUMBER) input_error(what, ": expected a number, got ", type_of(L, idx));
  return v;
}

inline double to_finite(lua_State* L, int idx, const std::string& what) {
  const double v = to_number(L, idx, what);
  if (!std::isfinite(v)) input_error(what, ": expected a finite number, got ", v);
  return v;
}

inline int64_t to_integer(lua_State* L, int idx, const std::string& what) {
  int ok = 0;
  const lua_Integer v = lua_tointegerx(L, idx, &ok);
  if (!ok || lua_type(L, idx) != LUA_TNUMBER) {
    if (lua_type(L, idx) == LUA_TNUMBER) input_error(what, ": expected an integer, got ", lua_tonumber(L, idx));
    input_error(what, ": expected an integer, got ", type_of(L, idx));
  }
  return v;
}

inline std::string to_string(lua_State* L, int idx, const std::string& what) {
  if (lua_type(L, idx) != LUA_TSTRING) input_error(what, ": expected a string, got ", type_of(L, idx));
  size_t len = 0;
  const char* s = lua_tolstring(L, idx, &len);
  return std::string(s, len);
}

inline bool to_bool(lua_State* L, int idx, const std::string& what) {
  if (lua_type(L, idx) != LUA_TBOOLEAN) input_error(what, ": expected a boolean, got ", type_of(L, idx));
  return lua_toboolean(L, idx);
}

inline void check_table(lua_State* L, int idx, const std::string& what) {
  if (!lua_istable(L, idx)) input_error(what, ": expected a table, got ", type_of(L, idx));
}

// An index into n things: "<kind> index 7 out of range [0, 5)".
inline int check_index(int64_t i, int n, const std::string& kind) {
  if (i < 0 || i >= n) input_error(kind, " index ", i, " out of range [0, ", n, ")");
  return static_cast<int>(i);
}

// read(top) on the value just pushed at the stack top, which is popped
// again whether read returns or throws.
template <class F>
auto read_pushed(lua_State* L, F&& read) {
  struct Pop {
    lua_State* L;
    int top;
    ~Pop() { lua_settop(L, top - 1); }
  } pop{L, lua_gettop(L)};
  return read(pop.top);
}

// read(top) on field `key` of the table at idx.
template <class F>
auto with_field(lua_State* L, int idx, const char* key, F&& read) {
  lua_getfield(L, idx, key);
  return read_pushed(L, read);
}

// read(top) on element k of the sequence at idx.
template <class F>
auto with_index(lua_State* L, int idx, size_t k, F&& read) {
  lua_rawgeti(L, idx, static_cast<lua_Integer>(k));
  return read_pushed(L, read);
}

// A vector as a Lua sequence {x, y[, z]} of exactly D numbers.
template <int D>
typename Dim<D>::Vec to_vec(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  if (!lua_istable(L, idx)) input_error(what, ": expected a table of ", D, " numbers, got ", type_of(L, idx));
  const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, idx));
  if (n != D) input_error(what, ": expected ", D, " components for a ", D, "D simulation, got ", n);
  typename Dim<D>::Vec v;
  for (int c = 0; c < D; ++c) {
    lua_rawgeti(L, idx, c + 1);
    const int ok = lua_type(L, -1) == LUA_TNUMBER;
    const double x = lua_tonumber(L, -1);
    lua_pop(L, 1);
    if (!ok || !std::isfinite(x)) input_error(what, ": component ", c + 1, " is not a finite number");
    v[c] = x;
  }
  return v;
}

template <class V>
void push_vec(lua_State* L, const V& v) {
  lua_createtable(L, static_cast<int>(v.size()), 0);
  for (int c = 0; c < static_cast<int>(v.size()); ++c) {
    lua_pushnumber(L, v[c]);
    lua_rawseti(L, -2, c + 1);
  }
}

// A sequence of vectors as a table of {x, y[, z]} tables.
template <class V>
void push_vecs(lua_State* L, const std::vector<V>& vs) {
  lua_createtable(L, static_cast<int>(vs.size()), 0);
  for (size_t k = 0; k < vs.size(); ++k) {
    push_vec(L, vs[k]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
}

inline void push_numbers(lua_State* L, const std::vector<double>& v) {
  lua_createtable(L, static_cast<int>(v.size()), 0);
  for (size_t k = 0; k < v.size(); ++k) {
    lua_pushnumber(L, v[k]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
}

inline void push_integers(lua_State* L, const std::vector<int>& v) {
  lua_createtable(L, static_cast<int>(v.size()), 0);
  for (size_t k = 0; k < v.size(); ++k) {
    lua_pushinteger(L, v[k]);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
}

// Builds the Lua table of a record at the stack top, one named field a call:
//   TableWriter(L, 2).number("depth", o.depth).integer("i", o.i);
// Integers stay Lua integers (math.type and tostring tell them apart).
class TableWriter {
 public:
  TableWriter(lua_State* L, int fields) : L_(L) { lua_createtable(L, 0, fields); }
  TableWriter& number(const char* key, double v) { lua_pushnumber(L_, v); return set(key); }
  TableWriter& integer(const char* key, int64_t v) { lua_pushinteger(L_, static_cast<lua_Integer>(v)); return set(key); }
  TableWriter& boolean(const char* key, bool v) { lua_pushboolean(L_, v); return set(key); }
  TableWriter& text(const char* key, const std::string& v) { lua_pushstring(L_, v.c_str()); return set(key); }
  template <class V>
  TableWriter& vec(const char* key, const V& v) { push_vec(L_, v); return set(key); }
  // The value the caller pushed as field `key`.
  TableWriter& set(const char* key) {
    lua_setfield(L_, -2, key);
    return *this;
  }

 private:
  lua_State* L_;
};

inline std::vector<double> to_numbers(lua_State* L, int idx, const std::string& what) {
  idx = lua_absindex(L, idx);
  check_table(L, idx, what);
  const size_t n = lua_rawlen(L, idx);
  std::vector<double> out(n);
  for (size_t k = 0; k < n; ++k) {
    lua_rawgeti(L, idx, static_cast<lua_Integer>(k + 1));
    const int ok = lua_type(L, -1) == LUA_TNUMBER;
    out[k] = lua_tonumber(L, -1);
    lua_pop(L, 1);
    if (!ok || !std::isfinite(out[k])) input_error(what, "[", k + 1, "]: expected a finite number");
  }
  return out;
}

// Field access on an options table at idx. Each pushes nothing on return.
// Unknown option names are rejected by check_keys().
inline bool has_field(lua_State* L, int idx, const char* key) {
  const int t = lua_getfield(L, idx, key);
  lua_pop(L, 1);
  return t != LUA_TNIL;
}

inline double number_field(lua_State* L, int idx, const char* key, const std::string& ctx) {
  lua_getfield(L, idx, key);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    input_error(ctx, ": missing field '", key, "'");
  }
  const int ok = lua_type(L, -1) == LUA_TNUMBER;
  const double v = lua_tonumber(L, -1);
  const std::string t = type_of(L, -1);
  lua_pop(L, 1);
  if (!ok) input_error(ctx, ": field '", key, "' expected a number, got ", t);
  if (!std::isfinite(v)) input_error(ctx, ": field '", key, "' is ", v, ", expected a finite number");
  return v;
}

inline double number_field_or(lua_State* L, int idx, const char* key, double fallback, const std::string& ctx) {
  return has_field(L, idx, key) ? number_field(L, idx, key, ctx) : fallback;
}

// Field `key` as read(top) when it is a value of Lua type `type` (a `kind`
// in the message), fallback when it is nil.
template <class T, class Read>
T typed_field_or(lua_State* L, int idx, const char* key, T fallback, const std::string& ctx, int type, const char* kind,
                 Read read) {
  return with_field(L, idx, key, [&](int top) -> T {
    if (lua_isnil(L, top)) return fallback;
    if (lua_type(L, top) != type) input_error(ctx, ": field '", key, "' expected a ", kind, ", got ", type_of(L, top));
    return read(top);
  });
}

inline std::string string_field_or(lua_State* L, int idx, const char* key, const std::string& fallback,
                                   const std::string& ctx) {
  return typed_field_or<std::string>(L, idx, key, fallback, ctx, LUA_TSTRING, "string",
                                     [&](int top) { return std::string(lua_tostring(L, top)); });
}

inline bool bool_field_or(lua_State* L, int idx, const char* key, bool fallback, const std::string& ctx) {
  return typed_field_or<bool>(L, idx, key, fallback, ctx, LUA_TBOOLEAN, "boolean",
                              [&](int top) { return lua_toboolean(L, top) != 0; });
}

template <int D>
typename Dim<D>::Vec vec_field(lua_State* L, int idx, const char* key, const std::string& ctx) {
  if (!has_field(L, idx, key)) input_error(ctx, ": missing field '", key, "'");
  return with_field(L, idx, key, [&](int top) { return to_vec<D>(L, top, ctx + ": field '" + key + "'"); });
}

template <int D>
typename Dim<D>::Vec vec_field_or(lua_State* L, int idx, const char* key, const typename Dim<D>::Vec& fallback,
                                  const std::string& ctx) {
  return has_field(L, idx, key) ? vec_field<D>(L, idx, key, ctx) : fallback;
}

// The field `key` ('box' by default) as {lo = {...}, hi = {...}}: "ctx: box: expected a table",
// "ctx.box: missing field 'lo'".
template <int D>
Box<D> box_field(lua_State* L, int idx, const std::string& ctx, const char* key = "box") {
  return with_field(L, idx, key, [&](int top) {
    check_table(L, top, ctx + ": " + key);
    return Box<D>{vec_field<D>(L, top, "lo", ctx + "." + key), vec_field<D>(L, top, "hi", ctx + "." + key)};
  });
}

// Rejects keys of the options table at idx that are not in `known`
// (a typo such as {veloctiy = ...} is an error, not a silently ignored option).
inline void check_keys(lua_State* L, int idx, std::initializer_list<const char*> known, const std::string& ctx) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    lua_pop(L, 1);  // value
    bool ok = false;
    std::string key = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : std::string("<non-string key>");
    for (const char* k : known) ok = ok || key == k;
    if (!ok) {
      lua_pop(L, 1);
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      input_error(ctx, ": unknown option '", key, "' (known: ", list, ")");
    }
  }
}

// The table at idx as law parameters: names to numbers.
inline LawParams law_params_at(lua_State* L, int idx, const std::string& ctx) {
  idx = lua_absindex(L, idx);
  if (!lua_istable(L, idx)) input_error(ctx, ": expected a table of numbers");
  LawParams out;
  lua_pushnil(L);
  while (lua_next(L, idx) != 0) {
    if (lua_type(L, -2) != LUA_TSTRING || lua_type(L, -1) != LUA_TNUMBER) {
      lua_pop(L, 2);
      input_error(ctx, " must map names to numbers");
    }
    out[lua_tostring(L, -2)] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  return out;
}

// The field `key` ('params' by default) of the table at idx as law parameters.
inline LawParams law_params_field(lua_State* L, int idx, const std::string& ctx, const char* key = "params") {
  return with_field(L, idx, key, [&](int top) {
    if (!lua_istable(L, top)) input_error(ctx, ": field '", key, "' expected a table of numbers");
    return law_params_at(L, top, ctx + ": field '" + key + "'");
  });
}

}  // namespace demlab::lua
