-- The 3D relation atlas (issue 21; the monograph's study of §4.6-4.7, and its
-- 2D-3D comparison of figures 38-41, over its ranges): cylinders cored from
-- the default 1,000-sphere prism (the specimens `demlab calibrate --dim 3`
-- tests, so that the table is its first guess) and the embedded default
-- material, over the same groups and ranges as atlas_2d.lua (K_T/K_nc
-- 0.01-4, R_T/R_n 0.5-20, K_nc R/R_n 1e2-1e5, mu 0.2-1), 100 Latin-hypercube samples, each on three packings (seeds 1-3). Gap_t is
-- fixed at the default material's automatic value on seed 1's packing
-- (3/4 of eps_t,max d: 4.07e-7 m), so every sample of a packing bonds the same
-- pairs, and the gap check only warns (atlas_2d.lua says why). Each sample is
-- loaded at its own R_n (the sweep's strength_scale). Run it with
--   demlab sweep tests_lab/studies/atlas_3d.lua --out atlas_3d --jobs 2
-- (600 runs of 10-20 s each: the same command again finishes what an interrupted one left).
return {
  name = "atlas_3d",
  protocols = { compression = "../uniaxial_compression_3d.lua", tension = "../uniaxial_tension_3d.lua" },
  -- dim: the samples vary the material's 3D parameters; bonding precedes the coring, so Gap_t is the prism's
  set = { dim = 3, shape = "cylinder", gap_t = 4.07e-7, gap_strict = false },
  vary = {
    kt_knc = {0.01, 4.0, log = true},
    rt_rn = {0.5, 20.0, log = true},
    knc_r_rn = {1e2, 1e5, log = true},
    mu = {0.2, 1.0},
  },
  method = "lhs",
  samples = 100,
  seed = 2027,
  specimen_seed = 1,
  seeds = 3,
}
