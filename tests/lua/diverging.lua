-- A protocol that fixes its time step (forced, as a protocol tuned for one
-- material may) and is given a stiffness typo: --set knc=1e16 instead of
-- 1e10 puts Δt 1000 times above critical. The run must stop at the first
-- non-finite value, naming the step and the particle, exit non-zero and
-- leave a run file marked incomplete (tests/lua/CMakeLists.txt).
-- catch = true: the protocol swallows the error (pcall) and goes on; the run must still not end complete.
local P = demlab.params{knc = 1e10, knc_nominal = 1e10, steps = 100000, record_every = 10, catch = false}
local sim = demlab.simulation{dim = 2}
local r = 1e-3
local mat = sim:add_material{name = "rock", density = 2650, law = "cimne_bonded",
  params = {knc = P.knc, knt = P.knc, kt = 0.3 * P.knc, rn = 1e300, rt = 1e300, mu = 0.5, xi = 0.05}}
local base = {}
for j = 0, 3 do
  for i = 0, 3 do
    local k = sim:add_particle({2 * r * i, 2 * r * j}, r, mat)
    if j == 0 then base[#base + 1] = k end
  end
end
sim:add_group("base", base)
sim:create_bonds(1e-9)
sim:set_velocity(15, {1e-3, 0})
-- Δt chosen for the intended stiffness: 0.2 of its critical step (Δt_crit ∝ 1/√K).
local dt = 0.2 * sim:critical_time_step() * math.sqrt(P.knc / P.knc_nominal)
sim:set_time_step(dt, true)
demlab.meta("dt", dt)
for s = 1, P.steps // P.record_every do
  if P.catch then pcall(sim.step, sim, P.record_every) else sim:step(P.record_every) end
  local p = sim:particle(15)
  demlab.record{time = sim:time(), x15 = p.x[1]}
end
print("finished " .. sim:steps() .. " steps")
