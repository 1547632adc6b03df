// The "demlab.Simulation" userdata: construction, set-up, stepping and
// measurement methods. Each Lua method is a guarded<> C function that reads
// its arguments, then dispatches to a template over the dimension.
#include <cmath>
#include <algorithm>
#include <fstream>
#include <sstream>

#include "engine/io/snapshot.hpp"
#include "engine/sim/measure.hpp"
#include "engine/specimen/generate.hpp"
#include "lua/bind_common.hpp"
#include "lua/checkpoint.hpp"
#include "lua/sandbox.hpp"
#include "lua/guarded.hpp"
#include "lua/lua_util.hpp"
#include "lua/sim_handle.hpp"

namespace demlab::lua {
namespace {

template <int D>
using VecD = typename Dim<D>::Vec;

SimHandle& self(lua_State* L) { return check_simulation(L, 1); }

int check_index(int64_t i, int n, const char* kind) {
  if (i < 0 || i >= n) input_error(kind, " index ", i, " out of range [0, ", n, ")");
  return static_cast<int>(i);
}

#define DISPATCH(name)                                                          \
  int name(lua_State* L) {                                                      \
    SimHandle& h = self(L);                                                     \
    return h.dim == 2 ? name##_<2>(L, *h.s2) : name##_<3>(L, *h.s3);            \
  }

// --- materials ---

template <int D>
int add_material_(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "add_material";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"name", "density", "law", "params"}, ctx);
  Material m;
  m.name = string_field_or(L, 2, "name", "", ctx);
  m.density = number_field(L, 2, "density", ctx);
  m.law = string_field_or(L, 2, "law", "", ctx);
  if (m.law.empty()) input_error(ctx, ": missing field 'law'");
  m.params = law_params_field(L, 2, ctx);
  lua_pushinteger(L, s.add_material(m));
  return 1;
}
DISPATCH(add_material)

// sim:set_interaction(material_a, material_b, {law =, params =}): the law of
// contacts between two different materials (same-material pairs use their own).
template <int D>
int set_interaction_(lua_State* L, Simulation<D>& s) {
  const int n = static_cast<int>(s.materials().size());
  int mats[2];
  for (int k = 0; k < 2; ++k) {
    const int64_t m = to_integer(L, 2 + k, k == 0 ? "set_interaction: material_a" : "set_interaction: material_b");
    if (m < 0 || m >= n) input_error("set_interaction: material index ", m, " out of range [0, ", n, ")");
    mats[k] = static_cast<int>(m);
  }
  const std::string ctx = cat("set_interaction '", s.materials()[mats[0]].name, "' and '", s.materials()[mats[1]].name, "'");
  check_table(L, 4, ctx);
  check_keys(L, 4, {"law", "params"}, ctx);
  const std::string law = string_field_or(L, 4, "law", "", ctx);
  if (law.empty()) input_error(ctx, ": missing field 'law'");
  s.set_interaction(mats[0], mats[1], law, law_params_field(L, 4, ctx));
  return 0;
}
DISPATCH(set_interaction)

template <int D>
int material_index_(lua_State* L, Simulation<D>& s) {
  const int k = s.material_index(to_string(L, 2, "material_index: name"));
  if (k < 0) lua_pushnil(L); else lua_pushinteger(L, k);
  return 1;
}
DISPATCH(material_index)

template <int D>
int set_particle_material_(lua_State* L, Simulation<D>& s) {
  const int mat = static_cast<int>(to_integer(L, 3, "set_particle_material: material"));
  const std::vector<int> ids = members(L, 2, s, "set_particle_material: particles");
  for (int i : ids) s.set_particle_material(i, mat);
  return 0;
}
DISPATCH(set_particle_material)

// --- particles ---

template <int D>
int add_particle_(lua_State* L, Simulation<D>& s) {
  const VecD<D> x = to_vec<D>(L, 2, "add_particle: position");
  const double r = to_finite(L, 3, "add_particle: radius");
  const int mat = static_cast<int>(to_integer(L, 4, "add_particle: material"));
  lua_pushinteger(L, s.add_particle(x, r, mat));
  return 1;
}
DISPATCH(add_particle)

template <int D>
int add_particles_(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "add_particles";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"positions", "radii", "material"}, ctx);
  const int mat = static_cast<int>(number_field(L, 2, "material", ctx));
  lua_getfield(L, 2, "radii");
  std::vector<double> radii = to_numbers(L, -1, ctx + ": radii");
  lua_pop(L, 1);
  lua_getfield(L, 2, "positions");
  check_table(L, -1, ctx + ": positions");
  const size_t n = lua_rawlen(L, -1);
  if (n != radii.size()) {
    lua_pop(L, 1);
    input_error(ctx, ": ", n, " positions but ", radii.size(), " radii");
  }
  std::vector<VecD<D>> pos(n);
  for (size_t k = 0; k < n; ++k) {
    lua_rawgeti(L, -1, static_cast<lua_Integer>(k + 1));
    try {
      pos[k] = to_vec<D>(L, -1, cat(ctx, ": positions[", k + 1, "]"));
    } catch (...) {
      lua_pop(L, 2);
      throw;
    }
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  const int first = s.particles().size();
  for (size_t k = 0; k < n; ++k) s.add_particle(pos[k], radii[k], mat);
  lua_pushinteger(L, first);
  lua_pushinteger(L, static_cast<lua_Integer>(n));
  return 2;
}
DISPATCH(add_particles)

// A whitespace file, one particle per line: x y r (2D) or x y z r (3D); '#' starts a comment.
template <int D>
int read_particles_(lua_State* L, Simulation<D>& s) {
  const std::string path = checked_read_path(context(L), to_string(L, 2, "read_particles: file"), "sim:read_particles");
  const int mat = static_cast<int>(to_integer(L, 3, "read_particles: material"));
  std::ifstream in(path);
  if (!in) input_error("particle file '", path, "': cannot open it (missing or unreadable)");
  std::vector<std::pair<VecD<D>, double>> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream is(line);
    std::vector<double> v;
    std::string tok;
    while (is >> tok) {
      try {
        size_t used = 0;
        v.push_back(std::stod(tok, &used));
        if (used != tok.size()) throw std::invalid_argument(tok);
      } catch (const std::exception&) {
        input_error(path, ":", lineno, ": '", tok, "' is not a number");
      }
    }
    if (v.empty()) continue;
    if (static_cast<int>(v.size()) != D + 1)
      input_error(path, ":", lineno, ": expected ", D + 1, " numbers (", D == 2 ? "x y r" : "x y z r", "), got ",
                  v.size());
    VecD<D> x;
    for (int c = 0; c < D; ++c) x[c] = v[c];
    if (!x.allFinite() || !(v[D] > 0.0) || !std::isfinite(v[D]))
      input_error(path, ":", lineno, ": expected finite coordinates and a radius > 0");
    rows.emplace_back(x, v[D]);
  }
  if (rows.empty()) input_error("particle file '", path, "': no particles in it");
  const int first = s.particles().size();
  for (const auto& [x, r] : rows) s.add_particle(x, r, mat);
  lua_pushinteger(L, first);
  lua_pushinteger(L, static_cast<lua_Integer>(rows.size()));
  return 2;
}
DISPATCH(read_particles)

// Random radii and non-overlapping random positions in a box (or a cylinder in 3D).
template <int D>
int generate_(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "generate";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"n", "radius", "box", "shape", "seed", "material", "attempts"}, ctx);
  const int n = static_cast<int>(number_field(L, 2, "n", ctx));
  const int mat = static_cast<int>(number_field(L, 2, "material", ctx));
  const uint64_t seed = static_cast<uint64_t>(number_field_or(L, 2, "seed", 1, ctx));
  const int attempts = static_cast<int>(number_field_or(L, 2, "attempts", 2000, ctx));
  const std::string shape = string_field_or(L, 2, "shape", "box", ctx);
  RadiusDistribution dist;
  lua_getfield(L, 2, "radius");
  if (!lua_istable(L, -1)) {
    lua_pop(L, 1);
    input_error(ctx, ": field 'radius' expected a table {min=, max=[, mean=, sd=]}");
  }
  const int rt = lua_gettop(L);
  try {
    check_keys(L, rt, {"min", "max", "mean", "sd", "dist"}, ctx + ".radius");
    const std::string kind = string_field_or(L, rt, "dist", has_field(L, rt, "sd") ? "normal" : "uniform", ctx);
    if (kind != "uniform" && kind != "normal")
      input_error(ctx, ".radius: dist = '", kind, "', expected 'uniform' or 'normal'");
    dist.kind = kind == "normal" ? RadiusDistribution::kNormal : RadiusDistribution::kUniform;
    dist.r_min = number_field(L, rt, "min", ctx + ".radius");
    dist.r_max = number_field(L, rt, "max", ctx + ".radius");
    if (dist.kind == RadiusDistribution::kNormal) {
      dist.mean = number_field(L, rt, "mean", ctx + ".radius");
      dist.sd = number_field(L, rt, "sd", ctx + ".radius");
    }
  } catch (...) {
    lua_settop(L, rt - 1);
    throw;
  }
  lua_pop(L, 1);
  lua_getfield(L, 2, "box");
  const int bt = lua_gettop(L);
  Box<D> box;
  try {
    check_table(L, bt, ctx + ": box");
    box.lo = vec_field<D>(L, bt, "lo", ctx + ".box");
    box.hi = vec_field<D>(L, bt, "hi", ctx + ".box");
  } catch (...) {
    lua_settop(L, bt - 1);
    throw;
  }
  lua_pop(L, 1);
  Rng rng(seed);
  const std::vector<double> radii = sample_radii(n, dist, rng);
  std::vector<VecD<D>> pos;
  if (shape == "box") {
    pos = place_random<D>(box, radii, rng, attempts);
  } else if (shape == "cylinder") {
    if constexpr (D == 3) {
      pos = place_random_cylinder(box, radii, rng, attempts);
    } else {
      input_error(ctx, ": shape 'cylinder' is 3D only");
    }
  } else {
    input_error(ctx, ": shape = '", shape, "', expected 'box' or 'cylinder'");
  }
  const int first = s.particles().size();
  for (size_t k = 0; k < pos.size(); ++k) s.add_particle(pos[k], radii[k], mat);
  lua_pushinteger(L, first);
  lua_pushinteger(L, static_cast<lua_Integer>(pos.size()));
  return 2;
}
DISPATCH(generate)

template <int D>
int count_(lua_State* L, Simulation<D>& s) {
  lua_pushinteger(L, s.particles().size());
  return 1;
}
DISPATCH(count)

template <int D>
int particle_(lua_State* L, Simulation<D>& s) {
  const auto& p = s.particles();
  const int i = check_index(to_integer(L, 2, "particle: index"), p.size(), "particle");
  lua_createtable(L, 0, 8);
  push_vec(L, p.x[i]);
  lua_setfield(L, -2, "x");
  push_vec(L, p.v[i]);
  lua_setfield(L, -2, "v");
  lua_pushnumber(L, p.r[i]);
  lua_setfield(L, -2, "r");
  lua_pushnumber(L, p.m[i]);
  lua_setfield(L, -2, "m");
  lua_pushinteger(L, p.material[i]);
  lua_setfield(L, -2, "material");
  lua_pushinteger(L, p.group[i]);
  lua_setfield(L, -2, "group");
  lua_pushboolean(L, p.is_fixed(i));
  lua_setfield(L, -2, "fixed");
  lua_pushinteger(L, p.id[i]);
  lua_setfield(L, -2, "id");
  return 1;
}
DISPATCH(particle)

template <int D>
int set_velocity_(lua_State* L, Simulation<D>& s) {
  const VecD<D> v = to_vec<D>(L, 3, "set_velocity: velocity");
  const std::vector<int> ids = members(L, 2, s, "set_velocity: particles");
  for (int i : ids) s.particles().v[i] = v;
  return 0;
}
DISPATCH(set_velocity)

// sim:select{box = {lo = {...}, hi = {...}}} or sim:select(function(x, r, i) return ... end)
template <int D>
int select_(lua_State* L, Simulation<D>& s) {
  const auto& p = s.particles();
  if (lua_isfunction(L, 2)) {
    lua_newtable(L);  // result, index 3
    lua_Integer k = 0;
    for (int i = 0; i < p.size(); ++i) {
      lua_pushvalue(L, 2);
      push_vec(L, p.x[i]);
      lua_pushnumber(L, p.r[i]);
      lua_pushinteger(L, i);
      lua_call(L, 3, 1);  // no C++ object with a destructor is alive here
      const bool take = lua_toboolean(L, -1);
      lua_pop(L, 1);
      if (take) {
        lua_pushinteger(L, i);
        lua_rawseti(L, 3, ++k);
      }
    }
    return 1;
  }
  const std::string ctx = "select";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"box"}, ctx);
  lua_getfield(L, 2, "box");
  const int bt = lua_gettop(L);
  VecD<D> lo, hi;
  try {
    check_table(L, bt, ctx + ": box");
    lo = vec_field<D>(L, bt, "lo", ctx + ".box");
    hi = vec_field<D>(L, bt, "hi", ctx + ".box");
  } catch (...) {
    lua_settop(L, bt - 1);
    throw;
  }
  lua_pop(L, 1);
  std::vector<int> out;
  for (int i = 0; i < p.size(); ++i)
    if ((p.x[i].array() >= lo.array()).all() && (p.x[i].array() <= hi.array()).all()) out.push_back(i);
  push_integers(L, out);
  return 1;
}
DISPATCH(select)

template <int D>
int bounds_(lua_State* L, Simulation<D>& s) {
  std::vector<int> ids;
  if (!lua_isnoneornil(L, 2)) ids = members(L, 2, s, "bounds: particles");
  if (s.particles().size() == 0 || (!lua_isnoneornil(L, 2) && ids.empty())) input_error("bounds: no particles");
  VecD<D> lo, hi;
  bounds(s, ids, lo, hi);
  push_vec(L, lo);
  push_vec(L, hi);
  return 2;
}
DISPATCH(bounds)

template <int D>
int mean_position_(lua_State* L, Simulation<D>& s) {
  const std::vector<int> ids = members(L, 2, s, "mean_position: particles");
  if (ids.empty()) input_error("mean_position: no particles");
  push_vec(L, mean_position(s, ids));
  return 1;
}
DISPATCH(mean_position)

template <int D>
int positions_(lua_State* L, Simulation<D>& s) {
  const auto& p = s.particles();
  lua_createtable(L, p.size(), 0);
  for (int i = 0; i < p.size(); ++i) {
    push_vec(L, p.x[i]);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}
DISPATCH(positions)

template <int D>
int radii_(lua_State* L, Simulation<D>& s) {
  push_numbers(L, s.particles().r);
  return 1;
}
DISPATCH(radii)

// --- walls and clamped groups ---

template <int D>
int add_wall_(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "add_wall";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"point", "normal", "velocity", "name"}, ctx);
  const VecD<D> point = vec_field<D>(L, 2, "point", ctx);
  const VecD<D> normal = vec_field<D>(L, 2, "normal", ctx);
  const VecD<D> vel = vec_field_or<D>(L, 2, "velocity", VecD<D>::Zero(), ctx);
  const std::string name = string_field_or(L, 2, "name", "", ctx);
  lua_pushinteger(L, s.add_wall(point, normal, vel, name));
  return 1;
}
DISPATCH(add_wall)

template <int D>
int wall_(lua_State* L, Simulation<D>& s) {
  const int w = check_index(to_integer(L, 2, "wall: index"), static_cast<int>(s.walls().size()), "wall");
  const PlaneWall<D>& wall = s.walls()[w];
  lua_createtable(L, 0, 6);
  push_vec(L, wall.point);
  lua_setfield(L, -2, "point");
  push_vec(L, wall.normal);
  lua_setfield(L, -2, "normal");
  push_vec(L, wall.velocity);
  lua_setfield(L, -2, "velocity");
  push_vec(L, wall.force);
  lua_setfield(L, -2, "force");
  lua_pushnumber(L, wall.work);
  lua_setfield(L, -2, "work");
  lua_pushstring(L, wall.name.c_str());
  lua_setfield(L, -2, "name");
  lua_pushinteger(L, wall_contact_count(s, w));
  lua_setfield(L, -2, "contacts");
  return 1;
}
DISPATCH(wall)

template <int D>
int wall_count_(lua_State* L, Simulation<D>& s) {
  lua_pushinteger(L, static_cast<lua_Integer>(s.walls().size()));
  return 1;
}
DISPATCH(wall_count)

template <int D>
int wall_force_(lua_State* L, Simulation<D>& s) {
  const int w = check_index(to_integer(L, 2, "wall_force: index"), static_cast<int>(s.walls().size()), "wall");
  push_vec(L, s.walls()[w].force);
  return 1;
}
DISPATCH(wall_force)

template <int D>
int set_wall_velocity_(lua_State* L, Simulation<D>& s) {
  const int w = static_cast<int>(to_integer(L, 2, "set_wall_velocity: wall"));
  s.set_wall_velocity(w, to_vec<D>(L, 3, "set_wall_velocity: velocity"));
  return 0;
}
DISPATCH(set_wall_velocity)

template <int D>
int set_wall_position_(lua_State* L, Simulation<D>& s) {
  const int w = check_index(to_integer(L, 2, "set_wall_position: wall"), static_cast<int>(s.walls().size()), "wall");
  s.walls()[w].point = to_vec<D>(L, 3, "set_wall_position: point");
  return 0;
}
DISPATCH(set_wall_position)

template <int D>
int set_wall_active_(lua_State* L, Simulation<D>& s) {
  const int w = static_cast<int>(to_integer(L, 2, "set_wall_active: wall"));
  s.set_wall_active(w, to_bool(L, 3, "set_wall_active: active"));
  return 0;
}
DISPATCH(set_wall_active)

template <int D>
int add_group_(lua_State* L, Simulation<D>& s) {
  const std::string name = to_string(L, 2, "add_group: name");
  const VecD<D> v = lua_isnoneornil(L, 4) ? VecD<D>::Zero() : to_vec<D>(L, 4, "add_group: velocity");
  const std::vector<int> ids = members(L, 3, s, "add_group: particles");
  if (ids.empty()) input_error("add_group '", name, "': no particles selected");
  lua_pushinteger(L, s.add_group(name, ids, v));
  return 1;
}
DISPATCH(add_group)

template <int D>
int group_(lua_State* L, Simulation<D>& s) {
  const int g = check_index(to_integer(L, 2, "group: index"), static_cast<int>(s.groups().size()), "group");
  const ClampGroup<D>& grp = s.groups()[g];
  lua_createtable(L, 0, 6);
  lua_pushstring(L, grp.name.c_str());
  lua_setfield(L, -2, "name");
  push_vec(L, grp.force);
  lua_setfield(L, -2, "force");
  push_vec(L, grp.velocity);
  lua_setfield(L, -2, "velocity");
  lua_pushinteger(L, static_cast<lua_Integer>(grp.members.size()));
  lua_setfield(L, -2, "count");
  push_vec(L, mean_position(s, grp.members));
  lua_setfield(L, -2, "centroid");
  push_integers(L, grp.members);
  lua_setfield(L, -2, "members");
  return 1;
}
DISPATCH(group)

template <int D>
int group_force_(lua_State* L, Simulation<D>& s) {
  const int g = check_index(to_integer(L, 2, "group_force: index"), static_cast<int>(s.groups().size()), "group");
  push_vec(L, s.groups()[g].force);
  return 1;
}
DISPATCH(group_force)

template <int D>
int set_group_velocity_(lua_State* L, Simulation<D>& s) {
  const int g = static_cast<int>(to_integer(L, 2, "set_group_velocity: group"));
  s.set_group_velocity(g, to_vec<D>(L, 3, "set_group_velocity: velocity"));
  return 0;
}
DISPATCH(set_group_velocity)

// --- global settings ---

template <int D>
int set_gravity_(lua_State* L, Simulation<D>& s) {
  s.set_gravity(to_vec<D>(L, 2, "set_gravity: g"));
  return 0;
}
DISPATCH(set_gravity)

template <int D>
int set_damping_(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "set_damping";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"kind", "alpha", "alpha_t", "alpha_r"}, ctx);
  const std::string kind = string_field_or(L, 2, "kind", "local", ctx);
  GlobalDamping d;
  if (kind == "none") d.kind = GlobalDamping::kNone;
  else if (kind == "local") d.kind = GlobalDamping::kLocal;
  else if (kind == "viscous") d.kind = GlobalDamping::kViscous;
  else input_error(ctx, ": kind = '", kind, "', expected 'none', 'local' or 'viscous'");
  const double alpha = number_field_or(L, 2, "alpha", 0.0, ctx);
  d.alpha_t = number_field_or(L, 2, "alpha_t", alpha, ctx);
  d.alpha_r = number_field_or(L, 2, "alpha_r", alpha, ctx);
  s.set_damping(d);
  return 0;
}
DISPATCH(set_damping)

template <int D>
int set_time_step_(lua_State* L, Simulation<D>& s) {
  const double dt = to_finite(L, 2, "set_time_step: dt");
  const bool force = lua_isnoneornil(L, 3) ? false : to_bool(L, 3, "set_time_step: force");
  s.set_time_step(dt, force);
  return 0;
}
DISPATCH(set_time_step)

template <int D>
int set_time_step_fraction_(lua_State* L, Simulation<D>& s) {
  s.set_time_step_fraction(to_finite(L, 2, "set_time_step_fraction: fraction"));
  return 0;
}
DISPATCH(set_time_step_fraction)

template <int D>
int time_step_(lua_State* L, Simulation<D>& s) {
  lua_pushnumber(L, s.time_step());
  return 1;
}
DISPATCH(time_step)

template <int D>
int critical_time_step_(lua_State* L, Simulation<D>& s) {
  lua_pushnumber(L, s.critical_time_step());
  return 1;
}
DISPATCH(critical_time_step)

template <int D>
int set_skin_(lua_State* L, Simulation<D>& s) {
  s.set_skin(to_finite(L, 2, "set_skin: c_tol"));
  return 0;
}
DISPATCH(set_skin)

template <int D>
int set_inertia_scale_(lua_State* L, Simulation<D>& s) {
  s.set_inertia_scale(to_finite(L, 2, "set_inertia_scale: scale"));
  return 0;
}
DISPATCH(set_inertia_scale)

template <int D>
int time_(lua_State* L, Simulation<D>& s) {
  lua_pushnumber(L, s.time());
  return 1;
}
DISPATCH(time)

template <int D>
int steps_(lua_State* L, Simulation<D>& s) {
  lua_pushinteger(L, s.steps());
  return 1;
}
DISPATCH(steps)

template <int D>
int dim_(lua_State* L, Simulation<D>&) {
  lua_pushinteger(L, D);
  return 1;
}
DISPATCH(dim)

template <int D>
int thickness_(lua_State* L, Simulation<D>& s) {
  lua_pushnumber(L, s.thickness());
  return 1;
}
DISPATCH(thickness)

// --- stepping ---

// s.step(n), counting the steps taken (also those of a call that failed
// part-way) and keeping the first divergence in the run context: a protocol
// that catches the error (pcall) and goes on still ends as an incomplete run
// (cli/cmd_run.cpp), not as a complete one with non-finite numbers in it.
template <int D>
void step_counted(lua_State* L, Simulation<D>& s, int64_t n) {
  RunContext& rc = context(L);
  const int64_t before = s.steps();
  try {
    s.step(n);
  } catch (const SimulationError& e) {
    rc.steps += s.steps() - before;
    if (rc.divergence.empty()) rc.divergence = e.what();
    throw;
  }
  rc.steps += s.steps() - before;
}

template <int D>
int step_(lua_State* L, Simulation<D>& s) {
  const int64_t n = lua_isnoneornil(L, 2) ? 1 : to_integer(L, 2, "step: n");
  if (n < 0) input_error("step: n = ", n, ", expected >= 0");
  // In chunks, so that SIGINT/SIGTERM also stops one long step call (the hook
  // only sees Lua instructions); a step itself is never cut short. With
  // checkpointing on, a chunk also ends where a checkpoint is due, and a
  // restart resumes the call at the step its checkpoint was written.
  constexpr int64_t kChunk = 1000;
  RunContext& rc = context(L);
  // only the engine call the protocol made itself (not one inside a callback) checkpoints
  Checkpointing* ck = rc.checkpoint && rc.checkpoint->is_top_call(L) ? rc.checkpoint.get() : nullptr;
  int64_t done = ck ? std::min(n, ck->take_resume(CallPosition::kStep)) : 0;
  while (done < n) {
    int64_t k = std::min(kChunk, n - done);
    if (ck) k = std::max<int64_t>(1, std::min(k, ck->next_due_steps() - rc.steps));
    step_counted(L, s, k);
    done += k;
    if (interrupt_requested() && done < n) {
      const bool saved = ck && ck->at_step_boundary(L, CallPosition{CallPosition::kStep, done}, true);
      input_error("interrupted (", interrupt_signal_name(), ") after ", done, " of ", n, " steps",
                  saved ? "; checkpoint written to " + ck->last_written() : std::string());
    }
    if (ck) ck->at_step_boundary(L, CallPosition{CallPosition::kStep, done}, false);
  }
  return 0;
}
DISPATCH(step)

template <int D>
double ke_ratio(const Simulation<D>& s) {
  const Energy& e = s.energy();
  return e.elastic > 0.0 ? e.kinetic() / e.elastic : (e.kinetic() > 0.0 ? INFINITY : 0.0);
}

// sim:run_until{every = 100, max_steps = 1e6, predicate = function(sim) ... end,
//               unbalanced = 1e-3, ke_ratio = 1e-4}
// Steps in chunks of `every` until the predicate returns true, or every given
// built-in criterion holds, or max_steps is reached. Returns the steps taken
// and why it stopped: "predicate", "criteria" or "max_steps".
template <int D>
int run_until_(lua_State* L, Simulation<D>& s) {
  int64_t every = 100, max_steps = 10000000;
  bool has_unb = false, has_ke = false;
  double unb = 0.0, ke = 0.0;
  {  // options; the strings here are gone before the predicate runs
    const std::string ctx = "run_until";
    check_table(L, 2, ctx);
    check_keys(L, 2, {"every", "max_steps", "predicate", "unbalanced", "ke_ratio"}, ctx);
    every = static_cast<int64_t>(number_field_or(L, 2, "every", 100, ctx));
    max_steps = static_cast<int64_t>(number_field_or(L, 2, "max_steps", 1e7, ctx));
    has_unb = has_field(L, 2, "unbalanced");
    has_ke = has_field(L, 2, "ke_ratio");
    unb = number_field_or(L, 2, "unbalanced", 0, ctx);
    ke = number_field_or(L, 2, "ke_ratio", 0, ctx);
    if (every < 1) input_error(ctx, ": every = ", every, ", expected >= 1");
  }
  lua_settop(L, 2);
  lua_getfield(L, 2, "predicate");  // index 3
  const bool has_pred = lua_isfunction(L, 3);
  if (!has_pred && !lua_isnil(L, 3)) input_error("run_until: predicate must be a function");
  if (!has_pred && !has_unb && !has_ke) input_error("run_until: give a predicate or a criterion (unbalanced, ke_ratio)");
  RunContext& rc = context(L);
  Checkpointing* ck = rc.checkpoint && rc.checkpoint->is_top_call(L) ? rc.checkpoint.get() : nullptr;
  // a restart resumes the call at the chunk its checkpoint was written after
  int64_t taken = ck ? ck->take_resume(CallPosition::kRunUntil) : 0;
  const char* reason = "max_steps";
  while (taken < max_steps) {
    if (ck && taken > 0) {  // a step boundary between chunks, the criteria not met
      const bool stop = interrupt_requested();
      const bool saved = ck->at_step_boundary(L, CallPosition{CallPosition::kRunUntil, taken}, stop);
      if (stop)
        input_error("interrupted (", interrupt_signal_name(), ") after ", taken, " steps of run_until",
                    saved ? "; checkpoint written to " + ck->last_written() : std::string());
    }
    const int64_t n = std::min(every, max_steps - taken);
    step_counted(L, s, n);
    taken += n;
    if (has_unb || has_ke) {
      const bool ok = (!has_unb || s.stats().unbalanced_ratio < unb) && (!has_ke || ke_ratio(s) < ke);
      if (ok) {
        reason = "criteria";
        break;
      }
    }
    if (has_pred) {
      lua_pushvalue(L, 3);
      lua_pushvalue(L, 1);
      lua_call(L, 1, 1);  // no C++ object with a destructor is alive here
      const bool done = lua_toboolean(L, -1);
      lua_pop(L, 1);
      if (done) {
        reason = "predicate";
        break;
      }
    }
  }
  lua_pushinteger(L, taken);
  lua_pushstring(L, reason);
  return 2;
}
DISPATCH(run_until)

template <int D>
int create_bonds_(lua_State* L, Simulation<D>& s) {
  const double tol = lua_isnoneornil(L, 2) ? -1.0 : to_finite(L, 2, "create_bonds: gap tolerance");
  lua_pushinteger(L, s.create_bonds(tol));
  return 1;
}
DISPATCH(create_bonds)

template <int D>
int rebuild_contacts_(lua_State* L, Simulation<D>& s) {
  s.rebuild_contacts();
  return 0;
}
DISPATCH(rebuild_contacts)

// --- measurements ---

template <int D>
int stats_(lua_State* L, Simulation<D>& s) {
  const StepStats& st = s.stats();
  lua_createtable(L, 0, 9);
  auto set = [&](const char* k, double v) {
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
  };
  set("contacts", static_cast<double>(st.contacts));
  set("wall_contacts", static_cast<double>(st.wall_contacts));
  set("bonds_intact", static_cast<double>(st.bonds_intact));
  set("broken_tension", static_cast<double>(st.broken_tension));
  set("broken_shear", static_cast<double>(st.broken_shear));
  set("mean_contact_force", st.mean_contact_force);
  set("unbalanced_ratio", st.unbalanced_ratio);
  set("rebuilds", static_cast<double>(st.rebuilds));
  set("ke_ratio", ke_ratio(s));
  return 1;
}
DISPATCH(stats)

template <int D>
int energy_(lua_State* L, Simulation<D>& s) {
  const Energy& e = s.energy();
  lua_createtable(L, 0, 16);
  auto set = [&](const char* k, double v) {
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
  };
  set("kinetic", e.kinetic());
  set("kinetic_translation", e.kinetic_translation);
  set("kinetic_rotation", e.kinetic_rotation);
  set("elastic", e.elastic);
  set("dissipated", e.dissipated());
  set("external", e.external_work());
  set("damping_global", e.damping_global);
  set("damping_contact", e.damping_contact);
  set("friction", e.friction);
  set("bond_breakage", e.bond_breakage);
  set("wall_work", e.wall_work);
  set("clamp_work", e.clamp_work);
  set("gravity_work", e.gravity_work);
  set("balance", e.balance());
  return 1;
}
DISPATCH(energy)

template <int D>
int porosity_(lua_State* L, Simulation<D>& s) {
  const VecD<D> lo = to_vec<D>(L, 2, "porosity: lo");
  const VecD<D> hi = to_vec<D>(L, 3, "porosity: hi");
  lua_pushnumber(L, porosity(s, lo, hi));
  return 1;
}
DISPATCH(porosity)

template <int D>
int coordination_(lua_State* L, Simulation<D>& s) {
  const Coordination c = coordination(s);
  lua_createtable(L, 0, 4);
  lua_pushnumber(L, c.mean);
  lua_setfield(L, -2, "mean");
  lua_pushnumber(L, c.mechanical);
  lua_setfield(L, -2, "mechanical");
  lua_pushinteger(L, c.rattlers);
  lua_setfield(L, -2, "rattlers");
  lua_pushinteger(L, c.contacts);
  lua_setfield(L, -2, "contacts");
  return 1;
}
DISPATCH(coordination)

template <int D>
int max_overlap_(lua_State* L, Simulation<D>& s) {
  const Overlap o = max_overlap(s);
  lua_createtable(L, 0, 4);
  lua_pushnumber(L, o.depth);
  lua_setfield(L, -2, "depth");
  lua_pushnumber(L, o.ratio);
  lua_setfield(L, -2, "ratio");
  lua_pushinteger(L, o.i);
  lua_setfield(L, -2, "i");
  lua_pushinteger(L, o.j);
  lua_setfield(L, -2, "j");
  return 1;
}
DISPATCH(max_overlap)

// sim:pair_gaps{bonded_only = false, max_gap = math.huge} -> {n =, i = {}, j = {}, gap = {}, sum_r = {}, bonded = {}}
template <int D>
int pair_gaps_(lua_State* L, Simulation<D>& s) {
  bool bonded_only = false;
  double max_gap = INFINITY;
  if (!lua_isnoneornil(L, 2)) {
    check_table(L, 2, "pair_gaps");
    check_keys(L, 2, {"bonded_only", "max_gap"}, "pair_gaps");
    bonded_only = bool_field_or(L, 2, "bonded_only", false, "pair_gaps");
    if (has_field(L, 2, "max_gap")) max_gap = number_field(L, 2, "max_gap", "pair_gaps");
  }
  const std::vector<PairGap> g = pair_gaps(s, bonded_only, max_gap);
  const int n = static_cast<int>(g.size());
  lua_createtable(L, 0, 6);
  lua_pushinteger(L, n);
  lua_setfield(L, -2, "n");
  const char* names[] = {"i", "j", "gap", "sum_r", "bonded"};
  for (int f = 0; f < 5; ++f) {
    lua_createtable(L, n, 0);
    for (int k = 0; k < n; ++k) {
      switch (f) {
        case 0: lua_pushinteger(L, g[k].i); break;
        case 1: lua_pushinteger(L, g[k].j); break;
        case 2: lua_pushnumber(L, g[k].gap); break;
        case 3: lua_pushnumber(L, g[k].sum_r); break;
        default: lua_pushboolean(L, g[k].bonded); break;
      }
      lua_rawseti(L, -2, k + 1);
    }
    lua_setfield(L, -2, names[f]);
  }
  return 1;
}
DISPATCH(pair_gaps)

// sim:snapshot() appends the particles to the run record (and writes VTK with --vtk).
template <int D>
int snapshot_(lua_State* L, Simulation<D>& s) {
  const auto& p = s.particles();
  Snapshot snap;
  snap.dim = D;
  snap.step = static_cast<long>(s.steps());
  snap.time = s.time();
  const int n = p.size();
  snap.x.reserve(static_cast<size_t>(n) * D);
  snap.v.reserve(static_cast<size_t>(n) * D);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < D; ++c) {
      snap.x.push_back(p.x[i][c]);
      snap.v.push_back(p.v[i][c]);
    }
  snap.r.assign(p.r.begin(), p.r.end());
  auto& id = snap.fields["id"];
  auto& mat = snap.fields["material"];
  auto& grp = snap.fields["group"];
  for (int i = 0; i < n; ++i) {
    id.push_back(static_cast<double>(p.id[i]));
    mat.push_back(p.material[i]);
    grp.push_back(p.group[i]);
  }
  // Intact bonds per particle: where the cracks are.
  auto& bonds = snap.fields["bonds"];
  bonds.assign(n, 0.0);
  for (const PairGap& g : pair_gaps(s, true, INFINITY)) {
    bonds[g.i] += 1.0;
    bonds[g.j] += 1.0;
  }
  if (s.thermal()) add_thermal_fields(snap, *s.thermal());  // temperature, wear, tool (§3.8)
  RunContext& rc = context(L);
  if (rc.vtk_writer) rc.vtk_writer(snap);
  rc.record.snapshots.push_back(std::move(snap));
  lua_pushinteger(L, static_cast<lua_Integer>(rc.record.snapshots.size()));
  return 1;
}
DISPATCH(snapshot)

int gc(lua_State* L) {
  auto* h = static_cast<SimHandle*>(luaL_checkudata(L, 1, kSimulationType));
  RunContext& rc = context(L);
  if (h->serial >= 0 && h->serial < static_cast<int>(rc.sims.size())) rc.sims[h->serial] = nullptr;
  h->~SimHandle();
  return 0;
}

int tostring(lua_State* L) {
  SimHandle& h = self(L);
  const int n = h.dim == 2 ? h.s2->particles().size() : h.s3->particles().size();
  lua_pushfstring(L, "demlab.Simulation(%dD, %d particles)", h.dim, n);
  return 1;
}

const luaL_Reg kMethods[] = {
    {"add_material", guarded<add_material>},
    {"material_index", guarded<material_index>},
    {"set_interaction", guarded<set_interaction>},
    {"set_particle_material", guarded<set_particle_material>},
    {"add_particle", guarded<add_particle>},
    {"add_particles", guarded<add_particles>},
    {"read_particles", guarded<read_particles>},
    {"generate", guarded<generate>},
    {"count", guarded<count>},
    {"particle", guarded<particle>},
    {"set_velocity", guarded<set_velocity>},
    {"select", guarded<select>},
    {"bounds", guarded<bounds>},
    {"mean_position", guarded<mean_position>},
    {"positions", guarded<positions>},
    {"radii", guarded<radii>},
    {"add_wall", guarded<add_wall>},
    {"wall", guarded<wall>},
    {"wall_count", guarded<wall_count>},
    {"wall_force", guarded<wall_force>},
    {"set_wall_velocity", guarded<set_wall_velocity>},
    {"set_wall_position", guarded<set_wall_position>},
    {"set_wall_active", guarded<set_wall_active>},
    {"add_group", guarded<add_group>},
    {"group", guarded<group>},
    {"group_force", guarded<group_force>},
    {"set_group_velocity", guarded<set_group_velocity>},
    {"set_gravity", guarded<set_gravity>},
    {"set_damping", guarded<set_damping>},
    {"set_time_step", guarded<set_time_step>},
    {"set_time_step_fraction", guarded<set_time_step_fraction>},
    {"time_step", guarded<time_step>},
    {"critical_time_step", guarded<critical_time_step>},
    {"set_skin", guarded<set_skin>},
    {"set_inertia_scale", guarded<set_inertia_scale>},
    {"time", guarded<time>},
    {"steps", guarded<steps>},
    {"dim", guarded<dim>},
    {"thickness", guarded<thickness>},
    {"step", guarded<step>},
    {"run_until", guarded<run_until>},
    {"create_bonds", guarded<create_bonds>},
    {"rebuild_contacts", guarded<rebuild_contacts>},
    {"stats", guarded<stats>},
    {"energy", guarded<energy>},
    {"porosity", guarded<porosity>},
    {"coordination", guarded<coordination>},
    {"max_overlap", guarded<max_overlap>},
    {"pair_gaps", guarded<pair_gaps>},
    {"snapshot", guarded<snapshot>},
    {nullptr, nullptr},
};

}  // namespace

SimHandle& push_simulation(lua_State* L, int dim, double thickness) {
  // Build the engine first (it may throw), then hand it to the userdata.
  std::unique_ptr<Simulation<2>> s2;
  std::unique_ptr<Simulation<3>> s3;
  if (dim == 2) s2 = std::make_unique<Simulation<2>>(thickness);
  else s3 = std::make_unique<Simulation<3>>(thickness);
  void* mem = lua_newuserdatauv(L, sizeof(SimHandle), 0);
  auto* h = new (mem) SimHandle();
  h->dim = dim;
  h->s2 = std::move(s2);
  h->s3 = std::move(s3);
  RunContext& rc = context(L);
  h->serial = static_cast<int>(rc.sims.size());
  rc.sims.push_back(h);
  luaL_setmetatable(L, kSimulationType);
  return *h;
}

SimHandle& check_simulation(lua_State* L, int idx) {
  return *static_cast<SimHandle*>(luaL_checkudata(L, idx, kSimulationType));
}

void register_simulation(lua_State* L) {
  luaL_newmetatable(L, kSimulationType);
  luaL_newlib(L, kMethods);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, gc);
  lua_setfield(L, -2, "__gc");
  lua_pushcfunction(L, guarded<tostring>);
  lua_setfield(L, -2, "__tostring");
  lua_pop(L, 1);
}

}  // namespace demlab::lua
