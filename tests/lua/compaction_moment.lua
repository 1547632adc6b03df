-- The compaction copy of a material with moment-carrying bonds has no moment
-- spring (lua/demlab/specimen.lua): compaction makes no bonds, so the packing
-- of a seed must be the same with kr = 3 as without, to the bit. (With the
-- spring, its bending stiffness K_nt/3·kr above K_T shortened the time step and
-- compacted another packing.)
local specimen = require "demlab.specimen"
local compaction = require "demlab.compaction"
local util = require "demlab.util"

local function packed(extra)
  local mat = demlab.material()
  mat.params = util.copy(mat.params)
  for k, v in pairs(extra) do mat.params[k] = v end
  local spec = specimen.generate{dim = 2, material = mat, n = 120, seed = 5}
  compaction.compact(spec)
  return spec.sim:positions(), spec.sim:time_step()
end

local plain, dt_plain = packed{}
local moment, dt_moment = packed{kr = 3, mr = 1e6}
assert(dt_plain == dt_moment, string.format("time steps differ: %.17g vs %.17g", dt_plain, dt_moment))
for i = 1, #plain do
  for c = 1, 2 do
    if plain[i][c] ~= moment[i][c] then error(string.format("particle %d differs: %.17g vs %.17g", i, plain[i][c], moment[i][c])) end
  end
end
print(string.format("same packing: %d particles", #plain))
