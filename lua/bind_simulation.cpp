// The "demlab.Simulation" userdata: construction, set-up, stepping and
// measurement methods, one row each in kMethods (lua/bind_common.hpp): the
// one-call accessors declared in their row, the others as templates over the
// dimension below.
#include <cmath>
#include <algorithm>

#include "engine/io/particle_file.hpp"
#include "engine/io/snapshot.hpp"
#include "engine/sim/control_volume.hpp"
#include "engine/sim/measure.hpp"
#include "engine/specimen/generate.hpp"
#include "lua/bind_common.hpp"
#include "lua/checkpoint.hpp"
#include "lua/sandbox.hpp"
#include "lua/guarded.hpp"

namespace demlab::lua {
namespace {

// Adds the particles; returns the index of the first and the count to Lua.
template <int D>
int push_added(lua_State* L, Simulation<D>& s, const std::vector<VecD<D>>& x, const std::vector<double>& r, int mat) {
  const int first = s.particles().size();
  for (size_t k = 0; k < x.size(); ++k) s.add_particle(x[k], r[k], mat);
  lua_pushinteger(L, first);
  lua_pushinteger(L, static_cast<lua_Integer>(x.size()));
  return 2;
}

// --- materials ---

template <int D>
int add_material(lua_State* L, Simulation<D>& s) {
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

// sim:set_interaction(material_a, material_b, {law =, params =}): the law of
// contacts between two different materials (same-material pairs use their own).
template <int D>
int set_interaction(lua_State* L, Simulation<D>& s) {
  const int n = static_cast<int>(s.materials().size());
  int mats[2];
  for (int k = 0; k < 2; ++k)
    mats[k] = check_index(to_integer(L, 2 + k, k == 0 ? "set_interaction: material_a" : "set_interaction: material_b"),
                          n, "set_interaction: material");
  const std::string ctx = cat("set_interaction '", s.materials()[mats[0]].name, "' and '", s.materials()[mats[1]].name, "'");
  check_table(L, 4, ctx);
  check_keys(L, 4, {"law", "params"}, ctx);
  const std::string law = string_field_or(L, 4, "law", "", ctx);
  if (law.empty()) input_error(ctx, ": missing field 'law'");
  s.set_interaction(mats[0], mats[1], law, law_params_field(L, 4, ctx));
  return 0;
}

// --- particles ---

template <int D>
int add_particles(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "add_particles";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"positions", "radii", "material"}, ctx);
  const int mat = static_cast<int>(number_field(L, 2, "material", ctx));
  const std::vector<double> radii = with_field(L, 2, "radii", [&](int t) { return to_numbers(L, t, ctx + ": radii"); });
  const std::vector<VecD<D>> pos = with_field(L, 2, "positions", [&](int t) {
    check_table(L, t, ctx + ": positions");
    const size_t n = lua_rawlen(L, t);
    if (n != radii.size()) input_error(ctx, ": ", n, " positions but ", radii.size(), " radii");
    std::vector<VecD<D>> out(n);
    for (size_t k = 0; k < n; ++k)
      out[k] = with_index(L, t, k + 1, [&](int v) { return to_vec<D>(L, v, cat(ctx, ": positions[", k + 1, "]")); });
    return out;
  });
  return push_added(L, s, pos, radii, mat);
}

// sim:read_particles(file, material): a particle file (engine/io/particle_file.hpp).
template <int D>
int read_particles(lua_State* L, Simulation<D>& s) {
  const std::string path = checked_read_path(context(L), to_string(L, 2, "read_particles: file"), "sim:read_particles");
  const int mat = static_cast<int>(to_integer(L, 3, "read_particles: material"));
  const ParticleRows<D> rows = read_particle_file<D>(path);
  return push_added(L, s, rows.x, rows.r, mat);
}

// The field 'radius' of generate's options: {min =, max = [, mean =, sd =, dist =]}.
RadiusDistribution radius_field(lua_State* L, int idx, const std::string& ctx) {
  return with_field(L, idx, "radius", [&](int rt) {
    if (!lua_istable(L, rt)) input_error(ctx, ": field 'radius' expected a table {min=, max=[, mean=, sd=]}");
    RadiusDistribution dist;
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
    return dist;
  });
}

// Random radii and non-overlapping random positions in a box (or a cylinder in 3D).
template <int D>
int generate(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "generate";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"n", "radius", "box", "shape", "seed", "material", "attempts"}, ctx);
  const int n = static_cast<int>(number_field(L, 2, "n", ctx));
  const int mat = static_cast<int>(number_field(L, 2, "material", ctx));
  const uint64_t seed = static_cast<uint64_t>(number_field_or(L, 2, "seed", 1, ctx));
  const int attempts = static_cast<int>(number_field_or(L, 2, "attempts", 2000, ctx));
  const std::string shape = string_field_or(L, 2, "shape", "box", ctx);
  const RadiusDistribution dist = radius_field(L, 2, ctx);
  const Box<D> box = box_field<D>(L, 2, ctx);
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
  return push_added(L, s, pos, radii, mat);
}

// sim:set_density_factors(f): every particle's density becomes f × its
// material's; f a number (all particles) or a list of one number per particle.
template <int D>
int set_density_factors(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "set_density_factors";
  const int n = s.particles().size();
  std::vector<double> f;
  if (lua_type(L, 2) == LUA_TNUMBER) {
    f.assign(n, to_finite(L, 2, ctx + ": factor"));
  } else {
    f = to_numbers(L, 2, ctx + ": factors");
    if (static_cast<int>(f.size()) != n)
      input_error(ctx, ": ", f.size(), " factors for ", n, " particles (expected a number or one factor per particle)");
  }
  for (int i = 0; i < n; ++i) s.set_density_factor(i, f[i]);
  return 0;
}

// sim:control_volume_solid_fractions{shell =, samples =, box = {lo =, hi =}
// [, round = {center = {x, y}, radius =}]}: the solid fraction of every
// particle's control volume (engine/sim/control_volume.hpp), cut by the box
// (and the disc or cylinder `round`). samples: 32 (2D), 20 (3D) unless given,
// within 0.1 % (2D) and 0.3 % (3D) of the closed form on a regular lattice.
template <int D>
int control_volume_solid_fractions(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "control_volume_solid_fractions";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"shell", "samples", "box", "round"}, ctx);
  const double shell = number_field(L, 2, "shell", ctx);
  const double samples = number_field_or(L, 2, "samples", D == 2 ? 32 : 20, ctx);
  if (samples != std::floor(samples)) input_error(ctx, ": samples = ", samples, ", expected a whole number");
  const Box<D> box = box_field<D>(L, 2, ctx);
  SpecimenOutline<D> outline{box.lo, box.hi};
  if (has_field(L, 2, "round")) {
    with_field(L, 2, "round", [&](int t) {
      check_table(L, t, ctx + ": round");
      check_keys(L, t, {"center", "radius"}, ctx + ".round");
      const Eigen::Vector2d c = vec_field<2>(L, t, "center", ctx + ".round");
      outline.round = true, outline.cx = c.x(), outline.cy = c.y();
      outline.radius = number_field(L, t, "radius", ctx + ".round");
      return 0;
    });
  }
  push_numbers(L, demlab::control_volume_solid_fractions(s.particles(), shell, outline, static_cast<int>(samples)));
  return 1;
}

template <int D>
int particle(lua_State* L, Simulation<D>& s) {
  const auto& p = s.particles();
  const int i = check_index(to_integer(L, 2, "particle: index"), p.size(), "particle");
  TableWriter(L, 8)
      .vec("x", p.x[i])
      .vec("v", p.v[i])
      .number("r", p.r[i])
      .number("m", p.m[i])
      .integer("material", p.material[i])
      .integer("group", p.group[i])
      .boolean("fixed", p.is_fixed(i))
      .integer("id", p.id[i]);
  return 1;
}

// sim:select{box = {lo = {...}, hi = {...}}} or sim:select(function(x, r, i) return ... end)
template <int D>
int select(lua_State* L, Simulation<D>& s) {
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
  const Box<D> box = box_field<D>(L, 2, ctx);
  std::vector<int> out;
  for (int i = 0; i < p.size(); ++i)
    if ((p.x[i].array() >= box.lo.array()).all() && (p.x[i].array() <= box.hi.array()).all()) out.push_back(i);
  push_integers(L, out);
  return 1;
}

template <int D>
int bounds(lua_State* L, Simulation<D>& s) {
  std::vector<int> ids;
  if (!lua_isnoneornil(L, 2)) ids = members(L, 2, s, "bounds: particles");
  if (s.particles().size() == 0 || (!lua_isnoneornil(L, 2) && ids.empty())) input_error("bounds: no particles");
  VecD<D> lo, hi;
  demlab::bounds(s, ids, lo, hi);
  push_vec(L, lo);
  push_vec(L, hi);
  return 2;
}

// --- walls and clamped groups ---

template <int D>
int add_wall(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "add_wall";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"point", "normal", "velocity", "name", "friction"}, ctx);
  const VecD<D> point = vec_field<D>(L, 2, "point", ctx);
  const VecD<D> normal = vec_field<D>(L, 2, "normal", ctx);
  const VecD<D> vel = vec_field_or<D>(L, 2, "velocity", VecD<D>::Zero(), ctx);
  const std::string name = string_field_or(L, 2, "name", "", ctx);
  const double friction = number_field_or(L, 2, "friction", -1.0, ctx);
  const int w = s.add_wall(point, normal, vel, name);
  s.set_wall_friction(w, friction);
  lua_pushinteger(L, w);
  return 1;
}

template <int D>
int wall(lua_State* L, Simulation<D>& s) {
  const int w = check_index(to_integer(L, 2, "wall: index"), static_cast<int>(s.walls().size()), "wall");
  const PlaneWall<D>& wall = s.walls()[w];
  TableWriter(L, 10)
      .vec("point", wall.point)
      .vec("normal", wall.normal)
      .vec("velocity", wall.velocity)
      .vec("force", wall.force)
      .number("work", wall.work)
      .number("friction", wall.friction)
      .number("held_load", wall.held_load)
      .text("name", wall.name)
      .integer("contacts", wall_contact_count(s, w))
      .number("contact_speed", wall_contact_speed(s, w));
  return 1;
}

// Axes as letters ("y", "xz"; 2D: x, y; 3D: x, y, z) -> bit c for axis c.
template <int D>
unsigned axes_mask(const std::string& letters, const std::string& ctx) {
  const std::string known = D == 2 ? "xy" : "xyz";
  unsigned mask = 0;
  for (char c : letters) {
    const size_t k = known.find(c);
    if (k == std::string::npos || (mask & (1u << k)))
      input_error(ctx, ": axes '", letters, "', expected distinct letters of '", known, "'");
    mask |= 1u << k;
  }
  if (mask == 0) input_error(ctx, ": axes '', expected at least one of '", known, "'");
  return mask;
}

template <int D>
std::string axes_letters(unsigned mask) {
  std::string out;
  for (int c = 0; c < D; ++c)
    if (mask & (1u << c)) out += "xyz"[c];
  return out;
}

// sim:add_group(name, particles [, velocity [, imposed]]): imposed, the axes
// whose velocity the group imposes ("y": a sliding clamp along y); default
// every axis, a rigid clamp.
template <int D>
int add_group(lua_State* L, Simulation<D>& s) {
  const std::string name = to_string(L, 2, "add_group: name");
  const VecD<D> v = lua_isnoneornil(L, 4) ? VecD<D>::Zero() : to_vec<D>(L, 4, "add_group: velocity");
  const unsigned imposed = lua_isnoneornil(L, 5) ? ClampGroup<D>::kAllAxes
                                                 : axes_mask<D>(to_string(L, 5, "add_group: imposed"),
                                                                "add_group '" + name + "': imposed");
  const std::vector<int> ids = members(L, 3, s, "add_group: particles");
  if (ids.empty()) input_error("add_group '", name, "': no particles selected");
  lua_pushinteger(L, s.add_group(name, ids, v, imposed));
  return 1;
}

template <int D>
int group(lua_State* L, Simulation<D>& s) {
  const int g = check_index(to_integer(L, 2, "group: index"), static_cast<int>(s.groups().size()), "group");
  const ClampGroup<D>& grp = s.groups()[g];
  TableWriter t(L, 7);
  t.text("name", grp.name)
      .vec("force", grp.force)
      .vec("velocity", grp.velocity)
      .integer("count", static_cast<int64_t>(grp.members.size()))
      .text("imposed", axes_letters<D>(grp.imposed))
      .vec("centroid", demlab::mean_position(s, grp.members));
  push_integers(L, grp.members);
  t.set("members");
  return 1;
}

// sim:set_applied_forces(particles, forces): forces[k] on particles[k],
// held every step until set again; empty tables remove them.
template <int D>
int set_applied_forces(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "set_applied_forces";
  check_table(L, 3, ctx + ": forces");
  const size_t n = lua_rawlen(L, 3);
  std::vector<VecD<D>> forces(n);
  for (size_t k = 0; k < n; ++k)
    forces[k] = with_index(L, 3, k + 1, [&](int v) { return to_vec<D>(L, v, cat(ctx, ": forces[", k + 1, "]")); });
  check_table(L, 2, ctx + ": particles");
  const std::vector<int> ids = members(L, 2, s, ctx + ": particles");
  s.set_applied_forces(ids, forces);
  return 0;
}

// --- global settings ---

template <int D>
int set_damping(lua_State* L, Simulation<D>& s) {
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
int step(lua_State* L, Simulation<D>& s) {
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
int run_until(lua_State* L, Simulation<D>& s) {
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

// --- measurements ---

template <int D>
int stats(lua_State* L, Simulation<D>& s) {
  const StepStats& st = s.stats();
  TableWriter(L, 9)  // the counts as numbers too
      .number("contacts", static_cast<double>(st.contacts))
      .number("wall_contacts", static_cast<double>(st.wall_contacts))
      .number("bonds_intact", static_cast<double>(st.bonds_intact))
      .number("broken_tension", static_cast<double>(st.broken_tension))
      .number("broken_shear", static_cast<double>(st.broken_shear))
      .number("mean_contact_force", st.mean_contact_force)
      .number("unbalanced_ratio", st.unbalanced_ratio)
      .number("rebuilds", static_cast<double>(st.rebuilds))
      .number("ke_ratio", ke_ratio(s));
  return 1;
}

template <int D>
int energy(lua_State* L, Simulation<D>& s) {
  const Energy& e = s.energy();
  TableWriter(L, 17)
      .number("kinetic", e.kinetic())
      .number("kinetic_translation", e.kinetic_translation)
      .number("kinetic_rotation", e.kinetic_rotation)
      .number("elastic", e.elastic)
      .number("dissipated", e.dissipated())
      .number("external", e.external_work())
      .number("damping_global", e.damping_global)
      .number("damping_contact", e.damping_contact)
      .number("friction", e.friction)
      .number("bond_breakage", e.bond_breakage)
      .number("wall_work", e.wall_work)
      .number("clamp_work", e.clamp_work)
      .number("gravity_work", e.gravity_work)
      .number("applied_work", e.applied_work)
      .number("balance", e.balance());
  return 1;
}

template <int D>
int coordination(lua_State* L, Simulation<D>& s) {
  const Coordination c = demlab::coordination(s);
  TableWriter(L, 4)
      .number("mean", c.mean)
      .number("mechanical", c.mechanical)
      .integer("rattlers", c.rattlers)
      .integer("contacts", c.contacts);
  return 1;
}

template <int D>
int max_overlap(lua_State* L, Simulation<D>& s) {
  const Overlap o = demlab::max_overlap(s);
  TableWriter(L, 4).number("depth", o.depth).number("ratio", o.ratio).integer("i", o.i).integer("j", o.j);
  return 1;
}

// sim:pair_gaps{bonded_only = false, max_gap = math.huge} -> {n =, i = {}, j = {}, gap = {}, sum_r = {}, bonded = {}}
template <int D>
int pair_gaps(lua_State* L, Simulation<D>& s) {
  bool bonded_only = false;
  double max_gap = INFINITY;
  if (!lua_isnoneornil(L, 2)) {
    check_table(L, 2, "pair_gaps");
    check_keys(L, 2, {"bonded_only", "max_gap"}, "pair_gaps");
    bonded_only = bool_field_or(L, 2, "bonded_only", false, "pair_gaps");
    if (has_field(L, 2, "max_gap")) max_gap = number_field(L, 2, "max_gap", "pair_gaps");
  }
  const std::vector<PairGap> g = demlab::pair_gaps(s, bonded_only, max_gap);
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

// sim:snapshot() appends the particles and the bonds broken so far to the run
// record; returns how many snapshots it holds (--vtk writes them all when the
// protocol ends, so a snapshot dropped again never reaches the folder).
template <int D>
int snapshot(lua_State* L, Simulation<D>& s) {
  const auto& p = s.particles();
  Snapshot snap = make_snapshot(p, static_cast<long>(s.steps()), s.time());
  snap.fields["group"].assign(p.group.begin(), p.group.end());
  // Intact bonds per particle: where the cracks are.
  auto& bonds = snap.fields["bonds"];
  bonds.assign(p.size(), 0.0);
  for (const PairGap& g : demlab::pair_gaps(s, true, INFINITY)) {
    bonds[g.i] += 1.0;
    bonds[g.j] += 1.0;
  }
  if (s.thermal()) add_thermal_fields(snap, *s.thermal());  // temperature, wear, tool (§3.8)
  add_broken_bonds(snap, p, s.broken_bonds());
  RunContext& rc = context(L);
  rc.record.snapshots.push_back(std::move(snap));
  lua_pushinteger(L, static_cast<lua_Integer>(rc.record.snapshots.size()));
  return 1;
}

// sim:drop_snapshot(k) removes the record's snapshot k (1-based, as counted
// by sim:snapshot's return value) again: a protocol that keeps the specimen at
// its peak so far, or thins its snapshots to fit a test of unknown length.
// A method of the simulation, not of demlab, so that the checkpoint journal
// replays it with sim:snapshot. Returns how many snapshots remain.
template <int D>
int drop_snapshot(lua_State* L, Simulation<D>&) {
  const lua_Integer k = luaL_checkinteger(L, 2);
  auto& snaps = context(L).record.snapshots;
  if (k < 1 || k > static_cast<lua_Integer>(snaps.size()))
    input_error("drop_snapshot: index ", k, " out of range: the record holds ", snaps.size(), " snapshot(s)");
  snaps.erase(snaps.begin() + (k - 1));
  lua_pushinteger(L, static_cast<lua_Integer>(snaps.size()));
  return 1;
}

int gc(lua_State* L) {
  auto* h = static_cast<SimHandle*>(luaL_checkudata(L, 1, kSimulationType));
  RunContext& rc = context(L);
  if (h->serial >= 0 && h->serial < static_cast<int>(rc.sims.size())) rc.sims[h->serial] = nullptr;
  h->~SimHandle();
  return 0;
}

int tostring(lua_State* L) {
  SimHandle& h = check_simulation(L, 1);
  const int n = h.dim == 2 ? h.s2->particles().size() : h.s3->particles().size();
  lua_pushfstring(L, "demlab.Simulation(%dD, %d particles)", h.dim, n);
  return 1;
}

using namespace arg;

// Every method of "demlab.Simulation" but heat and wear (lua/bind_thermal.cpp).
// A body that is one engine call is written in its row; a method is one row.
const SimMethod kMethods[] = {
    // materials
    method<add_material<2>, add_material<3>>("add_material"),
    accessor<Text>("material_index", {"name"},
                   [](auto& s, const std::string& name) {
                     const int k = s.material_index(name);
                     return k < 0 ? std::nullopt : std::optional<int>(k);
                   }),
    method<set_interaction<2>, set_interaction<3>>("set_interaction"),
    accessor<Particles, Int>("set_particle_material", {"particles", "material"},
                             [](auto& s, const std::vector<int>& ids, int mat) {
                               for (int i : ids) s.set_particle_material(i, mat);
                             }),
    // particles
    accessor<Vec, Finite, Int>("add_particle", {"position", "radius", "material"},
                               [](auto& s, const auto& x, double r, int mat) { return s.add_particle(x, r, mat); }),
    method<add_particles<2>, add_particles<3>>("add_particles"),
    method<read_particles<2>, read_particles<3>>("read_particles"),
    method<generate<2>, generate<3>>("generate"),
    accessor("count", {}, [](auto& s) { return s.particles().size(); }),
    method<particle<2>, particle<3>>("particle"),
    accessor<Particles, Vec>("set_velocity", {"particles", "velocity"},
                             [](auto& s, const std::vector<int>& ids, const auto& v) {
                               for (int i : ids) s.particles().v[i] = v;
                             }),
    method<select<2>, select<3>>("select"),
    method<bounds<2>, bounds<3>>("bounds"),
    accessor<Particles>("mean_position", {"particles"},
                        [](auto& s, const std::vector<int>& ids) {
                          if (ids.empty()) input_error("mean_position: no particles");
                          return demlab::mean_position(s, ids);
                        }),
    accessor("positions", {}, [](auto& s) -> const auto& { return s.particles().x; }),
    accessor("radii", {}, [](auto& s) -> const auto& { return s.particles().r; }),
    // the masses as the next step uses them (materials and density factors applied)
    accessor("masses", {}, [](auto& s) -> const auto& {
      s.time_step();
      return s.particles().m;
    }),
    method<set_density_factors<2>, set_density_factors<3>>("set_density_factors"),
    method<control_volume_solid_fractions<2>, control_volume_solid_fractions<3>>("control_volume_solid_fractions"),
    // walls and clamped groups
    method<add_wall<2>, add_wall<3>>("add_wall"),
    method<wall<2>, wall<3>>("wall"),
    accessor("wall_count", {}, [](auto& s) { return s.walls().size(); }),
    accessor<Wall>("wall_force", {"index"}, [](auto& s, int w) { return s.walls()[w].force; }),
    accessor<Int, Vec>("set_wall_velocity", {"wall", "velocity"},
                       [](auto& s, int w, const auto& v) { s.set_wall_velocity(w, v); }),
    accessor<Int, Finite>("set_wall_friction", {"wall", "mu"},
                          [](auto& s, int w, double mu) { s.set_wall_friction(w, mu); }),
    accessor<Int, Finite>("set_wall_load", {"wall", "load"},
                          [](auto& s, int w, double load) { s.set_wall_load(w, load); }),
    accessor<Wall, Vec>("set_wall_position", {"wall", "point"},
                        [](auto& s, int w, const auto& x) { s.walls()[w].point = x; }),
    accessor<Int, Bool>("set_wall_active", {"wall", "active"},
                        [](auto& s, int w, bool on) { s.set_wall_active(w, on); }),
    method<add_group<2>, add_group<3>>("add_group"),
    method<set_applied_forces<2>, set_applied_forces<3>>("set_applied_forces"),
    method<group<2>, group<3>>("group"),
    accessor<Group>("group_force", {"index"}, [](auto& s, int g) { return s.groups()[g].force; }),
    accessor<Int, Vec>("set_group_velocity", {"group", "velocity"},
                       [](auto& s, int g, const auto& v) { s.set_group_velocity(g, v); }),
    // global settings
    accessor<Vec>("set_gravity", {"g"}, [](auto& s, const auto& g) { s.set_gravity(g); }),
    method<set_damping<2>, set_damping<3>>("set_damping"),
    accessor<Finite, Opt<Bool>>("set_time_step", {"dt", "force"},
                                [](auto& s, double dt, std::optional<bool> force) {
                                  s.set_time_step(dt, force.value_or(false));
                                }),
    accessor<Finite>("set_time_step_fraction", {"fraction"},
                     [](auto& s, double f) { s.set_time_step_fraction(f); }),
    accessor("time_step", {}, [](auto& s) { return s.time_step(); }),
    accessor("critical_time_step", {}, [](auto& s) { return s.critical_time_step(); }),
    accessor<Finite>("set_skin", {"c_tol"}, [](auto& s, double c) { s.set_skin(c); }),
    accessor<Finite>("set_inertia_scale", {"scale"}, [](auto& s, double k) { s.set_inertia_scale(k); }),
    accessor("time", {}, [](auto& s) { return s.time(); }),
    accessor("steps", {}, [](auto& s) { return s.steps(); }),
    accessor("dim", {}, [](auto& s) { return dim_of(s); }),
    accessor("thickness", {}, [](auto& s) { return s.thickness(); }),
    // stepping
    method<step<2>, step<3>>("step"),
    method<run_until<2>, run_until<3>>("run_until"),
    accessor<Opt<Finite>, Opt<Finite>, Opt<Int>>(
        "create_bonds", {"gap tolerance", "fraction", "seed"},
        [](auto& s, std::optional<double> tol, std::optional<double> fraction, std::optional<int> seed) {
          return s.create_bonds(tol.value_or(-1.0), fraction.value_or(1.0), static_cast<uint64_t>(seed.value_or(0)));
        }),
    accessor("rebuild_contacts", {}, [](auto& s) { s.rebuild_contacts(); }),
    // measurements
    method<stats<2>, stats<3>>("stats"),
    method<energy<2>, energy<3>>("energy"),
    accessor<Vec, Vec>("porosity", {"lo", "hi"},
                       [](auto& s, const auto& lo, const auto& hi) { return demlab::porosity(s, lo, hi); }),
    method<coordination<2>, coordination<3>>("coordination"),
    method<max_overlap<2>, max_overlap<3>>("max_overlap"),
    method<pair_gaps<2>, pair_gaps<3>>("pair_gaps"),
    method<snapshot<2>, snapshot<3>>("snapshot"),
    method<drop_snapshot<2>, drop_snapshot<3>>("drop_snapshot"),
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

void add_methods(lua_State* L, std::span<const SimMethod> methods) {
  for (const SimMethod& m : methods) {
    lua_pushcfunction(L, m.call);
    lua_setfield(L, -2, m.name);
  }
}

void register_simulation(lua_State* L) {
  luaL_newmetatable(L, kSimulationType);
  lua_newtable(L);
  // Each family of methods is one table; a new family is one more line here.
  add_methods(L, kMethods);
  add_methods(L, thermal_methods());
  add_methods(L, probe_methods());
  add_methods(L, packing_methods());
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, gc);
  lua_setfield(L, -2, "__gc");
  lua_pushcfunction(L, guarded<tostring>);
  lua_setfield(L, -2, "__tostring");
  lua_pop(L, 1);
}

}  // namespace demlab::lua
