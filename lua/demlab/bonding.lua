-- demlab.bonding: switch the compacted specimen to the test material, check
-- the bonding gaps against the bounds of §4.4, bond, and release the walls.
--
-- Gap checks (§4.4), with d = r_i + r_j (the mean diameter 2R̄ for the
-- verdict, as the monograph simplifies; per-pair counts are reported too):
--   tension      ε_el,t d < Gap_t ≤ ε_t,max d, where ε_el,t d = R_n / K_nt is
--                the elastic elongation of a contact at failure and ε_t,max
--                the tensile strain at rupture (default: strain_factor · σt/E_t);
--   compression  ε_el,c d < Gap_c < d, with ε_el,c = σc / E (the elastic strain
--                at the compressive peak);
--   shear        Gap_s = R_T / K_T, which must stay below Gap_c so that a
--                compressed contact slides (fails in shear) before the two
--                particles interpenetrate beyond the compression bound.
-- Gap_t is the bonding tolerance (pairs with d_ij − r_i − r_j ≤ Gap_t are
-- bonded); Gap_c the largest overlap accepted at bonding and during loading.
-- Bonded pairs deeper than Gap_c at bonding are a violation; during loading
-- the loading module flags overlaps beyond Gap_c.
local util = require "demlab.util"
local materials = require "demlab.materials"

local B = {}

B.defaults = {
  gap_t = -1,          -- bonding (tension) gap tolerance [m]; < 0: 3/4 of eps_t,max d (see B.bounds)
  gap_c = -1,          -- compression gap bound [m]; < 0: 5 % of the mean diameter
  eps_t_max = -1,      -- tensile strain at rupture; < 0: strain_factor · σt / E_t
  strain_factor = 2.0, -- ε_t,max / (σt/E_t): allowance for the post-linear part (Fig. 18)
  strict = true,       -- a violated bound is an error (false: reported only)
  release = true,      -- move the walls back to touch the specimen after bonding
  fraction = 1,        -- the share of the pairs within Gap_t that are bonded, drawn per pair by the seed
}

-- The bounds of §4.4 for the specimen's micro parameters and macro targets.
function B.bounds(spec, o)
  o = util.options("bonding.bounds", B.defaults, o)
  local macro = spec.material.macro
  local roles = materials.roles(spec.material)
  -- A law without a tension stiffness is as stiff in tension as in
  -- compression; one without a tangential spring has no shear bound.
  local function micro(role, fallback)
    local v = roles[role] and spec.micro[roles[role]]
    if v == nil then v = fallback end
    if v == nil then
      error(string.format("bonding: the gap checks of §4.4 need the law's %s parameter; law '%s' has none",
        role, spec.material.law), 3)
    end
    return v
  end
  local kn = micro("normal_stiffness")
  local m = {rn = micro("tensile_strength"), knt = micro("tension_stiffness", kn), rt = micro("shear_strength", 0),
    kt = micro("shear_stiffness", 0)}
  local d = 2 * spec.r_mean
  local b = {}
  b.d = d
  b.elastic_t = m.rn / m.knt                     -- ε_el,t d [m]
  b.eps_t_max = o.eps_t_max > 0 and o.eps_t_max or o.strain_factor * macro.sigma_t / macro.E_tension
  b.upper_t = b.eps_t_max * d                    -- ε_t,max d [m]
  b.eps_c_el = macro.sigma_c / macro.E
  b.lower_c = b.eps_c_el * d                     -- ε_el,c d [m]
  b.upper_c = d
  -- R_T / K_T [m]; without a tangential spring no shear force builds up, and no bound applies
  b.gap_s = m.kt > 0 and m.rt / m.kt or nil
  -- The automatic Gap_t depends on the macro targets only (3/4 of the upper
  -- bound), so that the bonds made on a seed's packing are the same for every
  -- micro parameter set; the middle of the bounds only if R_n/K_nt is above it.
  local auto = 0.75 * b.upper_t
  if not (auto > b.elastic_t) then auto = 0.5 * (b.elastic_t + b.upper_t) end
  b.gap_t = o.gap_t >= 0 and o.gap_t or auto
  b.gap_c = o.gap_c >= 0 and o.gap_c or 0.05 * d
  return b
end

-- Runs the gap checks on the pairs that bonding at Gap_t would bond. Returns
-- a report: the bounds, the gaps of those pairs (min, max, mean, count), the
-- violations (list of messages) and ok.
function B.check(spec, opts)
  local o = util.options("bonding.check", B.defaults, opts)
  local b = B.bounds(spec, o)
  local sim = spec.sim
  local pairs_ = sim:pair_gaps{max_gap = b.gap_t}
  local g_min, g_max, g_sum = math.huge, -math.huge, 0.0
  local deep, over_t = 0, 0
  for k = 1, pairs_.n do
    local g, d = pairs_.gap[k], pairs_.sum_r[k]
    g_min, g_max, g_sum = math.min(g_min, g), math.max(g_max, g), g_sum + g
    if -g > b.gap_c then deep = deep + 1 end
    if b.gap_t > b.eps_t_max * d then over_t = over_t + 1 end
  end
  local v = {}
  local function violate(fmt, ...) v[#v + 1] = string.format(fmt, ...) end
  if not (b.gap_t > b.elastic_t) then
    violate("tension: Gap_t = %.4g m is not above the elastic limit R_n/K_nt = %.4g m (eps_el,t (r_i+r_j) < Gap_t)",
      b.gap_t, b.elastic_t)
  end
  if not (b.gap_t <= b.upper_t) then
    violate("tension: Gap_t = %.4g m exceeds eps_t,max (r_i+r_j) = %.4g x %.4g m = %.4g m (Gap_t <= eps_t,max (r_i+r_j))",
      b.gap_t, b.eps_t_max, b.d, b.upper_t)
  end
  if not (b.gap_c > b.lower_c and b.gap_c < b.upper_c) then
    violate("compression: Gap_c = %.4g m outside (eps_el,c (r_i+r_j), r_i+r_j) = (%.4g, %.4g) m", b.gap_c, b.lower_c,
      b.upper_c)
  end
  if b.gap_s and not (b.gap_s < b.gap_c) then
    violate("shear: Gap_s = R_T/K_T = %.4g m is not below Gap_c = %.4g m (a compressed bond would not fail in shear " ..
      "before the particles interpenetrate beyond the compression bound)", b.gap_s, b.gap_c)
  end
  if deep > 0 then
    violate("compression: %d of the pairs to bond overlap more than Gap_c = %.4g m (deepest %.4g m)", deep, b.gap_c, -g_min)
  end
  local report = {
    bounds = b, pairs = pairs_.n, gap_min = pairs_.n > 0 and g_min or 0, gap_max = pairs_.n > 0 and g_max or 0,
    gap_mean = pairs_.n > 0 and g_sum / pairs_.n or 0, pairs_over_own_tension_bound = over_t,
    violations = v, ok = #v == 0,
  }
  util.say("gap check", "tension  R_n/K_nt = %.4g m < Gap_t = %.4g m <= eps_t,max d = %.4g m", b.elastic_t, b.gap_t, b.upper_t)
  util.say("gap check", "compress eps_el,c d = %.4g m < Gap_c = %.4g m < d = %.4g m", b.lower_c, b.gap_c, b.upper_c)
  if b.gap_s then
    util.say("gap check", "shear    Gap_s = R_T/K_T = %.4g m (< Gap_c)", b.gap_s)
  else
    util.say("gap check", "shear    K_T = 0: no tangential spring, no shear bound")
  end
  util.say("gap check", "%d pairs to bond, gaps %.4g .. %.4g m (mean %.4g m); %d pairs above their own tension bound",
    report.pairs, report.gap_min, report.gap_max, report.gap_mean, over_t)
  for _, msg in ipairs(v) do util.say("gap check", "VIOLATION %s", msg) end
  for k, x in pairs{gap_t = b.gap_t, gap_c = b.gap_c, gap_s = b.gap_s, gap_elastic_t = b.elastic_t,
    gap_upper_t = b.upper_t, gap_lower_c = b.lower_c, gap_eps_t_max = b.eps_t_max} do
    demlab.meta(k, x)
  end
  demlab.meta("gap_check_ok", report.ok)
  demlab.meta("gap_check_violations", #v)
  if #v > 0 then demlab.meta("gap_check", table.concat(v, "; ")) end
  return report
end

-- The share of the pairs to bond: a number in (0, 1]; an error naming it otherwise.
function B.check_fraction(f, level)
  if not (type(f) == "number" and f > 0 and f <= 1) then
    error(string.format("bond_fraction = %s, expected a number in (0, 1] (the share of the pairs bonded)",
      tostring(f)), level or 2)
  end
end

-- Switches to the test material, checks the gaps, bonds at Gap_t and
-- (release) moves every wall back to touch the specimen, so the bonded
-- specimen starts free of stress. Returns the gap-check report with
-- bonds (made) and bond_coordination (2 · bonds / N).
function B.bond(spec, opts)
  local o = util.options("bonding.bond", B.defaults, opts)
  B.check_fraction(o.fraction, 3)
  local sim = spec.sim
  sim:set_particle_material("all", spec.mat_test)
  sim:rebuild_contacts()
  local report = B.check(spec, o)
  if not report.ok and o.strict then
    error("gap check failed (§4.4): " .. table.concat(report.violations, "; "), 2)
  end
  local made = sim:create_bonds(report.bounds.gap_t, o.fraction, demlab.seed())
  report.bonds = made
  report.bond_coordination = 2 * made / sim:count()
  local roles = materials.roles(spec.material)
  local range = roles.bonding_range and spec.micro[roles.bonding_range]
  if range and range > 1 then
    -- the law bonds farther on its own: beyond the §4.4 tension bound by design
    util.say("bonding", "%d bonds at Gap_t = %.4g m or within %.4g (r_i + r_j), the law's interaction range " ..
      "(bond coordination %.3f)", made, report.bounds.gap_t, range, report.bond_coordination)
  else
    util.say("bonding", "%d bonds at Gap_t = %.4g m (bond coordination %.3f)", made, report.bounds.gap_t,
      report.bond_coordination)
  end
  if o.fraction < 1 then
    util.say("bonding", "a fraction %.4g of the pairs bonded (drawn by pair and seed); the others are plain contacts",
      o.fraction)
  end
  B.warn_overlap(spec, report)
  demlab.meta("bond_fraction", o.fraction)
  demlab.meta("bonds_created", made, "1")
  demlab.meta("bond_coordination", report.bond_coordination)
  if o.release then B.release_walls(spec) end
  spec.gap = report.bounds
  return report
end

-- Bonds are stress-free at their overlap, but with the monograph's law a
-- bond that breaks while its pair still overlaps hands that overlap to the
-- unbonded contact at once: K_nc × overlap pushes the pair apart. Warns when
-- that push exceeds R_n, the force that breaks a bond (an imported packing
-- can hold ten times that).
function B.warn_overlap(spec, report)
  local roles = materials.roles(spec.material)
  local knc = roles.normal_stiffness and spec.micro[roles.normal_stiffness]
  local rn = roles.tensile_strength and spec.micro[roles.tensile_strength]
  local deepest = -math.min(report.gap_min or 0, 0)
  if not (knc and rn and rn > 0 and deepest > 0) then return end
  local ratio = knc * deepest / rn
  if ratio > 1 then
    util.say("bonding", "WARNING: bonded pairs overlap up to %.4g m; a bond breaking there pushes its pair apart " ..
      "with K_nc x overlap = %.3g R_n at once (docs/contact-laws.md: the law can keep the bonding reference instead)",
      deepest, ratio)
  end
end

-- Moves every wall to touch the outermost particle surface (no overlap).
function B.release_walls(spec)
  local sim = spec.sim
  local lo, hi = sim:bounds()
  for a = 1, spec.dim do
    local pl = sim:wall(spec.walls.lo[a]).point
    local ph = sim:wall(spec.walls.hi[a]).point
    pl[a], ph[a] = lo[a], hi[a]
    sim:set_wall_position(spec.walls.lo[a], pl)
    sim:set_wall_position(spec.walls.hi[a], ph)
  end
end

return B
