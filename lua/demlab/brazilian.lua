-- demlab.brazilian: the Brazilian (indirect tension) test. A disc (2D) or a
-- short cylinder (3D, axis z) cut from a compacted, bonded specimen is
-- compressed across a diameter between two flat rigid platens (walls normal
-- to y) moving towards each other at V; the tensile stress across the loaded
-- diameter splits it. The tensile strength follows from the peak platen
-- force: σt,BTS = 2 F_max / (π D t) (ISRM 1978), D the diameter along the
-- loading line, t the thickness (2D: the disc thickness; 3D: the cylinder's
-- length).
--
-- Flat platens, not the curved jaws ISRM suggests: the jaws' arc only spreads
-- the contact over about 10°, and a packing of discs touches a flat platen on
-- a few particles either way (YADE's and PFC's Brazilian examples use flat
-- platens too).
--
-- Measured each record row (compression positive):
--   force            F = (F_hi − F_lo)/2, the mean force the specimen exerts on the two platens [N]
--   displacement     δ, the closing of the platen gap since loading began [m]
--   stress_bts       2 F / (π D t) [Pa]
--   expansion        ΔD_x, the change of the diameter across the loading line: the distance between the
--                    mean x of the particles in a band one diameter wide at each end of the horizontal
--                    diameter [m]; for an elastic disc under two opposite point loads
--                    ΔD_x = F (4 − π + π ν) / (π E t) (plane stress)
--   bonds broken by mode, intact bonds, the unbalanced-force ratio, the energies.
-- Stops when the peak is passed and F fell to stop_fraction F_max, at the
-- strain limit (δ/D), or at max_steps.
local util = require "demlab.util"
local materials = require "demlab.materials"
local density = require "demlab.density"
local snapshots = require "demlab.snapshots"
local quasistatic = require "demlab.quasistatic"

local Bz = {}

Bz.defaults = {
  velocity = 0,           -- speed of each platen [m/s] (demlab.quasistatic.velocity); required
  gauge_layers = 1,       -- width of the expansion gauge bands, in mean diameters
  stop_fraction = 0.5,    -- stop once F < stop_fraction F_max after the peak
  strain_limit = 0,       -- δ/D at which to stop; 0: 60 σt/E of the material targets (σt × strength_scale)
  strength_scale = 1,     -- the specimen's expected strength over the material's target σt (lab.parameters)
  max_steps = 0,          -- 0: 4 × the steps the strain limit needs
  rows = 200,             -- records expected up to the estimated peak (sets the record interval)
  record = true,
  damping = 0.7,          -- local damping coefficient during loading
  snapshots = 0,          -- particle snapshots spread over the test, plus the start and the end;
                          -- 0: the start, the peak and the end; -1: none (demlab.snapshots)
  label = "brazilian",
  ramp = 5,               -- platens accelerate from 0 to V over this many P-wave transits of D
  platen_friction = -1,   -- the Coulomb coefficient of the platens' contacts; < 0: the contact law's μ
}

-- The elastic disc's expansion across the loading line per unit platen force
-- [m/N]: ΔD_x / F = (4 − π + π ν) / (π E t), from integrating the plane-stress
-- strain (σ_xx − ν σ_yy)/E of the point-loaded disc's stress field along the
-- horizontal diameter (Hertz's solution of the disc, as in Timoshenko &
-- Goodier's Theory of Elasticity: ∫σ_xx dx = (4 − π) F/(π t), ∫σ_yy dx = −F/t).
function Bz.expansion_compliance(E, nu, t)
  return (4 - math.pi + math.pi * nu) / (math.pi * E * t)
end

-- The particles in a band `w` wide (across y) at each end of the horizontal
-- diameter of the disc centred at c with radius R: left, right. A coarse
-- packing (r_max = 2 r_min) can leave a band one mean diameter wide empty at
-- one end (measured: seed 2 of a 500-disc granite disc in a calibration), and
-- the expansion is a diagnostic the test must not die of: an empty band is
-- widened (×2, up to 3 times); a band that holds particles stays as it was.
local function expansion_gauges(sim, c, R, w)
  local function band(side, width)
    return sim:select(function(x)
      return math.abs(x[2] - c[2]) <= 0.5 * width and side * (x[1] - c[1]) >= R - width
    end)
  end
  local function gauge(side)
    local width = w
    for _ = 0, 3 do
      local g = band(side, width)
      if #g > 0 then return g end
      width = 2 * width
    end
    error("brazilian.load: empty expansion gauge band (" .. (side < 0 and "left" or "right") ..
      ", up to " .. (8 * w) .. " m wide)", 4)
  end
  return gauge(-1), gauge(1)
end

local function add_probes(sim, platen, left, right)
  local P, order = {}, {}
  local function add(name, def)
    P[name] = sim:add_probe(def)
    order[#order + 1] = P[name]
  end
  add("f_lo", {kind = "force", wall = platen.lo, axis = 2})
  add("f_hi", {kind = "force", wall = platen.hi, axis = 2})
  add("p_lo", {kind = "position", wall = platen.lo, axis = 2})
  add("p_hi", {kind = "position", wall = platen.hi, axis = 2})
  add("left", {kind = "position", particles = left, axis = 1})
  add("right", {kind = "position", particles = right, axis = 1})
  for _, q in ipairs{"time", "bonds_intact", "broken_tension", "broken_shear", "unbalanced_ratio"} do
    add(q, {kind = "stat", name = q})
  end
  for _, q in ipairs{"kinetic", "elastic", "dissipated", "external"} do add("e_" .. q, {kind = "energy", name = q}) end
  return P, order
end

-- The disc's geometry from the particles: centre, radius of the cut, the
-- diameter along the loading line (platen gap at contact) and the thickness.
function Bz.geometry(spec)
  local lo, hi = spec.sim:bounds()
  local g = {lo = lo, hi = hi}
  g.center = spec.core and spec.core.center or {0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])}
  g.D = hi[2] - lo[2]
  g.R = 0.5 * g.D
  g.t = spec.dim == 2 and spec.thickness or hi[3] - lo[3]
  return g
end

-- Runs the test on a bonded disc. Returns the result: peak_force, sigma_t
-- (σt,BTS), peak_displacement, stop, the expansion compliance fitted over
-- the loaded part before the first break, unbalanced_mean / _max (from 10 %
-- of the peak force up to the peak) and the series.
function Bz.load(spec, opts)
  local o = util.options("brazilian.load", Bz.defaults, opts)
  local sim, dim = spec.sim, spec.dim
  if not (o.velocity > 0) then error("brazilian.load: velocity must be > 0 (see demlab.quasistatic.velocity)", 2) end
  local macro = spec.material.macro
  local sigma_t = macro.sigma_t * o.strength_scale
  local strain_peak = 3 * sigma_t / macro.E  -- the centre's compressive strain at the splitting peak
  -- a bonded disc splits at 1–6 × the direct σt (σt,BTS/σt is the model's, not the target's): room to its peak
  local strain_limit = o.strain_limit > 0 and o.strain_limit or 60 * sigma_t / macro.E
  local g = Bz.geometry(spec)
  local d = 2 * spec.r_mean
  local V = o.velocity

  sim:set_damping{kind = "local", alpha = o.damping}
  for k = 1, dim do
    sim:set_wall_active(spec.walls.lo[k], k == 2)
    sim:set_wall_active(spec.walls.hi[k], k == 2)
  end
  local platen = {lo = spec.walls.lo[2], hi = spec.walls.hi[2]}
  sim:set_wall_friction(platen.lo, o.platen_friction)
  sim:set_wall_friction(platen.hi, o.platen_friction)
  local pl, ph = sim:wall(platen.lo).point, sim:wall(platen.hi).point
  pl[2], ph[2] = g.lo[2], g.hi[2]
  sim:set_wall_position(platen.lo, pl)
  sim:set_wall_position(platen.hi, ph)
  local function set_speed(f)
    sim:set_wall_velocity(platen.lo, util.axis_vec(dim, 2, V * f))
    sim:set_wall_velocity(platen.hi, util.axis_vec(dim, 2, -V * f))
  end

  local left, right = expansion_gauges(sim, g.center, g.R, o.gauge_layers * d)
  local probes, probe_order = add_probes(sim, platen, left, right)
  local r0 = sim:read_probes(probes)
  local gap0, width0, t0 = r0.p_hi - r0.p_lo, r0.right - r0.left, r0.time
  local dt = sim:time_step()
  local steps_to_peak = strain_peak * g.D / (2 * V * dt)
  local every = math.max(1, math.floor(steps_to_peak / o.rows))
  local steps_limit = strain_limit * g.D / (2 * V * dt)
  local max_steps = o.max_steps > 0 and o.max_steps or math.ceil(4 * steps_limit)
  if o.record then demlab.units{force = "N", displacement = "m", stress_bts = "Pa", expansion = "m"} end
  local kn = spec.micro[materials.roles(spec.material).normal_stiffness]
  local k_mod = kn and materials.modulus(kn, dim, spec.r_mean) or macro.E
  local ramp_steps = o.ramp * g.D * math.sqrt(density.of(spec) / k_mod) / dt
  if ramp_steps >= 1 then set_speed(0) else set_speed(1) end

  local res = {velocity = V, platen_friction = materials.wall_friction(spec, o.platen_friction), D = g.D,
    thickness = g.t, time = {}, displacement = {}, force = {}, stress = {},
    expansion = {}, unbalanced = {}, broken_tension = {}, broken_shear = {}}
  local peak, peak_row = 0.0, 0
  local stop, taken = "max_steps", 0
  local ramp_every = math.max(1, math.min(every, math.floor(ramp_steps / 20)))
  local next_progress = 0
  local snaps = snapshots.plan(sim, o.record and o.snapshots or -1, every)
  snaps.start()
  while taken < max_steps do
    local chunk = taken < ramp_steps and ramp_every or every
    if taken < ramp_steps then set_speed(math.min(1, (taken + 0.5 * chunk) / ramp_steps))
    elseif taken - chunk < ramp_steps then set_speed(1) end
    sim:step(chunk)
    taken = taken + chunk
    local r = sim:read_probes(probes)
    local delta = gap0 - (r.p_hi - r.p_lo)
    local F = 0.5 * (r.f_hi - r.f_lo)
    local row = {
      time = r.time - t0, displacement = delta, force = F, stress_bts = 2 * F / (math.pi * g.D * g.t),
      expansion = (r.right - r.left) - width0, bonds_intact = r.bonds_intact,
      broken_tension = r.broken_tension - r0.broken_tension, broken_shear = r.broken_shear - r0.broken_shear,
      e_kinetic = r.e_kinetic, e_elastic = r.e_elastic, e_dissipated = r.e_dissipated - r0.e_dissipated,
      e_external = r.e_external - r0.e_external, unbalanced = r.unbalanced_ratio,
    }
    if o.record then demlab.record(row) end
    local k = #res.force + 1
    res.time[k], res.displacement[k], res.force[k], res.stress[k] = row.time, delta, F, row.stress_bts
    res.expansion[k], res.unbalanced[k] = row.expansion, row.unbalanced
    res.broken_tension[k], res.broken_shear[k] = row.broken_tension, row.broken_shear
    local new_peak = F > peak
    if new_peak then peak, peak_row = F, k end
    snaps.row(taken, new_peak)
    if taken >= next_progress then
      next_progress = taken + 5 * every
      local f = 0.6 * math.min(1, delta / (strain_peak * g.D))
      if peak > 0 and F < 0.98 * peak then
        f = math.max(f, 0.6 + 0.4 * util.clamp((peak - F) / ((1 - o.stop_fraction) * peak), 0, 1))
      end
      demlab.progress(math.min(1, f), string.format("%s: displacement %.3e m, force %s (peak %s)", o.label, delta,
        util.si(F, "N"), util.si(peak, "N")))
    end
    if peak > 0 and k > peak_row and F < o.stop_fraction * peak then stop = "softened"; break end
    if delta >= strain_limit * g.D then stop = "strain_limit"; break end
  end
  snaps.finish(peak_row == #res.force)
  for _, id in ipairs(probe_order) do sim:remove_probe(id) end
  local n = #res.force
  res.rows, res.steps, res.stop, res.peak_row = n, taken, stop, peak_row
  res.peak_force = peak
  res.sigma_t = 2 * peak / (math.pi * g.D * g.t)
  res.peak_displacement = peak_row > 0 and res.displacement[peak_row] or 0
  res.broken_tension_total = res.broken_tension[n] or 0
  res.broken_shear_total = res.broken_shear[n] or 0
  res.unbalanced_mean, res.unbalanced_max = quasistatic.unbalanced_window(res.force, res.unbalanced, peak_row, peak)
  res.expansion_compliance = Bz.fit_expansion(res)
  util.say(o.label, "%s after %d steps (%d rows): F_max %s at displacement %.4g m; sigma_t,BTS = 2 F/(pi D t) = %s " ..
    "(D %s, t %s); bonds broken %d tension / %d shear", stop, taken, n, util.si(peak, "N"), res.peak_displacement,
    util.si(res.sigma_t, "Pa"), util.si(g.D, "m"), util.si(g.t, "m"), res.broken_tension_total, res.broken_shear_total)
  return res
end

-- The slope ΔD_x / F [m/N] by least squares through the origin over the rows
-- from 10 % to 60 % of the peak force that precede the first broken bond
-- (the elastic part); NaN when fewer than 3 rows qualify.
function Bz.fit_expansion(res)
  local sxy, sxx, n = 0.0, 0.0, 0
  for k = 1, res.peak_row do
    if res.broken_tension[k] + res.broken_shear[k] > 0 then break end
    local F = res.force[k]
    if F >= 0.1 * res.peak_force and F <= 0.6 * res.peak_force then
      sxy, sxx, n = sxy + F * res.expansion[k], sxx + F * F, n + 1
    end
  end
  return n >= 3 and sxy / sxx or 0 / 0
end

function Bz.record_summary(res)
  for k, v in pairs{peak_force = res.peak_force, sigma_t_bts = res.sigma_t, peak_displacement = res.peak_displacement,
    diameter = res.D, disc_thickness = res.thickness, velocity = res.velocity, loading_steps = res.steps,
    rows = res.rows, broken_tension = res.broken_tension_total, broken_shear = res.broken_shear_total,
    expansion_compliance = res.expansion_compliance} do
    demlab.meta(k, v)
  end
  demlab.meta("stop", res.stop)
  demlab.meta("platen_friction", res.platen_friction, "1")
end

return Bz
