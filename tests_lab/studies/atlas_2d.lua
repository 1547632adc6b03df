-- The 2D relation atlas (issue 21; the monograph's study of §4.6-4.7 over its
-- ranges): the default 400-disc specimen and the embedded default material,
-- K_T/K_nc 0.01-4 (Table 1 reaches 3.8), R_T/R_n 0.5-20, K_nc R/R_n 1e2-1e5
-- and mu 0.2-1, 200 Latin-hypercube samples, each on three packings (seeds 1-3).
-- Every sample of a packing is bonded on the same pairs: Gap_t is fixed at the
-- default material's automatic value (3/4 of eps_t,max d, lua/demlab/bonding.lua),
-- and the gap check, which samples with R_n/K_nt above it (K_nc R/R_n below
-- about 2,500) or with R_T/K_T above Gap_c fail, only warns. Each sample is
-- loaded at its own R_n (the sweep's strength_scale). Run it with
--   demlab sweep tests_lab/studies/atlas_2d.lua --out atlas_2d --jobs 2
-- (the same command again finishes what an interrupted one left)
-- (1,200 runs; 2 h 33 min on the two shared cores of the development machine,
-- across three sessions). Its results.csv, complete, ships as
-- materials/relations_2d.csv, the table calibrate and estimate start from in 2D.
-- Across working sessions, whose machines keep nothing but the repository, a
-- rerun continues from its table so far:
--   demlab sweep tests_lab/studies/atlas_2d.lua --out atlas_2d --jobs 2 \
--     --resume-from TABLE.csv --stop-after MINUTES
return {
  name = "atlas_2d",
  protocols = { compression = "../uniaxial_compression_2d.lua", tension = "../uniaxial_tension_2d.lua" },
  set = { gap_t = 3.97e-7, gap_strict = false },
  vary = {
    kt_knc = {0.01, 4.0, log = true},
    rt_rn = {0.5, 20.0, log = true},
    knc_r_rn = {1e2, 1e5, log = true},
    mu = {0.2, 1.0},
  },
  method = "lhs",
  samples = 200,
  seed = 2026,
  specimen_seed = 1,
  seeds = 3,
  report = "seed",  -- the relations per protocol, and the seed comparison (docs/seed-comparison.md)
}
