-- §3.3 particle density (demlab.density) on a square lattice of touching
-- discs, where porosity and control volumes are known in closed form:
--   bulk   the lattice fills its box (side 2r per disc) at porosity 1 − π/4,
--          so every disc must weigh γ (2r)² t and the specimen γ × its box;
--   micro  a control circle of radius 2r (a shell of one mean radius) about
--          an inner disc holds the disc, four lenses of its edge neighbours
--          (1.4031 r² each) and four of its diagonal ones (0.1080 r² each):
--          solid fraction φ = (π + 4 × 1.4031 + 4 × 0.1080) / 4π = 0.7310,
--          so an inner disc weighs γ π r² t / φ. The outer ring's control
--          circles are cut by the box and are not checked here.
-- grain leaves the material's density: m = γ π r² t.
local density = require "demlab.density"

local r, side, gamma, t = 1e-3, 8, 2650, 0.01
local sim = demlab.simulation{dim = 2, thickness = t}
local mat = sim:add_material{name = "rock", density = gamma, law = "cimne_bonded",
  params = {knc = 1e9, knt = 1e9, kt = 3e8, rn = 1e3, rt = 2e3, mu = 0.5, xi = 0.1}}
local pos, radii = {}, {}
for i = 0, side - 1 do
  for j = 0, side - 1 do pos[#pos + 1], radii[#radii + 1] = {2 * r * i, 2 * r * j}, r end
end
sim:add_particles{positions = pos, radii = radii, material = mat}
local spec = {sim = sim, dim = 2, thickness = t, material = {density = gamma}, r_mean = r}

local function near(a, b, rel, what)
  if not (math.abs(a - b) <= rel * math.abs(b)) then
    error(string.format("%s: %.10g, expected %.10g (within %g relative)", what, a, b, rel), 2)
  end
end

density.apply(spec, {mode = "grain"})
for i, m in ipairs(sim:masses()) do near(m, gamma * math.pi * r * r * t, 1e-15, "grain mass of disc " .. i) end
near(spec.density, gamma, 0, "grain particle density")

local rep = density.apply(spec, {mode = "bulk"})
near(rep.porosity, 1 - math.pi / 4, 1e-12, "lattice porosity")
local total = 0
for i, m in ipairs(sim:masses()) do
  near(m, gamma * 4 * r * r * t, 1e-12, "bulk mass of disc " .. i)
  total = total + m
end
near(total, gamma * (2 * r * side) ^ 2 * t, 1e-12, "bulk specimen mass")
near(spec.density, gamma * 4 / math.pi, 1e-12, "bulk particle density")

local phi = (math.pi + 4 * 1.4030664 + 4 * 0.1079765) / (4 * math.pi)
density.apply(spec, {mode = "micro", shell = 1, samples = 128})
local masses, inner = sim:masses(), 0
for k = 1, #pos do
  local x, y = pos[k][1] / (2 * r), pos[k][2] / (2 * r)
  if x > 0 and y > 0 and x < side - 1 and y < side - 1 then
    near(masses[k], gamma * math.pi * r * r * t / phi, 1e-3, string.format("micro mass of the disc at (%g, %g)", x, y))
    inner = inner + 1
  end
end
if inner ~= (side - 2) ^ 2 then error("expected " .. (side - 2) ^ 2 .. " inner discs, checked " .. inner) end
print(string.format("density lattice ok: bulk %.1f kg/m3 per disc, micro phi %.4f on %d inner discs",
  spec.density, phi, inner))
