-- demlab.servo: a pair of opposite walls servo-controlled to hold a normal
-- stress, as PFC's servo: each wall moves inward at
-- v = gain · (p − σ) A / (k N_c Δt), limited to |v| ≤ v_max, where σ is the
-- stress on that pair of walls, A the wall area, N_c the particles touching
-- the wall and k the contact stiffness: k N_c / A is the stress the wall gains
-- per metre of travel if only its own contacts deformed, so gain < 1 keeps
-- the control loop stable; with no contact the wall moves at v_max. Used by
-- dynamic compaction (demlab.compaction) and by the confinement of triaxial
-- tests (demlab.uniaxial with confinement > 0).
local util = require "demlab.util"
local specimen = require "demlab.specimen"

local S = {}

-- Sets the velocities of the walls of axis a from the stress they hold now.
-- lo, hi: specimen.wall_box(spec); area: the walls' loaded area (nil: the
-- wall box's face). Returns σ, the compressive stress on the pair [Pa].
function S.axis(spec, a, p, k, gain, v_max, lo, hi, area)
  local sim, dim = spec.sim, spec.dim
  area = area or specimen.wall_face(spec, a, lo, hi)
  local sigma = specimen.wall_stress(spec, a, area)
  local nc = math.max(sim:wall(spec.walls.lo[a]).contacts, sim:wall(spec.walls.hi[a]).contacts)
  -- the error is clamped to ±p: easing off from a higher stress moves the
  -- walls out no faster than closing in moves them in (no overshoot)
  local err = util.clamp(p - sigma, -p, p)
  local v = nc == 0 and v_max or util.clamp(gain * err * area / (k * nc * sim:time_step()), -v_max, v_max)
  sim:set_wall_velocity(spec.walls.lo[a], util.axis_vec(dim, a, v))
  sim:set_wall_velocity(spec.walls.hi[a], util.axis_vec(dim, a, -v))
  return sigma
end

-- The servo of a pair of walls that confine a bonded, elastic body while it
-- is loaded along another axis. Its stress responds to the walls' travel u
-- (each) through the whole body, dσ = M · 2u / W (W the distance between the
-- walls, M its modulus), not through the walls' own contacts alone, which are
-- tens of times stiffer (S.axis would creep). Updated every `every` steps
-- (about one wave transit of W, so that the body has answered the last move):
-- with u̇ = (p − σ) W / (2 M · every · Δt), the speed that would close the
-- error by the next update, the walls move at v = v_ff + gain · u̇ + I,
-- I ← I + gain/5 · u̇. v_ff is the speed at which the body widens when σ
-- stays at p (ν ε̇_axial W/2 for an elastic body): feedback alone trails a
-- steadily rising load by rate/gain (10 % of σ3 in a 2D biaxial test); the
-- integral I learns what v_ff misses (ν off its estimate, dilatancy).
-- `state` (a table kept by the caller) holds I per axis. Returns σ.
function S.axis_body(spec, a, p, modulus, gain, every, v_max, lo, hi, state, v_ff)
  local sim, dim = spec.sim, spec.dim
  local sigma = specimen.wall_stress(spec, a)
  local width = hi[a] - lo[a]
  local u = (p - sigma) * width / (2 * modulus * every * sim:time_step())
  state[a] = util.clamp((state[a] or 0) + gain / 5 * u, -v_max, v_max)
  local v = util.clamp((v_ff or 0) + gain * u + state[a], -v_max, v_max)
  sim:set_wall_velocity(spec.walls.lo[a], util.axis_vec(dim, a, v))
  sim:set_wall_velocity(spec.walls.hi[a], util.axis_vec(dim, a, -v))
  return sigma, v
end

-- The fast part of a confining servo, run every step between two updates
-- of axis_body (whose wall speed is v_body): bonds breaking next to a wall
-- push its particles out within a few steps, faster than the body-level
-- servo, which waits a wave transit for the body to answer, can follow (the
-- lateral stress then ran 1.5 % off σ3 at the median before the peak, and
-- its mean over a transit nearly as far: a lag, not wave noise). The walls
-- move with the particles touching them (the mean of their speed along the
-- normal, sim:wall().contact_speed: their overlaps, and so their forces,
-- stay as they are) plus gain (p − σ) A / (k N_c Δt), the speed that closes
-- the fraction `gain` of the error through the walls' own contact stiffness
-- k N_c / A in one step (PFC's servo). Following the contacts, not v_body,
-- is what answers a burst in the step it starts: v_body alone left single
-- readings 4 % off σ3 (2D, 400 discs). The body behind the contacts is
-- softer, so gain ≤ 1 never overshoots. With no contact the walls move at
-- v_body. area: the walls' face. Returns σ.
function S.axis_contacts(spec, a, p, k, gain, v_body, v_max, area)
  local sim, dim = spec.sim, spec.dim
  local sigma = specimen.wall_stress(spec, a, area)
  local nc = math.max(sim:wall(spec.walls.lo[a]).contacts, sim:wall(spec.walls.hi[a]).contacts)
  local fast = nc == 0 and 0 or gain * (p - sigma) * area / (k * nc * sim:time_step())
  local follow = 0.5 * (sim:wall(spec.walls.lo[a]).contact_speed + sim:wall(spec.walls.hi[a]).contact_speed)
  local v = util.clamp((nc == 0 and v_body or follow) + fast, -v_max, v_max)
  sim:set_wall_velocity(spec.walls.lo[a], util.axis_vec(dim, a, v))
  sim:set_wall_velocity(spec.walls.hi[a], util.axis_vec(dim, a, -v))
  return sigma
end

-- Every wall pair servo-controlled to p until each holds it within
-- o.tolerance and the unbalanced-force ratio is below o.unbalanced, or
-- o.max_steps (o: gain, step_limit (wall travel per step in mean radii),
-- tolerance, unbalanced, every, max_steps). k: the contact stiffness [N/m].
-- Returns the steps taken and "converged" or "max_steps".
function S.converge(spec, p, k, o, label)
  local sim, dim = spec.sim, spec.dim
  local dt = sim:time_step()
  local v_max = o.step_limit * spec.r_mean / dt
  local taken, reason = 0, "max_steps"
  local sigma = {}
  while taken < o.max_steps do
    sim:step(o.every)
    taken = taken + o.every
    local ok = true
    local lo, hi = specimen.wall_box(spec)
    for a = 1, dim do
      sigma[a] = S.axis(spec, a, p, k, o.gain, v_max, lo, hi)
      ok = ok and math.abs(sigma[a] - p) <= o.tolerance * p
    end
    local unb = sim:stats().unbalanced_ratio
    if taken % (20 * o.every) == 0 then
      demlab.progress(-1, string.format("%s: σ = %s (target %s), unbalanced %.2g",
        label, util.si(sigma[dim], "Pa"), util.si(p, "Pa"), unb))
    end
    if ok and unb < o.unbalanced then reason = "converged"; break end
  end
  local axes = {}
  for a = 1, dim do axes[a] = a end
  S.stop(spec, axes)
  return taken, reason
end

-- Stops the walls of the given axes.
function S.stop(spec, axes)
  for _, a in ipairs(axes) do
    spec.sim:set_wall_velocity(spec.walls.lo[a], util.zero(spec.dim))
    spec.sim:set_wall_velocity(spec.walls.hi[a], util.zero(spec.dim))
  end
end

return S
