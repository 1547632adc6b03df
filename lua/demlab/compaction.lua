-- demlab.compaction: dynamic compaction to a dense state (§4.1). The walls
-- of the specimen box close in under servo control until every pair of
-- walls holds the confining stress `pressure` and the assembly is in
-- equilibrium; particles are frictionless meanwhile (specimen.mu_compaction),
-- which gives the densest packing the size distribution allows. Reports the
-- porosity and the coordination number.
--
-- Servo: demlab.servo (as PFC's), each wall's travel per step limited to
-- step_limit · R̄.
local util = require "demlab.util"
local specimen = require "demlab.specimen"
local materials = require "demlab.materials"
local walls = require "demlab.servo"

local C = {}

C.defaults = {
  pressure = 0,         -- confining stress of the dense packing [Pa]; 0: 1e-3 × the compaction material's
                        -- K_nc (2D) or K_nc/R̄ (3D), overlaps of about 1e-3 of a diameter
  final_pressure = 0,   -- stress the walls are eased to before bonding [Pa]; 0: 0.1 σt × soft_compaction
                        -- × strength_scale
  strength_scale = 1,   -- the specimen's expected strengths over the material's targets (lab.parameters)
  gain = 0.05,          -- servo gain (fraction of the one-layer correction per step)
  step_limit = 5e-4,    -- largest wall travel per step, in mean radii
  tolerance = 0.02,     -- |σ − p| / p on every axis at the end of each stage
  unbalanced = 1e-2,    -- unbalanced-force ratio at the end of each stage
  every = 50,           -- steps between servo updates
  max_steps = 400000,   -- per stage
  damping = 0.7,        -- local (non-viscous) damping coefficient during compaction
}

-- One servo stage: walls close in (or ease off) until every axis holds p.
local function servo(spec, o, p, k, label)
  local taken, reason = walls.converge(spec, p, k, o, label)
  if reason ~= "converged" then
    util.say("compaction", "warning: %s did not converge within %d steps (unbalanced %.3g)", label, o.max_steps,
      spec.sim:stats().unbalanced_ratio)
  end
  return taken, reason
end

-- Compacts the specimen of demlab.specimen.generate. Two stages: the walls
-- close in to `pressure` (the dense state), then ease off to
-- `final_pressure`. The overlaps left by compaction stay in the geometry:
-- bonds are made stress-free, but a bond that breaks later pushes its pair
-- apart with K_nc (test material) × that overlap. Easing off to 0.1 σt ×
-- soft_compaction makes that force about 0.1 σt (2R̄)^(D−1) ≈ 0.1 R_n,
-- harmless; at the dense-state pressure every failing bond would be a small
-- explosion. Returns a report (porosity, coordination, steps, pressures).
function C.compact(spec, opts)
  local o = util.options("compaction.compact", C.defaults, opts)
  local sim, dim = spec.sim, spec.dim
  sim:set_damping{kind = "local", alpha = o.damping}
  -- contact stiffness of the compaction material [N/m]: per unit thickness × thickness in 2D
  local knc = spec.knc_compaction or spec.material.macro.E * 2 * spec.r_mean * spec.soft_compaction
  local k = knc * (dim == 2 and spec.thickness or 1)
  local p1 = o.pressure > 0 and o.pressure or 1e-3 * materials.modulus(knc, dim, spec.r_mean)
  local p2 = o.final_pressure > 0 and o.final_pressure or 0.1 * spec.material.macro.sigma_t * spec.soft_compaction
    * o.strength_scale
  local n1, r1 = servo(spec, o, p1, k, "compaction")
  local porosity_dense = specimen.porosity(spec)
  -- ease off a decade at a time, so that the packing follows the walls
  local n2, r2, p = 0, "converged", p1
  while p > p2 do
    p = math.max(p2, 0.1 * p)
    local n, r = servo(spec, o, p, k, "easing off")
    n2 = n2 + n
    if r ~= "converged" then r2 = r end
  end
  local taken = n1 + n2
  local reason = (r1 == "converged" and r2 == "converged") and "converged" or "not converged"
  local porosity = specimen.porosity(spec)
  local z = sim:coordination()
  local report = {
    steps = taken, steps_dense = n1, steps_easing = n2, reason = reason, pressure = p1, final_pressure = p2,
    porosity = porosity, porosity_dense = porosity_dense, coordination = z.mean, coordination_mechanical = z.mechanical,
    rattlers = z.rattlers, unbalanced = sim:stats().unbalanced_ratio,
  }
  C.record(report)
  return report
end

-- Prints and records a compaction report (also one loaded with a prepared
-- packing, lab.prepare, so that the run file says the same either way).
function C.record(r)
  util.say("compaction", "%s after %d + %d steps: porosity %.4f (%.4f at %s), coordination %.3f (%.3f without %d rattlers) at %s",
    r.reason, r.steps_dense, r.steps_easing, r.porosity, r.porosity_dense, util.si(r.pressure, "Pa"), r.coordination,
    r.coordination_mechanical, r.rattlers, util.si(r.final_pressure, "Pa"))
  demlab.meta("porosity", r.porosity, "1")
  demlab.meta("coordination", r.coordination, "1")
  demlab.meta("coordination_mechanical", r.coordination_mechanical, "1")
  demlab.meta("compaction_pressure", r.pressure, "Pa")
  demlab.meta("compaction_final_pressure", r.final_pressure, "Pa")
  demlab.meta("compaction_steps", r.steps, "1")
end

return C
