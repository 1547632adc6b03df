-- demlab.specimen: a random specimen in a box of confining walls, ready for
-- dynamic compaction (§4.1, hypothesis 5 of §1.0: random positions and radii).
--
-- The specimen is a rectangle W × H (2D, loading axis y) or a square prism
-- W × W × H (3D, loading axis z), H = aspect · W. Particles are placed
-- without overlap, at random, in a box larger than the final specimen (a
-- loose packing of solid fraction `loose`); the walls on every side then
-- close in during compaction. Particles start with a frictionless copy of
-- the material (mu_compaction), softer by the factor soft_compaction (so the
-- time step is larger and wall impacts gentler), so that compaction reaches a
-- dense state cheaply; bonding switches them to the test material, and the
-- bonds are made stress-free in the compacted geometry.
local demlab = require "demlab"
local util = require "demlab.util"
local materials = require "demlab.materials"

local S = {}

S.defaults = {
  dim = 2,              -- 2 (discs) or 3 (spheres)
  material = false,     -- a material table (demlab.material()); required
  n = 400,              -- number of particles
  r_mean = 1e-3,        -- mean radius [m]
  r_ratio = 2.0,        -- r_max / r_min (uniform distribution); 1 = monodisperse
  r_sd = 0,             -- > 0: truncated normal with this standard deviation [m] instead of uniform
  aspect = 2.0,         -- H / W (a cylinder: H / D)
  shape = "prism",      -- 3D: "prism" (W x W x H) or "cylinder" (cored from the compacted prism, S.core)
  loose = 0,            -- solid fraction of the loose packing; 0: 0.45 in 2D, 0.32 in 3D
  mu_compaction = 0.0,  -- friction coefficient during compaction
  soft_compaction = 0.01, -- stiffness factor of the compaction material (a larger Δt, gentler impacts)
  seed = 1,
  thickness = 1.0,      -- disc thickness in 2D [m]
}

local names = {"x", "y", "z"}

-- The six (3D) or four (2D) walls of the box lo..hi facing into it, named
-- x-, x+, ...: {lo = {wall index per axis}, hi = {...}}.
function S.box_walls(sim, dim, lo, hi)
  local walls = {lo = {}, hi = {}}
  for a = 1, dim do
    walls.lo[a] = sim:add_wall{point = lo, normal = util.axis_vec(dim, a, 1), name = names[a] .. "-"}
    walls.hi[a] = sim:add_wall{point = hi, normal = util.axis_vec(dim, a, -1), name = names[a] .. "+"}
  end
  return walls
end

-- Returns a specimen table:
--   sim, dim, axis (loading axis, 1-based), lateral (list of lateral axes),
--   material, micro (parameters at this size), mat_test, mat_compaction
--   (material indices), walls = {lo = {...}, hi = {...}} (wall index per axis),
--   r_mean, n, seed, thickness.
function S.generate(opts)
  local o = util.options("specimen.generate", S.defaults, opts)
  assert(o.material, "specimen.generate: option 'material' is required")
  local dim = o.dim
  if dim ~= 2 and dim ~= 3 then error("specimen.generate: dim = " .. tostring(dim) .. ", expected 2 or 3", 2) end
  if o.n < 2 then error("specimen.generate: n = " .. o.n .. ", expected >= 2", 2) end
  local r_min = 2 * o.r_mean / (1 + o.r_ratio)
  local r_max = o.r_ratio * r_min
  local radii
  if o.r_sd > 0 then
    radii = demlab.sample_radii{n = o.n, min = r_min, max = r_max, mean = o.r_mean, sd = o.r_sd, seed = o.seed}
  else
    radii = demlab.sample_radii{n = o.n, min = r_min, max = r_max, seed = o.seed}
  end
  local solid, rsum = 0.0, 0.0
  for _, r in ipairs(radii) do
    solid = solid + (dim == 2 and math.pi * r * r or 4 / 3 * math.pi * r ^ 3)
    rsum = rsum + r
  end
  local loose = o.loose > 0 and o.loose or (dim == 2 and 0.45 or 0.32)
  local volume = solid / loose
  -- W^(dim-1) · aspect · W = volume
  local w = (volume / o.aspect) ^ (1 / dim)
  local h = o.aspect * w
  local lo, hi = util.zero(dim), {}
  for c = 1, dim do hi[c] = (c == dim) and h or w end
  local positions = demlab.place_random{box = {lo = lo, hi = hi}, radii = radii, seed = o.seed + 7919}

  local sim = demlab.simulation{dim = dim, thickness = o.thickness}
  local r_mean = rsum / #radii
  local micro = materials.micro(o.material, dim, r_mean)
  local mat_test = materials.add(sim, o.material, micro)
  -- The compaction stiffness comes from the macro target E, not from the
  -- micro parameters, so that the packing of a given seed is the same for
  -- every micro parameter set tried on it (a calibration then compares
  -- parameters on one specimen, not on a new one each time): K ≈ E (2D,
  -- per unit thickness) or E R̄ (3D), times soft_compaction.
  -- The law's schema says which stiffnesses soften, and by what share.
  local law = demlab.law(o.material.law)
  local roles = law.roles
  local soft = {}
  if roles.friction and micro[roles.friction] ~= nil then soft[roles.friction] = o.mu_compaction end
  local E = o.material.macro and o.material.macro.E
  local k_soft = E and E > 0 and roles.normal_stiffness
    and (dim == 3 and E * r_mean or E) * o.soft_compaction or nil
  for _, p in ipairs(law.params) do
    local v = micro[p.name]
    if p.soft and v then soft[p.name] = k_soft and p.soft * k_soft or v * o.soft_compaction end
  end
  -- Compaction makes no bonds, so a moment spring would only shorten its
  -- time step and change the packing: the copy has none. Nor do the bond
  -- strengths act: the copy holds 1 for each, so that one packing file
  -- (lab.prepare's packing_cache) serves every strength tried on the seed.
  if roles.moment_stiffness and micro[roles.moment_stiffness] then soft[roles.moment_stiffness] = 0 end
  for _, role in ipairs{"tensile_strength", "shear_strength", "moment_strength"} do
    if roles[role] and micro[roles[role]] then soft[roles[role]] = 1 end
  end
  local mat_compaction = materials.add(sim, o.material, micro, o.material.name .. "#compaction", soft)
  sim:add_particles{positions = positions, radii = radii, material = mat_compaction}

  local walls = S.box_walls(sim, dim, lo, hi)
  local lateral = {}
  for a = 1, dim - 1 do lateral[a] = a end
  local spec = {
    sim = sim, dim = dim, axis = dim, lateral = lateral, material = o.material, micro = micro,
    mat_test = mat_test, mat_compaction = mat_compaction, walls = walls, r_mean = r_mean,
    n = #radii, seed = o.seed, thickness = o.thickness, solid = solid, soft_compaction = o.soft_compaction,
    knc_compaction = roles.normal_stiffness and soft[roles.normal_stiffness], shape = o.shape,
  }
  if o.shape ~= "prism" and o.shape ~= "cylinder" and o.shape ~= "disc" then
    error("specimen.generate: shape = '" .. tostring(o.shape) .. "', expected 'prism', 'cylinder' or 'disc'", 2)
  end
  if o.shape == "cylinder" and dim ~= 3 then error("specimen.generate: shape 'cylinder' is 3D only", 2) end
  if o.shape == "disc" and dim ~= 2 then error("specimen.generate: shape 'disc' is 2D only", 2) end
  util.say("specimen", "%dD, %d particles, radii %s .. %s (mean %s), loose box %s x %s%s",
    dim, #radii, util.si(r_min, "m"), util.si(r_max, "m"), util.si(r_mean, "m"), util.si(w, "m"),
    dim == 3 and (util.si(w, "m") .. " x ") or "", util.si(h, "m"))
  return spec
end

-- The box spanned by the walls: lo, hi (tables of dim numbers).
function S.wall_box(spec)
  local lo, hi = {}, {}
  for a = 1, spec.dim do
    lo[a] = spec.sim:wall(spec.walls.lo[a]).point[a]
    hi[a] = spec.sim:wall(spec.walls.hi[a]).point[a]
  end
  return lo, hi
end

-- The face of the wall box lo..hi normal to axis a [m²] (2D: × thickness).
function S.wall_face(spec, a, lo, hi)
  local area = spec.dim == 2 and spec.thickness or 1.0
  for b = 1, spec.dim do if b ~= a then area = area * (hi[b] - lo[b]) end end
  return area
end

-- Mean compressive stress on the two walls of axis a [Pa], positive in
-- compression; area: the loaded area (nil: the wall box's face).
function S.wall_stress(spec, a, area)
  local sim = spec.sim
  area = area or S.wall_face(spec, a, S.wall_box(spec))
  local f_lo = sim:wall_force(spec.walls.lo[a])[a]   -- particles push the lower wall towards -a
  local f_hi = sim:wall_force(spec.walls.hi[a])[a]
  return 0.5 * (f_hi - f_lo) / area
end

-- A cylinder specimen is cored from the compacted prism, as a lab core is
-- drilled from a block: the particles whose centres lie outside the
-- cylinder inscribed in the packing's lateral extent (axis along z,
-- through the centre of the packing) are removed, the rest keep the
-- compacted state (lab.prepare cores after bonding). A 2D disc is cut the
-- same way from the rectangle: the circle inscribed in its x-y extent. Sets
-- spec.core = {center = {x, y}, radius = R} and returns {removed, kept,
-- radius}. No-op for a prism.
function S.core(spec)
  if spec.shape ~= "cylinder" and spec.shape ~= "disc" then return nil end
  local sim = spec.sim
  local lo, hi = sim:bounds()
  local cx, cy = 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])
  local R = 0.5 * math.min(hi[1] - lo[1], hi[2] - lo[2])
  local outside = sim:select(function(x) return (x[1] - cx) ^ 2 + (x[2] - cy) ^ 2 > R * R end)
  local n0 = sim:count()
  sim:remove_particles(outside)
  spec.core = {center = {cx, cy}, radius = R}
  spec.n = sim:count()
  util.say("specimen", "%s: diameter %s, %d of %d particles kept",
    spec.shape == "disc" and "disc cut from the rectangle" or "cylinder cored from the prism", util.si(2 * R, "m"),
    spec.n, n0)
  demlab.meta("core_radius", R)
  return {removed = #outside, kept = spec.n, radius = R}
end

-- The specimen's cross section normal to the loading axis [m²] (2D: width ×
-- thickness), from the particles' extent or the cored radius.
function S.cross_section(spec)
  if spec.core then return math.pi * spec.core.radius ^ 2 end
  local lo, hi = spec.sim:bounds()
  local area = spec.dim == 2 and spec.thickness or 1.0
  for _, l in ipairs(spec.lateral) do area = area * (hi[l] - lo[l]) end
  return area
end

-- Porosity of the box spanned by the walls.
function S.porosity(spec)
  local lo, hi = S.wall_box(spec)
  return spec.sim:porosity(lo, hi)
end

return S
