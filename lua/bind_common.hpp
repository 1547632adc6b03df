#pragma once
// Shared by the bind_*.cpp files: the run context stored in the Lua registry,
// and the one way a method of "demlab.Simulation" is declared and dispatched.
//
// A method is a row of a table (SimMethod): its name and its entry point,
// which picks the body for the simulation's dimension (dispatch). A body is
// a template over the dimension,
//
//   method<step<2>, step<3>>("step"),
//
// or, for a method whose body is one engine call, declared in its row with
// accessor():
//
//   accessor<arg::Finite>("set_skin", {"c_tol"}, [](auto& s, double c) { s.set_skin(c); }),
//
// reads its arguments by kind (arg:: below; the names make the messages,
// "set_skin: c_tol: expected a number, got nil"), calls the function and
// pushes what it returns (nothing, a number, an integer, a boolean, a
// vector, a sequence of them, or nil for an empty std::optional).
// A family of methods in its own file exports its table (as
// thermal_methods() does) and register_simulation adds it in one line.
#include <array>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "lua/guarded.hpp"
#include "lua/run_context.hpp"
#include "lua/sim_handle.hpp"

extern "C" {
#include <lauxlib.h>
#include <lua.h>
}

namespace demlab::lua {

inline constexpr const char* kContextKey = "demlab.context";

// Adds demlab.extract (lua/bind_extract.cpp) to the module table at `module`.
void add_extract(lua_State* L, int module);

inline RunContext& context(lua_State* L) {
  lua_getfield(L, LUA_REGISTRYINDEX, kContextKey);
  auto* ctx = static_cast<RunContext*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return *ctx;
}

template <int D>
using VecD = typename Dim<D>::Vec;

template <int D>
constexpr int dim_of(const Simulation<D>&) {
  return D;
}

// --- method rows and the dispatch ---

// One C function per method and no upvalues: lua/checkpoint.cpp wraps the
// entry points and calls them as plain C functions.
struct SimMethod {
  const char* name;
  lua_CFunction call;
};

template <int D>
using Body = int (*)(lua_State*, Simulation<D>&);

// The one dispatch: the body for the dimension of the simulation at index 1.
template <Body<2> F2, Body<3> F3>
int dispatch(lua_State* L) {
  SimHandle& h = check_simulation(L, 1);
  return h.dim == 2 ? F2(L, *h.s2) : F3(L, *h.s3);
}

// A row whose body is a template over the dimension.
template <Body<2> F2, Body<3> F3>
SimMethod method(const char* name) {
  return {name, guarded<dispatch<F2, F3>>};
}

// Sets each row's entry point in the table at the stack top.
void add_methods(lua_State* L, std::span<const SimMethod> methods);

// The heat and wear methods (lua/bind_thermal.cpp).
std::span<const SimMethod> thermal_methods();
// The probe methods (lua/bind_probes.cpp).
std::span<const SimMethod> probe_methods();
// The packing cache methods (lua/bind_packing.cpp).
std::span<const SimMethod> packing_methods();

// --- argument kinds of accessor() rows ---

struct ArgName {
  const char* method;
  const char* arg;
  std::string what() const { return std::string(method) + ": " + arg; }
};

namespace arg {

struct Finite {
  template <int D>
  static double read(lua_State* L, int i, ArgName n, Simulation<D>&) { return to_finite(L, i, n.what()); }
};
struct Int {
  template <int D>
  static int read(lua_State* L, int i, ArgName n, Simulation<D>&) {
    return static_cast<int>(to_integer(L, i, n.what()));
  }
};
struct Bool {
  template <int D>
  static bool read(lua_State* L, int i, ArgName n, Simulation<D>&) { return to_bool(L, i, n.what()); }
};
struct Text {
  template <int D>
  static std::string read(lua_State* L, int i, ArgName n, Simulation<D>&) { return to_string(L, i, n.what()); }
};
struct Vec {
  template <int D>
  static VecD<D> read(lua_State* L, int i, ArgName n, Simulation<D>&) { return to_vec<D>(L, i, n.what()); }
};
// A set of particles (members()). Read after the other arguments, so that a
// wrong scalar argument is reported first.
struct Particles {
  static constexpr bool kLast = true;
  template <int D>
  static std::vector<int> read(lua_State* L, int i, ArgName n, Simulation<D>& s) { return members(L, i, s, n.what()); }
};
// Indices checked against the engine's count: "wall index 3 out of range [0, 2)".
struct Wall {
  template <int D>
  static int read(lua_State* L, int i, ArgName n, Simulation<D>& s) {
    return check_index(to_integer(L, i, n.what()), static_cast<int>(s.walls().size()), "wall");
  }
};
struct Group {
  template <int D>
  static int read(lua_State* L, int i, ArgName n, Simulation<D>& s) {
    return check_index(to_integer(L, i, n.what()), static_cast<int>(s.groups().size()), "group");
  }
};
// "temperature: particle index 9 out of range [0, 4)".
struct Particle {
  template <int D>
  static int read(lua_State* L, int i, ArgName n, Simulation<D>& s) {
    return check_index(to_integer(L, i, n.what()), s.particles().size(), std::string(n.method) + ": particle");
  }
};
// The argument may be nil or absent: an empty optional.
template <class K>
struct Opt {
  template <int D>
  static auto read(lua_State* L, int i, ArgName n, Simulation<D>& s) {
    using T = decltype(K::read(L, i, n, s));
    return lua_isnoneornil(L, i) ? std::optional<T>() : std::optional<T>(K::read(L, i, n, s));
  }
};

}  // namespace arg

// --- accessor(): the body read from the row ---

namespace detail {

template <class K>
constexpr bool read_last() {
  if constexpr (requires { K::kLast; }) return K::kLast;
  else return false;
}

template <class T>
void push_value(lua_State* L, const T& v) {
  if constexpr (std::is_same_v<T, bool>) lua_pushboolean(L, v);
  else if constexpr (std::is_integral_v<T>) lua_pushinteger(L, static_cast<lua_Integer>(v));
  else if constexpr (std::is_floating_point_v<T>) lua_pushnumber(L, v);
  else if constexpr (std::is_same_v<T, std::vector<double>>) push_numbers(L, v);
  else if constexpr (std::is_same_v<T, std::vector<int>>) push_integers(L, v);
  else if constexpr (requires { v.size(); v[0].size(); }) push_vecs(L, v);
  else if constexpr (requires { typename T::value_type; v.has_value(); }) {
    if (v) push_value(L, *v);
    else lua_pushnil(L);
  } else push_vec(L, v);
}

// The names of an accessor row for its messages: the method, then its
// arguments. F, the row's lambda, is a type of its own for each row.
template <class F>
inline std::array<const char*, 4> row_names{};

template <class F, class... K, int D, std::size_t... I>
int call_accessor(lua_State* L, Simulation<D>& s, std::index_sequence<I...>) {
  [[maybe_unused]] const auto& names = row_names<F>;
  std::tuple<decltype(K::read(L, 0, ArgName{}, s))...> a;
  [[maybe_unused]] auto read = [&]<std::size_t J, class KJ>(bool last) {
    const ArgName name{names[0], names[J + 1]};
    if (read_last<KJ>() == last) std::get<J>(a) = KJ::read(L, static_cast<int>(J) + 2, name, s);
  };
  (read.template operator()<I, K>(false), ...);
  (read.template operator()<I, K>(true), ...);
  if constexpr (std::is_void_v<decltype(F{}(s, std::get<I>(a)...))>) {
    F{}(s, std::get<I>(a)...);
    return 0;
  } else {
    push_value(L, F{}(s, std::get<I>(a)...));
    return 1;
  }
}

template <int D, class F, class... K>
int accessor_body(lua_State* L, Simulation<D>& s) {
  return call_accessor<F, K...>(L, s, std::index_sequence_for<K...>{});
}

}  // namespace detail

// A row whose body is f(sim, arguments...): arguments of kinds K..., named by `args`.
template <class... K, class F>
SimMethod accessor(const char* name, std::array<const char*, sizeof...(K)> args, F) {
  static_assert(sizeof...(K) <= 3, "row_names holds three argument names");
  detail::row_names<F>[0] = name;
  for (std::size_t k = 0; k < args.size(); ++k) detail::row_names<F>[k + 1] = args[k];
  return method<&detail::accessor_body<2, F, K...>, &detail::accessor_body<3, F, K...>>(name);
}

}  // namespace demlab::lua
