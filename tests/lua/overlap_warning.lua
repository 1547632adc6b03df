-- bonding.warn_overlap on hand-made numbers: K_nc = 1e10 N/m², R_n = 1e3 N/m,
-- the deepest bonded overlap 1e-6 m: the push K_nc × overlap is 10 R_n, and
-- a 1e-8 m overlap (0.1 R_n) is below the warning.
local bonding = require "demlab.bonding"
local spec = {material = demlab.material(), micro = {knc = 1e10, rn = 1e3}}
bonding.warn_overlap(spec, {gap_min = -1e-6})
bonding.warn_overlap(spec, {gap_min = -1e-8})
print("checked")
