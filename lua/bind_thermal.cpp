// Heat and wear (engine/thermal, monograph §3.8) on "demlab.Simulation":
//   sim:enable_thermal{chi =, initial_temperature =, ambient_temperature =, area_factor =, every =}
//   sim:set_thermal_material(material, {c =, kappa =, h =, emissivity =, wear_k =, hardness =,
//                                       range = {T0, T1}, points = 101})
//   sim:set_wall_temperature(wall, T)     (nil: adiabatic again)
//   sim:set_tool(particles[, on]), sim:set_temperature(particles, T)
//   sim:temperature(i), sim:wear(i), sim:temperatures(), sim:wears()
//   sim:thermal_summary(particles) -> {n, mean_temperature, max_temperature, total_wear, max_wear}
//   sim:thermal_totals() -> {generated, to_walls, lost, updates, removed}
//   sim:wear_removals() -> {{step, time, id, wear, radius, temperature}, ...}
//   sim:thermal_critical_time_step(), sim:remove_particles(particles)
// A temperature-dependent property (c, kappa, hardness) is a number, a table
// of {T, value} rows, or a Lua function of T; a function is sampled once, at
// `points` temperatures evenly over `range`, into a table, so the thermal
// update never calls back into Lua. Temperatures are in kelvin.
#include <cmath>

#include "lua/bind_common.hpp"

namespace demlab::lua {
namespace {

template <int D>
ThermalModel<D>& model(Simulation<D>& s, const char* what) {
  if (!s.thermal()) input_error(what, ": the thermal module is off; call sim:enable_thermal{...} first");
  return *s.thermal();
}

// A property field of the options table at idx: number, {{T, v}, ...} or function(T).
PropertyTable property_field(lua_State* L, int idx, const char* key, const std::string& ctx, double t0, double t1,
                             int points) {
  const std::string what = ctx + ": " + key;
  lua_getfield(L, idx, key);
  const int top = lua_gettop(L);
  const int t = lua_type(L, top);
  try {
    if (t == LUA_TNIL) {
      lua_pop(L, 1);
      return {};
    }
    if (t == LUA_TNUMBER) {
      const double v = to_finite(L, top, what);
      lua_pop(L, 1);
      return PropertyTable(v);
    }
    std::vector<double> temps, values;
    if (t == LUA_TTABLE) {
      const size_t n = lua_rawlen(L, top);
      for (size_t k = 1; k <= n; ++k) {
        lua_rawgeti(L, top, static_cast<lua_Integer>(k));
        const std::vector<double> row = to_numbers(L, -1, cat(what, "[", k, "]"));
        lua_pop(L, 1);
        if (row.size() != 2) input_error(what, "[", k, "]: expected a row {T, value}, got ", row.size(), " numbers");
        temps.push_back(row[0]);
        values.push_back(row[1]);
      }
    } else if (t == LUA_TFUNCTION) {
      if (!(t1 > t0)) input_error(what, ": a function needs range = {T0, T1} with T1 > T0 (kelvin) to be sampled over");
      if (points < 2) input_error(what, ": points = ", points, ", expected >= 2");
      for (int k = 0; k < points; ++k) {
        const double temp = t0 + (t1 - t0) * k / (points - 1);
        lua_pushvalue(L, top);
        lua_pushnumber(L, temp);
        if (lua_pcall(L, 1, 1, 0) != LUA_OK) {  // pcall: an error in the function cannot jump over this frame
          const std::string msg = lua_tostring(L, -1) ? lua_tostring(L, -1) : "error object is not a string";
          lua_pop(L, 1);
          input_error(what, "(", temp, " K) failed: ", msg);
        }
        const double v = to_finite(L, -1, cat(what, "(", temp, " K)"));
        lua_pop(L, 1);
        temps.push_back(temp);
        values.push_back(v);
      }
    } else {
      input_error(what, ": expected a number, a table of {T, value} rows or a function of T, got ", type_of(L, top));
    }
    lua_settop(L, top - 1);
    return PropertyTable(std::move(temps), std::move(values), what);
  } catch (...) {
    lua_settop(L, top - 1);
    throw;
  }
}

template <int D>
int enable_thermal(lua_State* L, Simulation<D>& s) {
  const std::string ctx = "enable_thermal";
  ThermalSettings set;
  if (!lua_isnoneornil(L, 2)) {
    check_table(L, 2, ctx);
    check_keys(L, 2, {"chi", "initial_temperature", "ambient_temperature", "area_factor", "every"}, ctx);
    set.chi = number_field_or(L, 2, "chi", set.chi, ctx);
    set.initial_temperature = number_field_or(L, 2, "initial_temperature", set.initial_temperature, ctx);
    set.ambient_temperature = number_field_or(L, 2, "ambient_temperature", set.ambient_temperature, ctx);
    set.area_factor = number_field_or(L, 2, "area_factor", set.area_factor, ctx);
    const double every = number_field_or(L, 2, "every", 1, ctx);
    if (every != std::floor(every) || every < 1 || every > 1e9) input_error(ctx, ": every = ", every, ", expected an integer >= 1");
    set.every = static_cast<int>(every);
  }
  s.enable_thermal(set);
  return 0;
}

template <int D>
int set_thermal_material(lua_State* L, Simulation<D>& s) {
  const int k = check_index(to_integer(L, 2, "set_thermal_material: material"), static_cast<int>(s.materials().size()),
                            "set_thermal_material: material");
  const std::string ctx = cat("set_thermal_material '", s.materials()[k].name, "'");
  check_table(L, 3, ctx);
  check_keys(L, 3, {"c", "kappa", "h", "emissivity", "wear_k", "hardness", "range", "points"}, ctx);
  double t0 = 0.0, t1 = 0.0;
  if (has_field(L, 3, "range")) {
    const std::vector<double> range = with_field(L, 3, "range", [&](int t) { return to_numbers(L, t, ctx + ": range"); });
    if (range.size() != 2) input_error(ctx, ": range expected {T0, T1}, got ", range.size(), " numbers");
    t0 = range[0];
    t1 = range[1];
  }
  const double points_given = number_field_or(L, 3, "points", 101, ctx);
  if (points_given != std::floor(points_given) || points_given < 2 || points_given > 1e6)
    input_error(ctx, ": field 'points' = ", points_given, ", expected an integer in [2, 1e6]");
  const int points = static_cast<int>(points_given);
  ThermalMaterial m;
  m.heat_capacity = property_field(L, 3, "c", ctx, t0, t1, points);
  m.conductivity = property_field(L, 3, "kappa", ctx, t0, t1, points);
  m.hardness = property_field(L, 3, "hardness", ctx, t0, t1, points);
  m.convection = number_field_or(L, 3, "h", 0.0, ctx);
  m.emissivity = number_field_or(L, 3, "emissivity", 0.0, ctx);
  m.wear_k = number_field_or(L, 3, "wear_k", 0.0, ctx);
  // Checked here under the Lua field names; the engine checks the same again.
  auto positive = [&](const PropertyTable& t, const char* key, const char* what, bool strict, bool required) {
    if (t.empty()) {
      if (required) input_error(ctx, ": field '", key, "' (", what, ") is required");
      return;
    }
    const double v = t.min_value();
    if (strict ? !(v > 0.0) : !(v >= 0.0))
      input_error(ctx, ": field '", key, "' (", what, ") ", t.constant() ? "= " : "has a smallest value ", v,
                  ", expected ", strict ? "> 0" : ">= 0");
  };
  positive(m.heat_capacity, "c", "specific heat [J/(kg K)]", true, true);
  positive(m.conductivity, "kappa", "conductivity [W/(m K)]", false, true);
  positive(m.hardness, "hardness", "hardness H(T) [Pa]", true, m.wear_k > 0.0);
  if (!(m.convection >= 0.0)) input_error(ctx, ": field 'h' (convection [W/(m² K)]) = ", m.convection, ", expected >= 0");
  if (!(m.emissivity >= 0.0 && m.emissivity <= 1.0))
    input_error(ctx, ": field 'emissivity' = ", m.emissivity, ", expected in [0, 1]");
  if (!(m.wear_k >= 0.0)) input_error(ctx, ": field 'wear_k' (Archard k) = ", m.wear_k, ", expected >= 0");
  try {
    model(s, "set_thermal_material").set_material(k, m);
  } catch (const InputError& e) {
    input_error(ctx, ": ", e.what());
  }
  return 0;
}

template <int D>
int set_wall_temperature(lua_State* L, Simulation<D>& s) {
  const int w = check_index(to_integer(L, 2, "set_wall_temperature: wall"), static_cast<int>(s.walls().size()),
                            "set_wall_temperature: wall");
  ThermalModel<D>& th = model(s, "set_wall_temperature");
  if (lua_isnoneornil(L, 3)) th.set_wall_adiabatic(w);
  else th.set_wall_temperature(w, to_finite(L, 3, "set_wall_temperature: temperature"));
  return 0;
}

template <int D>
int thermal_summary(lua_State* L, Simulation<D>& s) {
  const std::vector<int> ids = members(L, 2, s, "thermal_summary: particles");
  const ThermalModel<D>& th = model(s, "thermal_summary");
  double t_sum = 0.0, t_max = NAN, w_sum = 0.0, w_max = 0.0;
  for (int i : ids) {
    t_sum += th.temperature[i];
    t_max = std::isnan(t_max) ? th.temperature[i] : std::max(t_max, th.temperature[i]);
    w_sum += th.wear[i];
    w_max = std::max(w_max, th.wear[i]);
  }
  TableWriter(L, 5)
      .integer("n", static_cast<int64_t>(ids.size()))
      .number("mean_temperature", ids.empty() ? NAN : t_sum / ids.size())
      .number("max_temperature", t_max)
      .number("total_wear", w_sum)
      .number("max_wear", w_max);
  return 1;
}

template <int D>
int thermal_totals(lua_State* L, Simulation<D>& s) {
  const ThermalModel<D>& th = model(s, "thermal_totals");
  TableWriter(L, 5)
      .number("generated", th.totals().generated)
      .number("to_walls", th.totals().to_walls)
      .number("lost", th.totals().lost)
      .integer("updates", th.updates())
      .integer("removed", static_cast<int64_t>(th.removals().size()));
  return 1;
}

template <int D>
int wear_removals(lua_State* L, Simulation<D>& s) {
  const auto& rem = model(s, "wear_removals").removals();
  lua_createtable(L, static_cast<int>(rem.size()), 0);
  for (size_t k = 0; k < rem.size(); ++k) {
    TableWriter(L, 6)
        .integer("step", rem[k].step)
        .number("time", rem[k].time)
        .integer("id", rem[k].id)
        .number("wear", rem[k].wear)
        .number("radius", rem[k].radius)
        .number("temperature", rem[k].temperature);
    lua_rawseti(L, -2, static_cast<lua_Integer>(k + 1));
  }
  return 1;
}

// The thermal model, its per-particle fields sized to the particles (which
// may have been added after the model was switched on).
template <int D>
ThermalModel<D>& sized_model(Simulation<D>& s, const char* what) {
  ThermalModel<D>& th = model(s, what);
  th.resize(s.particles().size());
  return th;
}

using namespace arg;

const SimMethod kThermalMethods[] = {
    method<enable_thermal<2>, enable_thermal<3>>("enable_thermal"),
    method<set_thermal_material<2>, set_thermal_material<3>>("set_thermal_material"),
    method<set_wall_temperature<2>, set_wall_temperature<3>>("set_wall_temperature"),
    accessor<Particles, Opt<Bool>>("set_tool", {"particles", "on"},
                                   [](auto& s, const std::vector<int>& ids, std::optional<bool> on) {
                                     auto& th = model(s, "set_tool");
                                     for (int i : ids) th.set_tool(i, on.value_or(true));
                                   }),
    accessor<Particles, Finite>("set_temperature", {"particles", "temperature"},
                                [](auto& s, const std::vector<int>& ids, double t) {
                                  auto& th = model(s, "set_temperature");
                                  for (int i : ids) th.set_temperature(i, t);
                                }),
    accessor<Particle>("temperature", {"index"},
                       [](auto& s, int i) { return sized_model(s, "temperature").temperature[i]; }),
    accessor<Particle>("wear", {"index"}, [](auto& s, int i) { return sized_model(s, "wear").wear[i]; }),
    accessor("temperatures", {}, [](auto& s) -> const auto& { return model(s, "temperatures").temperature; }),
    accessor("wears", {}, [](auto& s) -> const auto& { return model(s, "wears").wear; }),
    method<thermal_summary<2>, thermal_summary<3>>("thermal_summary"),
    method<thermal_totals<2>, thermal_totals<3>>("thermal_totals"),
    method<wear_removals<2>, wear_removals<3>>("wear_removals"),
    accessor("thermal_critical_time_step", {}, [](auto& s) { return s.thermal_critical_time_step(); }),
    accessor<Particles>("remove_particles", {"particles"},
                        [](auto& s, const std::vector<int>& ids) { s.remove_particles(ids); }),
};

}  // namespace

std::span<const SimMethod> thermal_methods() { return kThermalMethods; }

}  // namespace demlab::lua
