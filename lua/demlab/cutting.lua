-- demlab.cutting: a tool drags across a bonded rock specimen at a set speed
-- and depth of cut, heating by friction and wearing by Archard's law
-- (monograph §3.8). 2D.
--
-- The rock is the usual specimen (specimen → compaction → dissipation →
-- bonding, demlab.lab.prepare), a slab (aspect H/W 0.5 by default) held by a
-- clamped base layer and the wall on its far side (x+); the walls on the
-- near side (x−) and on top (y+) are switched off. The tool is a block of
-- tool_columns × rows discs on a square lattice, one clamped group moving
-- along +x at `velocity`, its lowest discs `depth` below the rock surface
-- (the highest particle top minus one mean radius). Every tool disc is
-- flagged as tool, so a disc whose Archard wear reaches its diameter leaves
-- the tool (the engine removes it and records the event).
--
-- Heat: friction heat χ|F_T·v_rT| at every sliding contact, shared equally;
-- conduction through the contacts; the bottom wall held at wall_temperature
-- (isothermal; <= 0: adiabatic); the tool loses heat by convection h = tool_h
-- (e.g. a water jet) to the ambient. Wear: w' = k p_n v_t / H(T) with
-- k = wear_k × wear_acceleration and H(T) the `hardness` table.
-- wear_acceleration scales the wear, as DEM wear studies do, so that a cut
-- of a few centimetres shows discs wearing through (the default 1e6 makes
-- the 35 mm of the CI run wear like 35 km); 1 is the physical rate.
--
-- Recorded per row, against the tool travel `distance` [m] (the tool's front
-- reaches the rock face at meta.engage_distance):
--   force_x, force_y        force the rock exerts on the tool [N] (2D: per thickness × thickness);
--                           force_x < 0 resists the motion
--   tool_temperature_mean, tool_temperature_max, rock_temperature_max [K]
--   wear_total              Σ wear of the tool discs, the removed ones included [m]
--   wear_max                largest wear of a disc still on the tool [m]
--   tool_removed, tool_particles
--   heat_generated, heat_to_walls, heat_lost   cumulative [J] (sim:thermal_totals())
--   friction_work, bonds_intact, broken_tension, broken_shear, time
-- The end state also goes to meta.* (heat_*, removed, ...) and every removal to
-- text.wear_removals (one line per event: id step time wear radius temperature),
-- so the heat ledger can be closed from the run file alone.
local util = require "demlab.util"
local lab = require "demlab.lab"
local materials = require "demlab.materials"

local C = {}

function C.parameters(overrides)
  local p = {
    material = "",           -- rock: material name or file; "": --material, else the embedded default
    dim = 2,
    n = 300,                 -- rock particles
    r_mean = 1e-3,           -- mean radius [m]
    r_ratio = 2.0,
    aspect = 0.5,            -- H / W of the rock slab
    gap_t = -1,
    gap_c = -1,
    gap_strict = true,
    base_layers = 2,         -- clamped base of the slab, in mean diameters
    damping = 0.7,           -- local damping while cutting
    dt_fraction = 0.2,       -- Δt / Δt_crit while cutting
    -- tool and cut
    velocity = 2.0,          -- tool speed along +x [m/s]
    depth = 3e-3,            -- depth of cut below the rock surface [m] (1.5 mean diameters)
    distance = 0,            -- travel past the rock face [m]; 0: 0.6 × the slab width
    tool_columns = 3,        -- tool discs along x
    tool_rows_above = 2,     -- tool rows above the rock surface
    tool_radius = 5e-4,      -- [m]; 0: r_mean
    tool_density = 7800,     -- [kg/m³] (steel)
    mu_tool = 0.4,           -- tool–rock friction coefficient
    -- heat
    chi = 1.0,               -- share of the friction work turned into heat
    ambient = 293.15,        -- initial and ambient temperature [K]
    wall_temperature = 293.15, -- of the bottom wall [K]; <= 0: adiabatic
    rock_c = 790,            -- specific heat of the rock [J/(kg K)] (granite)
    rock_kappa = 2.8,        -- conductivity of the rock [W/(m K)]
    tool_c = 460,            -- [J/(kg K)] (steel)
    tool_kappa = 40,         -- [W/(m K)]
    tool_h = 5000,           -- convection from the tool to the ambient [W/(m² K)]
    thermal_every = 10,      -- one heat update every this many steps
    -- wear
    wear_k = 1e-3,           -- Archard coefficient k [-]
    wear_acceleration = 1e6, -- multiplies k (1: physical); 1e6 makes a 35 mm cut wear like 35 km
    hardness = "293:6e9,573:5e9,873:3e9,1273:1e9",  -- H(T) table "T:H,T:H,..." [K:Pa] (linear between, constant beyond)
    -- output
    rows = 200,
    snapshots = 4,           -- snapshots while cutting (plus one at the start and one at the end)
  }
  for k, v in pairs(overrides or {}) do p[k] = v end
  return p
end

-- "293:6e9,573:5e9" -> {{293, 6e9}, {573, 5e9}}
function C.parse_table(text, what)
  local rows = {}
  for item in string.gmatch(text, "[^,]+") do
    local t, v = string.match(item, "^%s*([^:%s]+)%s*:%s*([^:%s]+)%s*$")
    t, v = tonumber(t), tonumber(v)
    if not (t and v) then
      error(string.format("%s = '%s': expected rows T:value separated by commas, e.g. 293:6e9,873:3e9 (bad row '%s')",
        what, text, item), 0)
    end
    rows[#rows + 1] = {t, v}
  end
  if #rows == 0 then error(string.format("%s = '%s': expected at least one row T:value", what, text), 0) end
  return rows
end

local function check(P)
  local function positive(k) if not (P[k] > 0) then error(string.format("cutting: %s = %s, expected > 0", k, P[k]), 0) end end
  for _, k in ipairs{"velocity", "depth", "tool_columns", "tool_density", "rock_c", "tool_c", "thermal_every", "rows"} do
    positive(k)
  end
  if P.dim ~= 2 then error("cutting: dim = " .. P.dim .. ", the cutting protocol is 2D", 0) end
  if P.tool_rows_above < 0 then error("cutting: tool_rows_above = " .. P.tool_rows_above .. ", expected >= 0", 0) end
  if P.wear_acceleration < 0 then error("cutting: wear_acceleration = " .. P.wear_acceleration .. ", expected >= 0", 0) end
end

function C.run(P)
  check(P)
  local hardness = C.parse_table(P.hardness, "hardness")
  local mat = demlab.material(P.material ~= "" and P.material or nil)
  demlab.set_attr("test", "cutting")
  demlab.set_attr("dim", 2)
  util.say("cutting", "2D tool cutting, material %s (%s)", mat.name, mat.file)
  local spec, prep = lab.prepare(P, mat)
  materials.record(mat, spec.micro)
  local sim = spec.sim
  local n_rock = sim:count()
  local lo, hi = sim:bounds()
  local width = hi[1] - lo[1]
  local surface = hi[2] - spec.r_mean

  -- hold the slab: clamped base, the far wall; near and top walls off
  local base = sim:select(function(x, r) return x[2] - r < lo[2] + P.base_layers * 2 * spec.r_mean end)
  sim:add_group("base", base)
  sim:set_wall_active(spec.walls.lo[1], false)
  sim:set_wall_active(spec.walls.hi[2], false)

  -- the tool: its own material, rock micro parameters with the tool friction
  local tool_micro = util.copy(spec.micro)
  if tool_micro.mu ~= nil then tool_micro.mu = P.mu_tool end
  local tool_mat = sim:add_material{name = "tool", density = P.tool_density, law = mat.law, params = tool_micro}
  sim:set_interaction(spec.mat_test, tool_mat, {law = mat.law, params = tool_micro})
  local rt = P.tool_radius > 0 and P.tool_radius or spec.r_mean
  local pitch = 2 * rt * (1 - 1e-4)  -- neighbours overlap slightly, so that they conduct
  local rows_n = math.max(1, math.ceil(P.depth / (2 * rt) - 1e-9) + P.tool_rows_above)
  local gap0 = spec.r_mean  -- air gap between the tool front and the rock face at the start
  local front0 = lo[1] - gap0
  local positions, radii = {}, {}
  for i = 0, P.tool_columns - 1 do
    for j = 0, rows_n - 1 do
      positions[#positions + 1] = {front0 - rt - (P.tool_columns - 1 - i) * pitch, surface - P.depth + rt + j * pitch}
      radii[#radii + 1] = rt
    end
  end
  local first, n_tool = sim:add_particles{positions = positions, radii = radii, material = tool_mat}
  local members = {}
  for k = 0, n_tool - 1 do members[#members + 1] = first + k end
  local g_tool = sim:add_group("tool", members, {P.velocity, 0})
  local rock = {}
  for i = 0, n_rock - 1 do rock[#rock + 1] = i end

  -- heat and wear
  sim:enable_thermal{chi = P.chi, initial_temperature = P.ambient, ambient_temperature = P.ambient,
    every = P.thermal_every}
  sim:set_thermal_material(spec.mat_test, {c = P.rock_c, kappa = P.rock_kappa})
  local wear_k = P.wear_k * P.wear_acceleration
  sim:set_thermal_material(tool_mat, {c = P.tool_c, kappa = P.tool_kappa, h = P.tool_h, wear_k = wear_k,
    hardness = hardness})
  sim:set_tool(members)
  if P.wall_temperature > 0 then sim:set_wall_temperature(spec.walls.lo[2], P.wall_temperature) end
  sim:set_damping{kind = "local", alpha = P.damping}
  sim:set_time_step_fraction(P.dt_fraction)

  local travel = gap0 + (P.distance > 0 and P.distance or 0.6 * width)
  local dt = sim:time_step()
  local total = math.ceil(travel / (P.velocity * dt))
  local every = math.max(1, math.floor(total / P.rows))
  local snap_every = P.snapshots > 0 and math.max(every, math.floor(total / (P.snapshots + 1))) or 0
  local tool_mass = P.tool_density * math.pi * rt * rt * spec.thickness
  util.say("cutting", "slab %s x %s, %d rock discs (%d clamped), tool %d x %d discs r = %s, depth %s, v = %s m/s",
    util.si(width, "m"), util.si(hi[2] - lo[2], "m"), n_rock, #base, P.tool_columns, rows_n, util.si(rt, "m"),
    util.si(P.depth, "m"), P.velocity)
  util.say("cutting", "travel %s in %d steps of %s; heat update every %d steps (stable limit %s); wear k = %.3g",
    util.si(travel, "m"), total, util.si(dt, "s"), P.thermal_every, util.si(sim:thermal_critical_time_step(), "s"),
    wear_k)
  for k, v in pairs{velocity = P.velocity, depth = P.depth, travel = travel, engage_distance = gap0, width = width,
    surface = surface, tool_radius = rt, tool_density = P.tool_density, tool_mass_per_disc = tool_mass,
    tool_discs = n_tool, tool_c = P.tool_c, rock_c = P.rock_c, initial_temperature = P.ambient,
    wear_k_effective = wear_k, thickness = spec.thickness, mean_radius = spec.r_mean, particles = n_rock,
    dt = dt, rock_density = mat.density} do
    demlab.meta(k, v)
  end

  demlab.units{distance = "m", force_x = "N", force_y = "N", tool_temperature_mean = "K", tool_temperature_max = "K",
    rock_temperature_max = "K", wear_total = "m", wear_max = "m", tool_removed = "1", tool_particles = "1",
    heat_generated = "J", heat_to_walls = "J", heat_lost = "J", friction_work = "J", clamp_work = "J", e_balance = "J"}
  local t_start, e0 = sim:time(), sim:energy()
  local removed_wear, removed_seen, events = 0.0, 0, {}
  -- The tool's boundary force, the clock and the energy and bond tallies as
  -- engine probes, read in one call per row; the heat and wear quantities,
  -- which no probe kind covers, are read as before.
  local probes = {}
  for _, q in ipairs{{"force_x", {kind = "force", group = g_tool, axis = 1}},
                     {"force_y", {kind = "force", group = g_tool, axis = 2}},
                     {"time", {kind = "stat", name = "time"}}, {"bonds_intact", {kind = "stat", name = "bonds_intact"}},
                     {"broken_tension", {kind = "stat", name = "broken_tension"}},
                     {"broken_shear", {kind = "stat", name = "broken_shear"}},
                     {"friction", {kind = "energy", name = "friction"}},
                     {"clamp_work", {kind = "energy", name = "clamp_work"}},
                     {"kinetic", {kind = "energy", name = "kinetic"}}, {"elastic", {kind = "energy", name = "elastic"}},
                     {"balance", {kind = "energy", name = "balance"}}} do
    probes[q[1]] = sim:add_probe(q[2])  -- in this order, so a restart makes the same ids
  end
  local function row()
    local now = sim:group(g_tool).members
    local p = sim:read_probes(probes)
    local tot = sim:thermal_totals()
    local rem = sim:wear_removals()
    for k = removed_seen + 1, #rem do
      local e = rem[k]
      removed_wear = removed_wear + e.wear
      events[#events + 1] = string.format("%d %d %.17g %.17g %.17g %.17g", e.id, e.step, e.time, e.wear, e.radius,
        e.temperature)
    end
    removed_seen = #rem
    local th = #now > 0 and sim:thermal_summary(now) or {mean_temperature = 0 / 0, max_temperature = 0 / 0,
      total_wear = 0, max_wear = 0}
    local rk = sim:thermal_summary(rock)
    local r = {
      distance = P.velocity * p.time - P.velocity * t_start, time = p.time - t_start,
      force_x = p.force_x, force_y = p.force_y,
      tool_temperature_mean = th.mean_temperature, tool_temperature_max = th.max_temperature,
      rock_temperature_max = rk.max_temperature,
      wear_total = th.total_wear + removed_wear, wear_max = th.max_wear,
      tool_removed = tot.removed, tool_particles = #now,
      heat_generated = tot.generated, heat_to_walls = tot.to_walls, heat_lost = tot.lost,
      friction_work = p.friction - e0.friction, clamp_work = p.clamp_work - e0.clamp_work,
      e_kinetic = p.kinetic, e_elastic = p.elastic, e_balance = p.balance,
      bonds_intact = p.bonds_intact, broken_tension = p.broken_tension, broken_shear = p.broken_shear,
    }
    demlab.record(r)
    return r
  end
  local r = row()
  sim:snapshot()
  local taken, next_snap = 0, snap_every
  local f_sum, f_n = 0.0, 0
  while taken < total do
    local n = math.min(every, total - taken)
    sim:step(n)
    taken = taken + n
    r = row()
    if r.distance > gap0 then f_sum, f_n = f_sum + r.force_x, f_n + 1 end
    if snap_every > 0 and taken >= next_snap and taken < total then
      sim:snapshot()
      next_snap = next_snap + snap_every
    end
    demlab.progress(taken / total, string.format("cutting: %s of %s, F_x %s, tool %.1f K (max %.1f K), %d worn off",
      util.si(r.distance, "m"), util.si(travel, "m"), util.si(r.force_x, "N"), r.tool_temperature_mean,
      r.tool_temperature_max, r.tool_removed))
    if r.tool_particles == 0 then
      util.say("cutting", "the whole tool wore off at %s", util.si(r.distance, "m"))
      break
    end
  end
  sim:snapshot()
  for _, name in ipairs{"force_x", "force_y", "time", "bonds_intact", "broken_tension", "broken_shear", "friction",
                        "clamp_work", "kinetic", "elastic", "balance"} do
    sim:remove_probe(probes[name])
  end
  local tot = sim:thermal_totals()
  demlab.meta("heat_generated", tot.generated, "J")
  demlab.meta("heat_to_walls", tot.to_walls, "J")
  demlab.meta("heat_lost", tot.lost, "J")
  demlab.meta("thermal_updates", tot.updates)
  demlab.meta("removed", tot.removed)
  demlab.meta("wear_removals", table.concat(events, "\n"))
  demlab.meta("mean_force_x", f_n > 0 and f_sum / f_n or 0 / 0, "N")
  demlab.meta("steps_cutting", taken)
  util.say("cutting", "done: mean F_x %s while engaged, tool %.2f K mean / %.2f K max, wear %s total, %d discs worn off; " ..
    "heat generated %s (to walls %s, lost %s)", util.si(f_n > 0 and f_sum / f_n or 0 / 0, "N"),
    r.tool_temperature_mean, r.tool_temperature_max, util.si(r.wear_total, "m"), tot.removed,
    util.si(tot.generated, "J"), util.si(tot.to_walls, "J"), util.si(tot.lost, "J"))
  return {spec = spec, prep = prep, last = r, totals = tot}
end

return C
