-- demlab.lab: the whole uniaxial test of a lab protocol in one call:
-- specimen → dynamic compaction → dissipation → bonding with the gap checks →
-- quasi-static velocity → strain-controlled loading → quasi-static
-- certificate (and the optional rerun at V/2). tests_lab/*.lua are thin
-- wrappers around lab.uniaxial.
local util = require "demlab.util"
local specimen = require "demlab.specimen"
local compaction = require "demlab.compaction"
local dissipation = require "demlab.dissipation"
local bonding = require "demlab.bonding"
local quasistatic = require "demlab.quasistatic"
local uniaxial = require "demlab.uniaxial"
local materials = require "demlab.materials"
local brazilian = require "demlab.brazilian"
local density = require "demlab.density"

local lab = {}

-- The parameters a lab protocol declares (demlab.params(lab.parameters{...}))
-- with their defaults; every one can be set with --set name=value.
function lab.parameters(overrides)
  local p = {
    material = "",          -- material name or file; "": --material, else the embedded default
    dim = 2,
    test = "compression",   -- or "tension"
    n = 400,                -- particles
    r_mean = 1e-3,          -- mean radius [m]
    r_ratio = 2.0,          -- r_max / r_min
    aspect = 2.0,           -- height / width
    shape = "prism",        -- 3D: "prism" or "cylinder" (cored from the compacted prism)
    kappa = 0.005,          -- κ of eq. 67–68
    boundary = "",          -- platens: "walls" | "clamps" | "sliding" | "" (walls for compression, clamps for
                            -- tension; docs/protocol-library.md)
    platen_friction = -1,   -- walls (and the Brazilian platens): their contacts' friction; < 0: the law's mu
    stop_fraction = 0.5,
    strain_limit = 0,       -- 0: 8 σ/E of the targets
    strength_scale = 1,     -- the specimen's expected strengths over the material's targets: the loading
                            -- (velocity, record interval, strain limit) and the final compaction pressure
                            -- follow σ × strength_scale; the bonding gap does not (a sweep over R_n sets it)
    rows = 200,
    damping = 0.7,          -- local damping during loading
    gap_t = -1,             -- bonding gap tolerance [m]; < 0: automatic (middle of the §4.4 tension bounds)
    gap_c = -1,             -- compression gap bound [m]; < 0: 5 % of the mean diameter
    gap_strict = true,      -- a violated gap bound stops the run
    bond_fraction = 1,      -- the share of the pairs within Gap_t bonded (drawn per pair by the seed): fewer
                            -- bonds than contacts, for experiments (docs/seed-comparison.md)
    qs_unbalanced = 0.05,   -- certificate threshold on the mean unbalanced-force ratio
    rerun_half = false,     -- rerun the loading at V/2 and compare the peaks
    qs_tolerance = 0.05,    -- allowed relative peak difference of the V/2 rerun
    snapshots = 0,          -- particle snapshots spread over the loading, plus the start and the end;
                            -- 0: the start, the peak and the end (all written as VTK with --vtk); -1: none
    particle_density = "grain", -- §3.3: "grain" (the material's density), "bulk" (scaled by 1/(1-n): the
                            -- specimen weighs the material's density x its volume) or "micro" (per particle,
                            -- over a control volume); demlab.density, docs/protocol-library.md
    density_shell = 2.0,    -- micro: the control volume's reach beyond each particle [mean radii]
    packing_cache = "",     -- a folder: the compacted, dissipated packing of this seed is loaded from it when it
                            -- was made from the same inputs, else made and kept there ("": none; calibrate and
                            -- sweep give their own; docs/protocol-library.md)
  }
  for k, v in pairs(overrides or {}) do p[k] = v end
  return p
end

-- What makes a packing besides the materials and the radii, which the
-- engine checks itself (lua/bind_packing.cpp): the inputs of generate,
-- compact and dissipate that are not their defaults.
local function packing_key(P, spec)
  return string.format("lab.prepare dim=%d n=%d r_mean=%.17g r_ratio=%.17g aspect=%.17g seed=%d sigma_t=%.17g "
    .. "strength_scale=%.17g", P.dim, P.n, P.r_mean, P.r_ratio, P.aspect, spec.seed, spec.material.macro.sigma_t or 0,
    P.strength_scale or 1)
end

-- Compaction and dissipation, or their result loaded from P.packing_cache:
-- a calibration's iterations and a sweep's samples on one seed differ in
-- the test material only, and compacting is most of a virtual test's time.
-- A loaded packing steps on exactly as the one made here would, so the run
-- file is the same either way but for the packing text saying which.
local function packed(P, spec)
  local cache = P.packing_cache or ""
  if cache ~= "" then
    local key = packing_key(P, spec)
    local got, path, why = spec.sim:load_packing{dir = cache, key = key}
    if got then
      util.say("packing", "loaded %s", path)
      local comp, diss = {}, {}
      for k, v in pairs(got) do
        local stage, name = k:match("^(%a+)%.(.+)$")
        if stage == "compaction" then comp[name] = v elseif stage == "dissipation" then diss[name] = v end
      end
      compaction.record(comp)
      dissipation.record(diss)
      demlab.set_attr("packing", "loaded " .. path)
      return comp, diss
    end
    util.say("packing", "%s: %s; making it", path, why)
  end
  local comp = compaction.compact(spec, {strength_scale = P.strength_scale})
  local diss = dissipation.dissipate(spec)
  if cache ~= "" then
    local report = {}
    for k, v in pairs(comp) do report["compaction." .. k] = v end
    for k, v in pairs(diss) do report["dissipation." .. k] = v end
    local path = spec.sim:save_packing{dir = cache, key = packing_key(P, spec), report = report}
    demlab.set_attr("packing", "made " .. path)
  end
  return comp, diss
end

-- Specimen, compaction, dissipation and bonding. Returns the spec and the reports.
function lab.prepare(P, mat)
  bonding.check_fraction(P.bond_fraction or 1, 2)  -- before the compaction, not after it
  local spec = specimen.generate{dim = P.dim, material = mat, n = P.n, r_mean = P.r_mean, r_ratio = P.r_ratio,
    aspect = P.aspect, shape = P.shape, seed = demlab.seed()}
  local comp, diss = packed(P, spec)
  local gap = bonding.bond(spec, {gap_t = P.gap_t, gap_c = P.gap_c, strict = P.gap_strict, fraction = P.bond_fraction})
  -- a cylinder is cored from the bonded prism, as a core is drilled from cemented rock
  -- (cored unbonded, the frictionless packing would slump), then settled again
  local core = specimen.core(spec)
  if core then
    diss = dissipation.dissipate(spec)
    bonding.release_walls(spec)
  end
  local dens = density.apply(spec, {mode = P.particle_density or "grain", shell = P.density_shell or 2.0})
  return spec, {compaction = comp, dissipation = diss, gap = gap, core = core, density = dens}
end

local function load(spec, P, V, record, label, duration)
  return uniaxial.load(spec, {mode = P.test, boundary = P.boundary, platen_friction = P.platen_friction,
    velocity = V, stop_fraction = P.stop_fraction,
    strain_limit = P.strain_limit, strength_scale = P.strength_scale, rows = P.rows, damping = P.damping, record = record,
    snapshots = record and P.snapshots or 0, label = label, duration = duration, confinement = P.confinement or 0})
end

-- The full test. P: the parameters (from demlab.params(lab.parameters{...})).
-- Every parameter a person may type with --set, checked before any work:
-- the message names the parameter, its value and what was expected.
function lab.check(P)
  local function need(ok, name, expected)
    if not ok then error(string.format("parameter %s = %s: expected %s", name, tostring(P[name]), expected), 3) end
  end
  need(math.type(P.n) == "integer" or (type(P.n) == "number" and P.n == math.floor(P.n)), "n", "a whole number of particles")
  need(P.n >= 2, "n", ">= 2 particles")
  need(P.dim == 2 or P.dim == 3, "dim", "2 or 3")
  need(P.test == "compression" or P.test == "tension" or P.test == "brazilian", "test",
    "'compression', 'tension' or 'brazilian'")
  need(P.shape == "prism" or P.shape == "cylinder" or (P.shape == "disc" and P.dim == 2), "shape",
    "'prism' or 'cylinder' (3D), 'prism' or 'disc' (2D)")
  need(P.r_mean > 0, "r_mean", "a mean radius > 0 [m]")
  need(P.r_ratio >= 1, "r_ratio", "r_max / r_min >= 1")
  need(P.aspect > 0, "aspect", "height / width > 0")
  need(P.kappa > 0 and P.kappa < 1, "kappa", "0 < kappa < 1 (eq. 67-68; 0.005 is quasi-static)")
  need(P.stop_fraction > 0 and P.stop_fraction < 1, "stop_fraction", "a fraction of the peak in (0, 1)")
  need(P.strain_limit >= 0, "strain_limit", ">= 0 (0: 8 sigma/E of the targets)")
  need(P.strength_scale > 0, "strength_scale", "> 0 (the specimen's expected strengths over the material's targets)")
  need(P.rows >= 1, "rows", ">= 1")
  need(P.damping >= 0 and P.damping < 1, "damping", "a local damping coefficient in [0, 1)")
  need(P.qs_unbalanced > 0, "qs_unbalanced", "> 0")
  need(P.qs_tolerance > 0, "qs_tolerance", "> 0")
  need(type(P.packing_cache) == "string", "packing_cache", "a folder name, or \"\" for none")
  need(density.known(P.particle_density), "particle_density", "'" .. table.concat(density.modes, "', '") .. "'")
  need(type(P.density_shell) == "number" and P.density_shell >= 0, "density_shell",
    "the control volume's reach beyond each particle >= 0 [mean radii]")
  need(P.snapshots >= -1 and P.snapshots == math.floor(P.snapshots), "snapshots",
    "a whole number: N > 0 spread over the test, 0 the start, the peak and the end, -1 none")
  need(P.boundary == "" or P.boundary == "walls" or P.boundary == "clamps" or P.boundary == "sliding", "boundary",
    "'', 'walls', 'clamps' or 'sliding'")
  need(P.boundary ~= "walls" or P.test ~= "tension", "boundary", "'clamps' or 'sliding' for tension (a wall cannot pull)")
  need(P.platen_friction == -1 or P.platen_friction >= 0, "platen_friction",
    "a Coulomb coefficient >= 0, or -1 for the contact law's mu")
  -- the platens are walls unless clamps are asked for or tension makes them the default
  local walls = P.boundary == "walls" or (P.boundary == "" and P.test ~= "tension")
  need(P.platen_friction == -1 or walls, "platen_friction",
    "-1 unless the platens are walls (boundary 'walls', the compression default, or the Brazilian test)")
  need(P.test ~= "brazilian" or P.boundary == "", "boundary", "'' for the Brazilian test (its platens are walls)")
  if P.test == "brazilian" then
    need(P.shape == (P.dim == 2 and "disc" or "cylinder"), "shape",
      P.dim == 2 and "'disc' for the 2D Brazilian test" or "'cylinder' for the 3D Brazilian test")
    local D = lab.core_diameter_estimate(P)
    need(D >= 10 * 2 * P.r_mean, "n", string.format("enough particles for a %s at least 10 mean particle diameters "
      .. "across (n = %d gives about %.1f)", P.shape, P.n, D / (2 * P.r_mean)))
  end
  if P.confinement ~= nil then  -- declared by the triaxial protocols only
    need(type(P.confinement) == "number" and P.confinement >= 0, "confinement", "sigma_3 >= 0 [Pa]")
    need(P.confinement == 0 or (P.test == "compression" and (P.shape == "prism" or P.dim == 3)), "confinement",
      "0 unless test = 'compression' on a prism (servo walls) or a 3D cylinder (a membrane)")
  end
  if P.confinement_ratio ~= nil then  -- likewise
    need(type(P.confinement_ratio) == "number" and P.confinement_ratio >= 0, "confinement_ratio",
      "sigma_3 / sigma_c of the material's targets >= 0 (0: confinement in Pa)")
  end
  P.n = math.tointeger(P.n)
end

-- The diameter of the disc (2D) or cylinder (3D) that `P` cuts from its
-- compacted rectangle or prism, estimated before any work [m]: the particles'
-- solid volume (uniform radii in [r_min, r_max]) at the compacted solid
-- fraction (about 0.8 in 2D, 0.55 in 3D) over a box W^(dim−1) × aspect W; the
-- disc's diameter is the rectangle's smaller side, the cylinder's the prism's
-- width W (its axis is the prism's height). A disc too few particles across
-- splits along its grains, not as a continuum (ISRM asks for 10 grain sizes).
function lab.core_diameter_estimate(P)
  local r_min = 2 * P.r_mean / (1 + P.r_ratio)
  local r_max = P.r_ratio * r_min
  local r2, r3 = P.r_mean ^ 2, P.r_mean ^ 3  -- E[r²], E[r³] over the uniform radii
  if r_max > r_min then
    r2 = (r_max ^ 3 - r_min ^ 3) / (3 * (r_max - r_min))
    r3 = (r_max ^ 4 - r_min ^ 4) / (4 * (r_max - r_min))
  end
  local solid = P.n * (P.dim == 2 and math.pi * r2 or 4 / 3 * math.pi * r3)
  local w = (solid / (P.dim == 2 and 0.8 or 0.55) / P.aspect) ^ (1 / P.dim)
  return P.dim == 2 and math.min(w, P.aspect * w) or w
end

-- The material, the prepared specimen and its description in the run file.
local function begin(P, what)
  lab.check(P)
  local mat = demlab.material(P.material ~= "" and P.material or nil)
  -- σ3 as a fraction of the target σc: one study file then confines any material at the same levels
  if (P.confinement_ratio or 0) > 0 then
    local sc = mat.macro and mat.macro.sigma_c
    if not (type(sc) == "number" and sc > 0) then
      error(string.format("parameter confinement_ratio = %s: material %s (%s) has no target sigma_c > 0 to scale",
        tostring(P.confinement_ratio), mat.name, mat.file), 2)
    end
    P.confinement = P.confinement_ratio * sc
    demlab.meta("confinement_ratio", P.confinement_ratio, "1")
  end
  demlab.set_attr("test", P.test)
  demlab.set_attr("dim", P.dim)
  util.say("lab", "%s, %dD, material %s (%s)", what, P.dim, mat.name, mat.file)
  local spec, prep = lab.prepare(P, mat)
  materials.record(mat, spec.micro)
  demlab.meta("mean_radius", spec.r_mean, "m")
  demlab.meta("thickness", spec.thickness, "m")
  demlab.meta("particles", spec.n, "1")
  demlab.meta("shape", spec.shape or "prism")
  demlab.meta("dt", spec.sim:time_step(), "s")
  return mat, spec, prep
end

function lab.uniaxial(P)
  local mat, spec, prep = begin(P, "uniaxial " .. P.test)
  local lo, hi = spec.sim:bounds()
  local a = spec.axis
  local area = specimen.cross_section(spec)
  local qs = quasistatic.velocity(spec, {mode = P.test, kappa = P.kappa, length = hi[a] - lo[a], area = area,
    strain_expected = P.strain_limit > 0 and P.strain_limit or 0, strength_scale = P.strength_scale})
  demlab.meta("velocity", qs.V, "m/s")
  local res = load(spec, P, qs.V, true, nil, qs.duration)
  uniaxial.record_summary(res)
  local cert = quasistatic.certify(res, {unbalanced = P.qs_unbalanced})
  local out = {spec = spec, prep = prep, qs = qs, result = res, certificate = cert}
  if P.rerun_half then
    util.say("lab", "rerun at V/2 on the same specimen (same seed, prepared again)")
    local spec2 = lab.prepare(P, mat)
    local res2 = load(spec2, P, qs.V / 2, false, P.test .. " (V/2)", 2 * qs.duration)
    out.half = res2
    out.half_check = quasistatic.compare_half(res, res2, P.qs_tolerance)
  end
  return out
end

-- The Brazilian test (demlab.brazilian): the same preparation, then a disc
-- (2D, shape 'disc') or a short cylinder (3D, shape 'cylinder', aspect =
-- thickness / diameter) loaded across a diameter between flat platens.
function lab.brazilian(P)
  local mat, spec, prep = begin(P, "Brazilian test")
  local g = brazilian.geometry(spec)
  -- the splitting is a tensile failure: eq. 68 (σt, K_nt) sets the velocity
  local qs = quasistatic.velocity(spec, {mode = "tension", kappa = P.kappa, length = g.D, area = g.D * g.t,
    strain_expected = P.strain_limit > 0 and P.strain_limit or 0, strength_scale = P.strength_scale})
  demlab.meta("velocity", qs.V, "m/s")
  local res = brazilian.load(spec, {velocity = qs.V, stop_fraction = P.stop_fraction, strain_limit = P.strain_limit,
    rows = P.rows, damping = P.damping, snapshots = P.snapshots, platen_friction = P.platen_friction,
    strength_scale = P.strength_scale})
  brazilian.record_summary(res)
  local cert = quasistatic.certify(res, {unbalanced = P.qs_unbalanced})
  return {spec = spec, prep = prep, qs = qs, result = res, certificate = cert}
end

return lab
