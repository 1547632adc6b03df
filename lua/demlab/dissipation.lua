-- demlab.dissipation: let the kinetic energy of compaction die out before
-- bonding (§4.1): step with the walls at rest until the kinetic-energy ratio
-- E_kin / E_elastic and the unbalanced-force ratio (mean |ΣF| on free
-- particles / mean contact force) are both below their thresholds.
-- Damping is viscous here (F = −α m u̇, α = decay / Δt): local damping acts
-- only where there is force, and would leave rattlers moving for ever.
local util = require "demlab.util"

local Dm = {}

Dm.defaults = {
  ke_ratio = 1e-3,     -- E_kinetic / E_elastic below this
  unbalanced = 5e-3,   -- unbalanced-force ratio below this
  every = 100,         -- steps between checks
  max_steps = 20000,
  decay = 0.05,        -- viscous damping α Δt: velocities decay by this fraction per step when free
}

function Dm.dissipate(spec, opts)
  local o = util.options("dissipation.dissipate", Dm.defaults, opts)
  local sim = spec.sim
  sim:set_damping{kind = "viscous", alpha = o.decay / sim:time_step()}
  local taken, reason = sim:run_until{every = o.every, max_steps = o.max_steps,
    ke_ratio = o.ke_ratio, unbalanced = o.unbalanced}
  local st = sim:stats()
  local report = {steps = taken, reason = reason, ke_ratio = st.ke_ratio, unbalanced = st.unbalanced_ratio,
    ke_limit = o.ke_ratio, unbalanced_limit = o.unbalanced}
  Dm.record(report)
  return report
end

-- Prints and records a dissipation report (also one loaded with a prepared packing, lab.prepare).
function Dm.record(r)
  util.say("dissipation", "%s after %d steps: E_kin/E_el = %.3g (< %.3g), unbalanced = %.3g (< %.3g)",
    r.reason == "criteria" and "done" or "stopped at max_steps", r.steps, r.ke_ratio, r.ke_limit,
    r.unbalanced, r.unbalanced_limit)
  demlab.meta("dissipation_steps", r.steps)
  demlab.meta("dissipation_ke_ratio", r.ke_ratio)
  demlab.meta("dissipation_unbalanced", r.unbalanced)
end

return Dm
