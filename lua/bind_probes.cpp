// Probes (engine/probes/probe_set.hpp) on "demlab.Simulation": what a
// protocol reads every record row, declared once and read in one call.
//   sim:add_probe{kind = "force", wall = w | group = g, axis = a}       -> id
//   sim:add_probe{kind = "position", wall = w | particles = {...}, axis = a}
//   sim:add_probe{kind = "radial", particles = {...}, axis = a}
//       mean distance of the particles from the line along axis a through their centroid
//   sim:add_probe{kind = "stat", name = "bonds_intact"}    (a sim:stats() field, "time" or "steps")
//   sim:add_probe{kind = "energy", name = "kinetic"}       (a sim:energy() field)
//   sim:add_probe{kind = "max_overlap"}                    (sim:max_overlap().depth)
//   sim:read_probes{name = id, ...} -> {name = value, ...};  sim:read_probes() -> {[id] = value} of all
//   sim:remove_probe(id)
// Walls, groups and particles are 0-based indices as everywhere in the
// engine's Lua face; axis is 1-based, as a vector's component. An id is an
// integer; a removed probe's id or another simulation's is refused with a
// message saying which.
#include <cstdint>
#include <string>

#include "lua/bind_common.hpp"
#include "lua/guarded.hpp"
#include "lua/lua_util.hpp"
#include "lua/sim_handle.hpp"

namespace demlab::lua {
namespace {

ProbeKind kind_of(const std::string& k, const std::string& ctx) {
  if (k == "force") return ProbeKind::kForce;
  if (k == "position") return ProbeKind::kPosition;
  if (k == "radial") return ProbeKind::kRadial;
  if (k == "stat") return ProbeKind::kStat;
  if (k == "energy") return ProbeKind::kEnergy;
  if (k == "max_overlap") return ProbeKind::kOverlap;
  input_error(ctx, ": kind = '", k, "', expected 'force', 'position', 'radial', 'stat', 'energy' or 'max_overlap'");
}

ProbeId probe_id(lua_State* L, int idx, const std::string& what) {
  int ok = 0;
  const lua_Integer k = lua_tointegerx(L, idx, &ok);
  if (!ok) input_error(what, "expected a probe id (from sim:add_probe), got ", type_of(L, idx));
  return ProbeId::from_key(k);
}

template <int D>
int add_probe_(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "add_probe";
  check_table(L, 2, ctx);
  check_keys(L, 2, {"kind", "wall", "group", "particles", "axis", "name"}, ctx);
  ProbeSpec spec;
  spec.kind = kind_of(string_field_or(L, 2, "kind", "", ctx), ctx);
  const bool wall = has_field(L, 2, "wall"), group = has_field(L, 2, "group"), parts = has_field(L, 2, "particles");
  if (wall + group + parts > 1) input_error(ctx, ": give one of wall, group and particles");
  if (wall || group) {
    lua_getfield(L, 2, wall ? "wall" : "group");
    const int64_t i = to_integer(L, -1, ctx + (wall ? ": wall" : ": group"));
    lua_pop(L, 1);
    spec.index = i < 0 || i > INT32_MAX ? -1 : static_cast<int>(i);  // out of range: refused by the engine
    spec.source = wall ? ProbeSource::kWall : ProbeSource::kGroup;
  }
  if (parts) {
    lua_getfield(L, 2, "particles");
    if (!lua_istable(L, -1)) {
      lua_pop(L, 1);
      input_error(ctx, ": particles expected a table of particle indices");
    }
    try {
      spec.particles = members(L, lua_gettop(L), s, ctx + ": particles");
    } catch (...) {
      lua_pop(L, 1);
      throw;
    }
    lua_pop(L, 1);
    spec.source = ProbeSource::kParticles;
  }
  const bool needs_axis = spec.kind == ProbeKind::kForce || spec.kind == ProbeKind::kPosition || spec.kind == ProbeKind::kRadial;
  if (needs_axis) {
    const double a = number_field(L, 2, "axis", ctx);
    if (a != static_cast<int>(a) || a < 1 || a > D) input_error(ctx, ": axis = ", a, ", expected 1 to ", D);
    spec.axis = static_cast<int>(a) - 1;
  } else if (has_field(L, 2, "axis")) {
    input_error(ctx, ": a '", string_field_or(L, 2, "kind", "", ctx), "' probe takes no axis");
  }
  if (spec.kind == ProbeKind::kStat || spec.kind == ProbeKind::kEnergy) {
    spec.quantity = string_field_or(L, 2, "name", "", ctx);
  } else if (has_field(L, 2, "name")) {
    input_error(ctx, ": only 'stat' and 'energy' probes take a name");
  }
  lua_pushinteger(L, s.add_probe(spec).key());
  return 1;
}

template <int D>
int remove_probe_(lua_State* L, Simulation<D>& s) {
  s.remove_probe(probe_id(L, 2, "remove_probe: "));
  return 0;
}

template <int D>
int read_probes_(lua_State* L, Simulation<D>& s) {
  if (lua_isnoneornil(L, 2)) {
    const std::vector<ProbeId> ids = s.probes().ids();
    lua_createtable(L, 0, static_cast<int>(ids.size()));
    for (const ProbeId& id : ids) {
      lua_pushnumber(L, s.read_probe(id));
      lua_rawseti(L, -2, id.key());
    }
    return 1;
  }
  check_table(L, 2, "read_probes");
  lua_settop(L, 2);
  lua_newtable(L);  // 3: the row
  lua_pushnil(L);
  while (lua_next(L, 2) != 0) {  // key at 4, id at 5
    double v;
    try {
      v = s.read_probe(probe_id(L, 5, ""));
    } catch (const InputError& e) {
      input_error("read_probes: ", lua_type(L, 4) == LUA_TSTRING ? lua_tostring(L, 4) : "entry", ": ", e.what());
    }
    lua_pop(L, 1);
    lua_pushvalue(L, 4);
    lua_pushnumber(L, v);
    lua_rawset(L, 3);
  }
  return 1;
}

const SimMethod kProbeMethods[] = {
    method<add_probe_<2>, add_probe_<3>>("add_probe"),
    method<remove_probe_<2>, remove_probe_<3>>("remove_probe"),
    method<read_probes_<2>, read_probes_<3>>("read_probes"),
};

}  // namespace

std::span<const SimMethod> probe_methods() { return kProbeMethods; }

}  // namespace demlab::lua
