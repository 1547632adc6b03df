-- demlab.density: the density the particles carry (§3.3), the protocol
-- option particle_density (docs/protocol-library.md, "Particle density").
--
-- A material file's density is the rock's bulk density (granite 2650 kg/m³,
-- concrete 2400, Berea sandstone 2200 with its ~20 % pores). A packing of
-- discs or spheres leaves its own voids (porosity n, about 0.15 in 2D and
-- 0.4 in 3D), so particles of the material's density make a specimen of
-- (1 − n) of the rock's mass. The choices:
--   grain  every particle has the material's density (m = γ V, §3.3 and
--          eq. 79); the specimen is lighter than the rock by (1 − n);
--   bulk   every particle's density is γ / (1 − n), n the specimen's
--          porosity once prepared: its mass is γ × its volume;
--   micro  particle i's density is γ / φ_i, φ_i = (V_c − V_o⁽ⁱ⁾)/V_c the
--          solid fraction of its control volume (engine/sim/control_volume.hpp).
--          The monograph's γ̄⁽ⁱ⁾ = γ φ_i is the density of the medium around
--          a particle whose own density is γ; the material file gives the
--          medium's (the rock's), so the particle's is γ / φ_i, and the
--          mass about each particle is the rock's over its control volume.
-- The choice is made once the specimen is prepared (bonded, cored), so
-- compaction, and with it the packing of a seed, is the same for all three.
local util = require "demlab.util"

local Dn = {}

Dn.modes = {"grain", "bulk", "micro"}

Dn.defaults = {
  mode = "grain",
  shell = 2.0,      -- micro: the control volume reaches this many mean radii beyond the particle's surface
  samples = 0,      -- micro: columns per control radius and axis; 0: sim:control_volume_solid_fractions' own
}

-- Whether `mode` is one of Dn.modes.
function Dn.known(mode)
  for _, m in ipairs(Dn.modes) do if m == mode then return true end end
  return false
end

-- The specimen's outline (as sim:control_volume_solid_fractions takes it)
-- and volume [m³] (2D: area × thickness): the particles' extent, cut to the
-- cored disc or cylinder when there is one (specimen.core) — the outline the
-- stresses are measured over (specimen.cross_section).
function Dn.outline(spec)
  local lo, hi = spec.sim:bounds()
  local outline = {box = {lo = lo, hi = hi}}
  local volume = spec.dim == 2 and spec.thickness or 1.0
  if spec.core then
    outline.round = {center = spec.core.center, radius = spec.core.radius}
    volume = volume * math.pi * spec.core.radius ^ 2
    if spec.dim == 3 then volume = volume * (hi[3] - lo[3]) end
  else
    for a = 1, spec.dim do volume = volume * (hi[a] - lo[a]) end
  end
  return outline, volume
end

-- Each particle's volume [m³] (2D: × thickness).
local function particle_volumes(spec)
  local v, t = {}, spec.dim == 2 and spec.thickness or 1.0
  for i, r in ipairs(spec.sim:radii()) do v[i] = spec.dim == 2 and math.pi * r * r * t or 4 / 3 * math.pi * r ^ 3 end
  return v
end

-- The mean density the particles of `spec` carry [kg/m³]: Dn.apply's, or
-- the material's for a specimen built without it (a hand-made lattice).
function Dn.of(spec)
  return spec.density or spec.material.density
end

-- Gives the particles of the prepared specimen their density (o.mode) and
-- records it: spec.density becomes the mean density the particles carry
-- (their mass over their volume), which the quasi-static velocity and the
-- loading's time scales use. Returns a report.
function Dn.apply(spec, opts)
  local o = util.options("density.apply", Dn.defaults, opts)
  if not Dn.known(o.mode) then
    error(string.format("density.apply: mode = '%s', expected %s", tostring(o.mode), table.concat(Dn.modes, ", ")), 2)
  end
  local sim, gamma = spec.sim, spec.material.density
  local outline, volume = Dn.outline(spec)
  local vols = particle_volumes(spec)
  local solid = 0.0
  for _, v in ipairs(vols) do solid = solid + v end
  local porosity = 1 - solid / volume
  local report = {mode = o.mode, volume = volume, solid = solid, porosity = porosity}
  if o.mode == "bulk" then
    report.factor = volume / solid  -- 1 / (1 − n)
    sim:set_density_factors(report.factor)
  elseif o.mode == "micro" then
    if not (o.shell >= 0) then error(string.format("density.apply: shell = %s, expected >= 0 mean radii", o.shell), 2) end
    local samples = o.samples > 0 and o.samples or nil
    local phi = sim:control_volume_solid_fractions{shell = o.shell * spec.r_mean, samples = samples,
      box = outline.box, round = outline.round}
    local f, lo, hi, sum = {}, math.huge, -math.huge, 0.0
    for i, p in ipairs(phi) do
      if not (p > 0) then error(string.format("density.apply: particle %d has an empty control volume", i), 2) end
      f[i] = 1 / p
      lo, hi, sum = math.min(lo, p), math.max(hi, p), sum + p
    end
    sim:set_density_factors(f)
    report.solid_fraction = {min = lo, max = hi, mean = sum / #phi}
  end
  local mass = 0.0
  for _, m in ipairs(sim:masses()) do mass = mass + m end
  report.mass = mass
  -- grain keeps the material's density exactly (no rounding through mass / volume)
  spec.density = o.mode == "grain" and gamma or mass / solid
  report.particle_density = spec.density
  util.say("density", "%s: particles of %.1f kg/m3 (material %g kg/m3), specimen porosity %.4f, mass %.4g kg = %.1f kg/m3 "
    .. "over its volume", o.mode, spec.density, gamma, porosity, mass, mass / volume)
  if report.solid_fraction then
    local s = report.solid_fraction
    util.say("density", "micro: control volumes %g mean radii beyond each particle, solid fraction %.4f .. %.4f (mean %.4f)",
      o.shell, s.min, s.max, s.mean)
    demlab.meta("micro_solid_fraction_min", s.min, "1")
    demlab.meta("micro_solid_fraction_max", s.max, "1")
    demlab.meta("micro_solid_fraction_mean", s.mean, "1")
  end
  demlab.meta("particle_density_mean", spec.density, "kg/m^3")
  demlab.meta("specimen_porosity", porosity, "1")
  demlab.meta("specimen_volume", volume, "m^3")
  demlab.meta("specimen_mass", mass, "kg")
  return report
end

return Dn
