-- A protocol that drives the engine itself, outside the protocol library
-- (tests/checkpoint/restart_test.cpp): particles settle under gravity in a
-- box, a piston wall comes down in its own stepping loop with a row every
-- 300 steps, run_until with a predicate, sim:select with a function,
-- snapshots, and a second simulation created half way. A restart must
-- continue it exactly.
local P = demlab.params{n = 90, steps = 60000}
local function box(dim_n, seed)
  local sim = demlab.simulation{dim = 2}
  local m = sim:add_material{name = "grain", density = 2500, law = "cimne_bonded",
    params = {knc = 1e8, knt = 1e8, kt = 3e7, rn = 1e3, rt = 1e3, mu = 0.4, xi = 0.05}}
  local radii = demlab.sample_radii{n = dim_n, min = 8e-4, max = 1.2e-3, seed = seed}
  local pos = demlab.place_random{box = {lo = {0, 0}, hi = {0.03, 0.04}}, radii = radii, seed = seed + 1}
  sim:add_particles{positions = pos, radii = radii, material = m}
  sim:add_wall{point = {0, 0}, normal = {0, 1}, name = "floor"}
  sim:add_wall{point = {0, 0}, normal = {1, 0}}
  sim:add_wall{point = {0.03, 0}, normal = {-1, 0}}
  local piston = sim:add_wall{point = {0, 0.04}, normal = {0, -1}, name = "piston"}
  sim:set_gravity{0, -9.81}
  sim:set_damping{kind = "local", alpha = 0.3}
  return sim, piston
end

local sim, piston = box(P.n, demlab.seed())
local settled, why = sim:run_until{every = 200, max_steps = 6000, predicate = function(s)
  return s:stats().ke_ratio < 1e-6 end}
print("settled", settled, why)
local top = sim:select(function(x, r) return x[2] > 0.01 end)
demlab.meta("top_particles", #top)
sim:snapshot()
sim:set_wall_velocity(piston, {0, -0.02})
local sum = 0
local second
for k = 1, P.steps // 300 do
  sim:step(300)
  local f = sim:wall_force(piston)
  sum = sum + f[2]
  demlab.record{time = sim:time(), stress_axial = f[2], strain_axial = sim:wall(piston).point[2],
    contacts = sim:stats().contacts, rebuilds = sim:stats().rebuilds}
  if k == 40 then
    second = box(30, demlab.seed() + 5)
    second:step(2000)
  end
  if second and k % 10 == 0 then second:step(500) end
end
sim:snapshot()
demlab.meta("force_sum", sum)
demlab.meta("second_steps", second:steps())
demlab.meta("second_ke", second:energy().kinetic)
print(tostring(sim), demlab.steps_taken())
