-- demlab.uniaxial: strain-controlled uniaxial compression and tension
-- (§4.5). The two loading boundaries move at V towards each other
-- (compression) or apart (tension) along the loading axis (y in 2D, z in
-- 3D); the lateral directions are free. The platens (docs/protocol-library.md):
--   walls    rigid plane walls, compression only (a plane wall cannot pull);
--            their contacts' friction platen_friction (< 0: the law's μ)
--   clamps   clamped end layers of particles, rigid: fixed, not rotating
--            (either mode; the tension default)
--   sliding  clamped end layers whose velocity is imposed along the loading
--            axis only: they slide across it and rotate (YADE's blockedDOFs)
--
-- Measured each record (sign convention: tension positive):
--   strain_axial   change of the distance between the loading boundaries over
--                  its initial value L0 (walls: wall planes; clamps: the inner
--                  faces of the clamped layers)
--   strain_lateral change of the distance between the centroids of the
--                  particles in the lateral boundary bands (one diameter
--                  thick) over its initial value, averaged over the lateral axes;
--                  a cored cylinder: the change of the mean distance of the
--                  outer ring's particles from their axis over its initial value
--   stress_axial   N / A, N = (F_lo − F_hi)/2 the mean axial force the
--                  specimen exerts on the two boundaries, A the current cross
--                  section A0 Π(1 + ε_lat) (2D: width × thickness)
-- Stops when the peak is passed and |σ| fell to stop_fraction |σ_peak|, at the
-- strain limit, or at max_steps.
--
-- Confined compression (confinement = σ3 > 0; biaxial in 2D, true triaxial
-- on a 3D prism): the lateral walls stay and are servo-controlled
-- (demlab.servo) to hold σ3. First every wall pair is servoed to σ3 (the
-- hydrostatic stage), then the axial walls load at V while the lateral ones
-- keep σ3: they move with the body (servo.axis_body, every servo_every
-- steps) and hold σ3 A within every step (sim:set_wall_load, a force
-- actuator: engine/walls/held_load.hpp); with held_walls = false a servo
-- through the walls' own contacts (servo.axis_contacts) runs every step
-- instead. A cored 3D cylinder is confined
-- by a membrane of boundary-particle forces instead (demlab.membrane, the
-- triaxial cell's sleeve), re-placed on the moving surface every servo_every
-- steps, the axial walls servoed to σ3 in the hydrostatic stage. Extra rows:
-- stress_lateral (the mean lateral wall or membrane stress, compression
-- negative) and confinement_error, the largest |σ_lat − σ3|/σ3 over the
-- servo or membrane updates since the last row.
local util = require "demlab.util"
local specimen = require "demlab.specimen"
local snapshots = require "demlab.snapshots"
local servo = require "demlab.servo"
local membrane = require "demlab.membrane"
local quasistatic = require "demlab.quasistatic"
local materials = require "demlab.materials"
local density = require "demlab.density"

local U = {}

U.defaults = {
  mode = "compression",   -- or "tension"
  boundary = "",          -- "walls", "clamps" or "sliding"; "": walls for compression, clamps for tension
  platen_friction = -1,   -- walls: the Coulomb coefficient of their contacts; < 0: the contact law's μ
  velocity = 0,           -- speed of each loading boundary [m/s] (demlab.quasistatic.velocity); required
  clamp_layers = 2,       -- thickness of each clamped end layer, in mean diameters
  gauge_layers = 1,       -- thickness of the lateral gauge bands, in mean diameters
  stop_fraction = 0.5,    -- stop once |σ| < stop_fraction |σ_peak| after the peak
  strain_limit = 0,       -- |ε_axial| at which to stop; 0: 8 σ/E of the material targets (σ × strength_scale)
  strength_scale = 1,     -- the specimen's expected strength over the material's target σ (lab.parameters)
  max_steps = 0,          -- 0: 4 × the steps the strain limit needs
  rows = 200,             -- records expected up to the strain at the target peak (sets the record interval)
  record = true,          -- write rows to the run record (false: keep them in the result only)
  damping = 0.7,          -- local damping coefficient during loading
  overlap_bound = 0,      -- flag overlaps deeper than this [m]; 0: Gap_c of the gap check, if any
  snapshots = 0,          -- particle snapshots spread over the test, plus one at the start and one at the end;
                          -- 0: the start, the peak and the end; -1: none
  duration = 0,           -- expected test duration [s] (eq. 75, demlab.quasistatic.velocity); 0: 3 sigma/E L0 / (2 V)
  label = "",             -- progress-line label; "": the mode
  ramp = 5,               -- boundaries accelerate from 0 to V over this many P-wave transits of L0
  confinement = 0,        -- σ3 [Pa] held by servo-controlled lateral walls (compression, walls); 0: free sides
  servo_every = 0,        -- steps between servo updates of the confining walls; 0: one wave transit of the width
  servo_gain = 0.5,       -- fraction of the confinement error the lateral walls correct per update
  servo_contact_gain = 1.0,  -- the per-step servo through the walls' contacts (servo.axis_contacts); 0: none
  held_walls = true,      -- the lateral walls hold σ3 A within every step (sim:set_wall_load) instead of that servo
}

-- The test material's contact stiffness [N/m] for the servo (per unit
-- thickness × thickness in 2D).
local function servo_stiffness(spec)
  local k = spec.micro[materials.roles(spec.material).normal_stiffness]
  return k * (spec.dim == 2 and spec.thickness or 1)
end

-- The hydrostatic stage: every wall pair servoed to σ3, then held (a
-- cylinder: the membrane at σ3 and the axial walls servoed). Returns the
-- cylinder's membrane, nil for a prism.
local function confine(spec, p)
  local settings = {gain = 0.05, step_limit = 5e-4, tolerance = 0.005, unbalanced = 0.01, every = 10,
    update = 100, max_steps = 200000}
  local taken, reason, skin
  if spec.core then
    skin = membrane.new(spec, p)
    taken, reason = membrane.confine(skin, servo_stiffness(spec), settings, "confinement")
    -- the membrane as the hydrostatic stage left it: its area against the cylinder's 2πRH
    demlab.meta("membrane_area", skin.area, "m2")
    demlab.meta("membrane_particles", #skin.members, "1")
    demlab.meta("membrane_cells_empty", skin.empty, "1")
  else
    taken, reason = servo.converge(spec, p, servo_stiffness(spec), settings, "confinement")
  end
  util.say("confinement", "%s after %d steps at sigma_3 = %s", reason, taken, util.si(p, "Pa"))
  if reason ~= "converged" then error("uniaxial.load: the hydrostatic stage did not reach sigma_3 = " .. p .. " Pa", 3) end
  demlab.meta("confinement_steps", taken, "1")
  return skin
end

-- The quantities of a record row as engine probes (sim:add_probe): created
-- once, read in one call per row. Returns the probe table (name -> id) and
-- the ids in creation order (to remove them again).
local function add_probes(sim, b, a, gauges, ring)
  local P, order = {}, {}
  local function add(name, def)
    P[name] = sim:add_probe(def)
    order[#order + 1] = P[name]
  end
  local source = b.kind == "walls" and "wall" or "group"
  add("f_lo", {kind = "force", [source] = b.lo, axis = a})
  add("f_hi", {kind = "force", [source] = b.hi, axis = a})
  if b.kind == "walls" then
    add("p_lo", {kind = "position", wall = b.lo, axis = a})
    add("p_hi", {kind = "position", wall = b.hi, axis = a})
  else  -- the clamped layers' mean positions
    add("p_lo", {kind = "position", particles = b.lo_members, axis = a})
    add("p_hi", {kind = "position", particles = b.hi_members, axis = a})
  end
  for k, g in ipairs(gauges) do
    g.left_probe, g.right_probe = "left" .. k, "right" .. k
    add(g.left_probe, {kind = "position", particles = g.left, axis = g.axis})
    add(g.right_probe, {kind = "position", particles = g.right, axis = g.axis})
  end
  -- a cylinder: the outer ring's mean distance from its centroid's axis (the loading axis)
  if ring then add("ring", {kind = "radial", particles = ring.members, axis = a}) end
  for _, q in ipairs{"time", "bonds_intact", "broken_tension", "broken_shear", "unbalanced_ratio"} do
    add(q, {kind = "stat", name = q})
  end
  for _, q in ipairs{"kinetic", "elastic", "dissipated", "external"} do add("e_" .. q, {kind = "energy", name = q}) end
  add("overlap", {kind = "max_overlap"})
  return P, order
end

-- eq. 75: the expected duration of a test whose two boundaries move at V
-- each over L0, to the strain 3 σ/E of the targets (strain_peak = σ/E), as
-- demlab.quasistatic.velocity's default [s].
function U.expected_duration(strain_peak, L0, V)
  return 3 * strain_peak * L0 / (2 * V)
end

-- The progress fraction of a test at time t since loading began, of the
-- expected duration T (eq. 75): t / T, linear in time so that the ETA holds
-- while the test runs as expected. Past the peak, the stress falling to the
-- stop (soft: 0 at the peak, 1 at stop_fraction of it) takes the rest from
-- the fraction reached at the peak (at_peak), so the bar ends at 1 whether
-- the test ends before T (an uncalibrated material peaks far earlier than
-- its targets say) or after it.
function U.progress_fraction(t, T, at_peak, soft)
  local f = math.min(1, t / T)
  if at_peak and soft and soft > 0 then f = math.max(f, at_peak + (1 - at_peak) * math.min(1, soft)) end
  return math.min(1, math.max(0, f))
end

-- Runs the test on a bonded specimen. Returns the result: peak (signed
-- stress), peak_strain, stop (reason), E_prime and nu_prime (E′, ν′ of the
-- curve by reports/extract through demlab.extract, the definition demlab
-- report uses; NaN with extract_note saying why when the curve has no linear
-- part), unbalanced_mean / _max (from 10 % of the peak up to the peak),
-- overlap flags, and the series (time, strain, stress, lateral, unbalanced,
-- bonds_intact, broken_tension, broken_shear).
function U.load(spec, opts)
  local o = util.options("uniaxial.load", U.defaults, opts)
  local sim, dim, a = spec.sim, spec.dim, spec.axis
  local tension = o.mode == "tension"
  if o.mode ~= "compression" and o.mode ~= "tension" then
    error("uniaxial.load: mode = '" .. tostring(o.mode) .. "', expected 'compression' or 'tension'", 2)
  end
  local kind = o.boundary ~= "" and o.boundary or (tension and "clamps" or "walls")
  if kind ~= "walls" and kind ~= "clamps" and kind ~= "sliding" then
    error("uniaxial.load: boundary = '" .. kind .. "', expected 'walls', 'clamps' or 'sliding'", 2)
  end
  if tension and kind == "walls" then error("uniaxial.load: tension needs clamped end layers (walls cannot pull)", 2) end
  if o.platen_friction >= 0 and kind ~= "walls" then
    error("uniaxial.load: platen_friction applies to walls; boundary = '" .. kind .. "' clamps its end layers", 2)
  end
  local confined = o.confinement > 0
  if confined and (tension or kind ~= "walls" or (spec.core and dim ~= 3)) then
    error("uniaxial.load: confinement needs compression between walls on a prism (2D or 3D) or a 3D cylinder", 2)
  end
  if not (o.velocity > 0) then error("uniaxial.load: velocity must be > 0 (see demlab.quasistatic.velocity)", 2) end
  local macro = spec.material.macro
  local sigma_target = (tension and macro.sigma_t or macro.sigma_c) * o.strength_scale
  local E_target = tension and macro.E_tension or macro.E
  local strain_peak = sigma_target / E_target
  local strain_limit = o.strain_limit > 0 and o.strain_limit or 8 * strain_peak
  local overlap_bound = o.overlap_bound > 0 and o.overlap_bound or (spec.gap and spec.gap.gap_c or math.huge)

  sim:set_damping{kind = "local", alpha = o.damping}
  local lo, hi = sim:bounds()
  local d = 2 * spec.r_mean
  local V = o.velocity
  local sgn = tension and -1 or 1   -- the lower boundary moves along +axis in compression
  local b = {kind = kind}
  local L0, skin
  if kind == "walls" then
    for k = 1, dim do
      local active = (k == a) or (confined and not spec.core)
      sim:set_wall_active(spec.walls.lo[k], active)
      sim:set_wall_active(spec.walls.hi[k], active)
    end
    if confined then
      skin = confine(spec, o.confinement)
      lo, hi = sim:bounds()
    end
    b.lo, b.hi = spec.walls.lo[a], spec.walls.hi[a]
    sim:set_wall_friction(b.lo, o.platen_friction)
    sim:set_wall_friction(b.hi, o.platen_friction)
    local pl, ph = sim:wall(b.lo).point, sim:wall(b.hi).point
    if not confined then  -- confined: the walls stay where the hydrostatic stage left them, pressing at σ3
      pl[a], ph[a] = lo[a], hi[a]
      sim:set_wall_position(b.lo, pl)
      sim:set_wall_position(b.hi, ph)
    end
    sim:set_wall_velocity(b.lo, util.axis_vec(dim, a, sgn * V))
    sim:set_wall_velocity(b.hi, util.axis_vec(dim, a, -sgn * V))
    L0 = ph[a] - pl[a]
  else
    for k = 1, dim do
      sim:set_wall_active(spec.walls.lo[k], false)
      sim:set_wall_active(spec.walls.hi[k], false)
    end
    local t = o.clamp_layers * d
    local blo, bhi = util.copy(lo), util.copy(hi)
    bhi[a] = lo[a] + t
    b.lo_members = sim:select{box = {lo = lo, hi = bhi}}
    blo[a] = hi[a] - t
    b.hi_members = sim:select{box = {lo = blo, hi = hi}}
    if #b.lo_members == 0 or #b.hi_members == 0 then error("uniaxial.load: empty clamp layer", 2) end
    local imposed = kind == "sliding" and ({"x", "y", "z"})[a] or nil  -- nil: every axis, a rigid clamp
    b.lo = sim:add_group("clamp_lo", b.lo_members, util.axis_vec(dim, a, sgn * V), imposed)
    b.hi = sim:add_group("clamp_hi", b.hi_members, util.axis_vec(dim, a, -sgn * V), imposed)
    L0 = (hi[a] - t) - (lo[a] + t)
  end
  -- lateral gauges: the particles of a band one diameter thick on each lateral side
  -- (a cylinder: the outer ring, whose mean distance from the axis gives the radial strain)
  local gauges = {}
  local A0 = dim == 2 and spec.thickness or 1.0
  local ring
  if spec.core then
    local c, R, w = spec.core.center, spec.core.radius, o.gauge_layers * d
    ring = {members = sim:select(function(x) return (x[1] - c[1]) ^ 2 + (x[2] - c[2]) ^ 2 >= (R - w) ^ 2 end)}
    if #ring.members == 0 then error("uniaxial.load: empty radial gauge ring", 2) end
    A0 = math.pi * R * R
  end
  for _, l in ipairs(ring and {} or spec.lateral) do
    local g = {axis = l}
    local w = o.gauge_layers * d
    local blo, bhi = util.copy(lo), util.copy(hi)
    bhi[l] = lo[l] + w
    g.left = sim:select{box = {lo = lo, hi = bhi}}
    blo[l] = hi[l] - w
    g.right = sim:select{box = {lo = blo, hi = hi}}
    g.width0 = hi[l] - lo[l]
    A0 = A0 * g.width0
    gauges[#gauges + 1] = g
  end
  local probes, probe_order = add_probes(sim, b, a, gauges, ring)
  local r0 = sim:read_probes(probes)  -- the reference state of the row's quantities
  if ring then ring.r0 = r0.ring end
  for _, g in ipairs(gauges) do g.d0 = r0[g.right_probe] - r0[g.left_probe] end
  local p_lo0, p_hi0, t0 = r0.p_lo, r0.p_hi, r0.time
  local dt = sim:time_step()
  local steps_to_peak = strain_peak * L0 / (2 * V * dt)
  local every = math.max(1, math.floor(steps_to_peak / o.rows))
  local max_steps = o.max_steps > 0 and o.max_steps or math.ceil(4 * strain_limit * L0 / (2 * V * dt))
  -- eq. 75: the expected duration, for the progress line (and its ETA)
  local duration = o.duration > 0 and o.duration or U.expected_duration(strain_peak, L0, V)
  local label = o.label ~= "" and o.label or o.mode
  if o.record then demlab.units{force_axial = "N", overlap_max = "m"} end  -- the standard series have theirs
  if o.record and confined then demlab.units{stress_lateral = "Pa", confinement_error = "1"} end
  -- a boundary started at V at once sends a stress step √(ρK) V through the
  -- specimen; accelerate over a few wave transits instead
  local kn = spec.micro[materials.roles(spec.material).normal_stiffness]
  local k_mod = kn and materials.modulus(kn, dim, spec.r_mean) or E_target
  local transit = L0 * math.sqrt(density.of(spec) / k_mod)
  local ramp_steps = o.ramp * transit / dt
  local speed = 1.0  -- the loading boundaries' speed, a fraction of V (the ramp)
  local function set_speed(f)
    speed = f
    local v = sgn * V * f
    if kind == "walls" then
      sim:set_wall_velocity(b.lo, util.axis_vec(dim, a, v))
      sim:set_wall_velocity(b.hi, util.axis_vec(dim, a, -v))
    else
      sim:set_group_velocity(b.lo, util.axis_vec(dim, a, v))
      sim:set_group_velocity(b.hi, util.axis_vec(dim, a, -v))
    end
  end
  if ramp_steps >= 1 then set_speed(0) end
  -- steps, with the confining walls servoed in between; returns the largest
  -- relative error of the confinement and the mean lateral stress
  local v_servo = 5e-4 * spec.r_mean / dt
  -- the body's modulus against the lateral walls: the target E (2D: E' = E/(1 − ν²))
  local M = dim == 2 and E_target / (1 - macro.nu ^ 2) or E_target
  local nu_lat = dim == 2 and macro.nu / (1 - macro.nu) or macro.nu  -- ν' of the targets
  local c_p = math.sqrt(M / density.of(spec))
  local every_servo = o.servo_every > 0 and o.servo_every or math.max(1, math.floor((hi[1] - lo[1]) / c_p / dt))
  local servo_state, since = {}, 0
  local v_body, face, k_servo = {}, {}, servo_stiffness(spec)  -- per lateral axis, as the last servo update left them
  local function lateral_error()
    local worst, sum = 0.0, 0.0
    for _, l in ipairs(spec.lateral) do
      local sl = specimen.wall_stress(spec, l)
      worst, sum = math.max(worst, math.abs(sl - o.confinement) / o.confinement), sum + sl
    end
    return worst, sum / #spec.lateral
  end
  -- n steps with update() after every every_servo of them and each_step(),
  -- when given, after every other step; returns the largest error they returned
  local function step_updating(n, update, each_step)
    local worst, left = 0.0, n
    while left > 0 do
      local s = each_step and 1 or math.min(left, every_servo - since)
      sim:step(s)
      left, since = left - s, since + s
      if since >= every_servo then
        worst = math.max(worst, update(since))
        since = 0
      elseif each_step then
        worst = math.max(worst, each_step())
      end
    end
    return worst
  end
  -- the lateral walls of axis l hold σ3 on their face within every step
  local function hold(l, wlo, whi)
    face[l] = specimen.wall_face(spec, l, wlo, whi)
    if not o.held_walls then return end
    sim:set_wall_load(spec.walls.lo[l], o.confinement * face[l])
    sim:set_wall_load(spec.walls.hi[l], o.confinement * face[l])
  end
  local function servo_walls(steps)
    local worst = 0.0
    local wlo, whi = specimen.wall_box(spec)
    for _, l in ipairs(spec.lateral) do
      -- the lateral walls follow the elastic widening ν' ε̇_axial W/2 (walls move outward: negative)
      local v_ff = -nu_lat * (2 * V * speed / L0) * 0.5 * (whi[l] - wlo[l])
      local sl
      sl, v_body[l] = servo.axis_body(spec, l, o.confinement, M, o.servo_gain, steps, v_servo, wlo, whi, servo_state, v_ff)
      hold(l, wlo, whi)
      worst = math.max(worst, math.abs(sl - o.confinement) / o.confinement)
    end
    return worst
  end
  if confined and not skin then
    local wlo, whi = specimen.wall_box(spec)
    for _, l in ipairs(spec.lateral) do hold(l, wlo, whi) end
  end
  local function servo_contacts()
    local worst = 0.0
    for _, l in ipairs(spec.lateral) do
      local sl = servo.axis_contacts(spec, l, o.confinement, k_servo, o.servo_contact_gain, v_body[l] or 0, v_servo,
        face[l] or specimen.wall_face(spec, l, specimen.wall_box(spec)))
      worst = math.max(worst, math.abs(sl - o.confinement) / o.confinement)
    end
    return worst
  end
  local function advance(n)
    if not confined then sim:step(n); return nil, nil end
    if skin then
      local worst = step_updating(n, function() return (membrane.update(skin)) end)
      local now = membrane.stress(skin)
      return math.max(worst, math.abs(now - o.confinement) / o.confinement), now
    end
    local each_step = o.held_walls and function() return (lateral_error()) end
      or (o.servo_contact_gain > 0 and servo_contacts or nil)
    local worst = step_updating(n, servo_walls, each_step)
    local now, mean = lateral_error()
    return math.max(worst, now), mean
  end
  local res = {mode = o.mode, boundary = kind, velocity = V,
    platen_friction = kind == "walls" and materials.wall_friction(spec, o.platen_friction) or nil,
    L0 = L0, A0 = A0, time = {}, strain = {}, stress = {},
    lateral = {}, unbalanced = {}, bonds_intact = {}, broken_tension = {}, broken_shear = {}, overlap_rows = 0,
    overlap_max = 0}
  local peak, peak_strain, peak_row = 0.0, 0.0, 0
  local stop = "max_steps"
  local taken = 0
  local ramp_every = math.max(1, math.min(every, math.floor(ramp_steps / 20)))
  local next_progress = 0
  local snaps = snapshots.plan(sim, o.record and o.snapshots or -1, every)  -- none for a result-only run
  snaps.start()  -- the specimen as loading starts
  local peak_t = nil  -- progress fraction at the peak
  while taken < max_steps do
    local chunk = every
    if taken < ramp_steps then
      chunk = ramp_every
      set_speed(math.min(1, (taken + 0.5 * chunk) / ramp_steps))
    elseif taken - chunk < ramp_steps then
      set_speed(1)
    end
    local conf_err, sigma_lat = advance(chunk)
    taken = taken + chunk
    local r = sim:read_probes(probes)
    local eps = ((r.p_hi - r.p_lo) - (p_hi0 - p_lo0)) / L0
    local lat, area = 0.0, A0
    for _, g in ipairs(gauges) do
      local dl = r[g.right_probe] - r[g.left_probe]
      local e = (dl - g.d0) / g.d0
      lat = lat + e / #gauges
      area = area * (1 + e)
    end
    if ring then
      lat = (r.ring - ring.r0) / ring.r0
      area = A0 * (1 + lat) ^ 2
    end
    local n_ax = 0.5 * (r.f_lo - r.f_hi)  -- the mean axial force on the two boundaries
    local sigma = n_ax / area
    if r.overlap > overlap_bound then res.overlap_rows = res.overlap_rows + 1 end
    res.overlap_max = math.max(res.overlap_max, r.overlap)
    local row = {
      time = r.time - t0, strain_axial = eps, strain_lateral = lat, stress_axial = sigma,
      force_axial = n_ax, bonds_intact = r.bonds_intact,
      broken_tension = r.broken_tension - r0.broken_tension, broken_shear = r.broken_shear - r0.broken_shear,
      e_kinetic = r.e_kinetic, e_elastic = r.e_elastic, e_dissipated = r.e_dissipated - r0.e_dissipated,
      e_external = r.e_external - r0.e_external, unbalanced = r.unbalanced_ratio, overlap_max = r.overlap,
    }
    if confined then
      row.stress_lateral, row.confinement_error = -sigma_lat, conf_err
      res.confinement_error_max = math.max(res.confinement_error_max or 0, conf_err)
    end
    if o.record then demlab.record(row) end
    local k = #res.strain + 1
    res.strain[k], res.stress[k], res.lateral[k], res.unbalanced[k] = eps, sigma, lat, r.unbalanced_ratio
    res.time[k], res.bonds_intact[k] = row.time, row.bonds_intact
    res.broken_tension[k], res.broken_shear[k] = row.broken_tension, row.broken_shear
    local mag = tension and sigma or -sigma
    local new_peak = mag > peak
    if new_peak then peak, peak_strain, peak_row = mag, eps, k end
    snaps.row(taken, new_peak)
    if new_peak then peak_t = U.progress_fraction(row.time, duration) end
    if taken >= next_progress then
      next_progress = taken + 5 * every
      local soft = peak > 0 and mag < 0.98 * peak and (peak - mag) / ((1 - o.stop_fraction) * peak) or 0
      demlab.progress(U.progress_fraction(row.time, duration, peak_t, soft),
        string.format("%s: strain %.3e, stress %s (peak %s)", label, eps, util.si(sigma, "Pa"), util.si(peak, "Pa")))
    end
    if peak > 0 and k > peak_row and mag < o.stop_fraction * peak then stop = "softened"; break end
    if math.abs(eps) >= strain_limit then stop = "strain_limit"; break end
  end
  snaps.finish(peak_row == #res.strain)
  for _, id in ipairs(probe_order) do sim:remove_probe(id) end
  if confined then servo.stop(spec, spec.lateral) end
  if confined and not skin then
    for _, l in ipairs(spec.lateral) do
      sim:set_wall_load(spec.walls.lo[l], -1)
      sim:set_wall_load(spec.walls.hi[l], -1)
    end
  end
  local n = #res.strain
  res.rows, res.steps, res.stop = n, taken, stop
  res.peak = tension and peak or -peak           -- signed, tension positive
  res.peak_strain, res.peak_row = peak_strain, peak_row
  local ex, why = demlab.extract{dim = dim, test = o.mode, series = {time = res.time, strain_axial = res.strain,
    strain_lateral = res.lateral, stress_axial = res.stress, bonds_intact = res.bonds_intact}}
  res.E_prime, res.nu_prime = ex and ex.E_prime or 0 / 0, ex and ex.nu_prime or 0 / 0
  res.extract_note = why
  res.unbalanced_mean, res.unbalanced_max = quasistatic.unbalanced_window(res.stress, res.unbalanced, peak_row, peak)
  if confined then res.confinement, res.residual = o.confinement, res.stress[n] end
  res.broken_tension_total = res.broken_tension[n] or 0
  res.broken_shear_total = res.broken_shear[n] or 0
  util.say(label, "%s after %d steps (%d rows): peak %s at strain %.4g; E' %s, nu' %.3f; " ..
    "bonds broken %d tension / %d shear", stop, taken, n, util.si(res.peak, "Pa"), peak_strain,
    util.si(res.E_prime, "Pa"), res.nu_prime, res.broken_tension_total, res.broken_shear_total)
  if why then util.say(label, "no E', nu': %s", why) end
  if res.overlap_rows > 0 then
    util.say(label, "FLAG: overlap deeper than the compression bound %.4g m in %d rows (deepest %.4g m)",
      overlap_bound, res.overlap_rows, res.overlap_max)
  end
  return res
end

-- Stores a result's summary in the run file under meta.<prefix>*.
function U.record_summary(res, prefix)
  prefix = prefix or ""
  for k, v in pairs{peak = res.peak, peak_strain = res.peak_strain, velocity = res.velocity, L0 = res.L0, A0 = res.A0, loading_steps = res.steps, rows = res.rows,
    broken_tension = res.broken_tension_total, broken_shear = res.broken_shear_total,
    overlap_flagged_rows = res.overlap_rows, overlap_max = res.overlap_max,
    confinement = res.confinement, residual = res.residual, confinement_error_max = res.confinement_error_max} do
    demlab.meta(prefix .. k, v)
  end
  demlab.meta(prefix .. "stop", res.stop)
  demlab.meta(prefix .. "boundary", res.boundary)
  -- the friction the walls' contacts had (the law's μ unless platen_friction was given)
  if res.platen_friction then demlab.meta(prefix .. "platen_friction", res.platen_friction, "1") end
end

return U
