-- Experiment (docs/seed-comparison.md, the tension modulus): one specimen
-- loaded first in compression until just past its peak (|σ| back to
-- precompress × the peak), then, between clamped end layers, in tension;
-- the run file records the tension stage. The monograph's §4.5: "se somete
-- la probeta primeramente a compresión y posteriormente a tracción".
-- demlab run tests_lab/experiments/compression_then_tension_2d.lua [--material FILE] [--set precompress=0.99 ...]
local lab = require "demlab.lab"
local uniaxial = require "demlab.uniaxial"
local quasistatic = require "demlab.quasistatic"
local materials = require "demlab.materials"
local specimen = require "demlab.specimen"
local util = require "demlab.util"
local P = demlab.params(lab.parameters{dim = 2, test = "tension", n = 400, precompress = 0.99})
lab.check(P)
local mat = demlab.material(P.material ~= "" and P.material or nil)
demlab.set_attr("test", "tension")
demlab.set_attr("dim", P.dim)
local spec = lab.prepare(P, mat)
materials.record(mat, spec.micro)
demlab.meta("mean_radius", spec.r_mean, "m")
demlab.meta("thickness", spec.thickness, "m")
demlab.meta("particles", spec.n, "1")
demlab.meta("dt", spec.sim:time_step(), "s")
local a = spec.axis
local area = specimen.cross_section(spec)
local function velocity(mode)
  local lo, hi = spec.sim:bounds()
  return quasistatic.velocity(spec, {mode = mode, kappa = P.kappa, length = hi[a] - lo[a], area = area,
    strength_scale = P.strength_scale}).V
end
local pre = uniaxial.load(spec, {mode = "compression", velocity = velocity("compression"), stop_fraction = P.precompress,
  strength_scale = P.strength_scale, rows = P.rows, damping = P.damping, record = false, label = "compression first"})
demlab.meta("precompression_peak", pre.peak, "Pa")
-- unload: the platens back off at the loading speed until they carry a thousandth of the peak, then stop
local sim = spec.sim
local Vc = velocity("compression")
sim:set_wall_velocity(spec.walls.lo[a], util.axis_vec(P.dim, a, -Vc))
sim:set_wall_velocity(spec.walls.hi[a], util.axis_vec(P.dim, a, Vc))
local unload_steps = 0
while math.abs(specimen.wall_stress(spec, a)) > 1e-3 * math.abs(pre.peak) and unload_steps < 2e6 do
  sim:step(20)
  unload_steps = unload_steps + 20
end
sim:set_wall_velocity(spec.walls.lo[a], util.zero(P.dim))
sim:set_wall_velocity(spec.walls.hi[a], util.zero(P.dim))
demlab.meta("unload_steps", unload_steps, "1")
local V = velocity("tension")
demlab.meta("velocity", V, "m/s")
local res = uniaxial.load(spec, {mode = "tension", boundary = "clamps", velocity = V, stop_fraction = P.stop_fraction,
  strength_scale = P.strength_scale, rows = P.rows, damping = P.damping, record = true, snapshots = 0})
uniaxial.record_summary(res)
