-- The monograph's one-factor conditions (§4.6, figures 23-35 and 46-55:
-- R_T/R_n = 10, mu = 0.839, K_nc R/R_n = 1000) over K_T/K_nc 0.01-4, on
-- the atlas's specimen and bonding (atlas_2d.lua): the experiments of
-- docs/seed-comparison.md hold this sweep against itself at another size
-- (--set n=1600) or loading speed (--set kappa=0.0025). The three held groups
-- are given as ranges a thousandth wide (a study varies ranges); every
-- sample is on three packings. Run it with
--   demlab sweep tests_lab/studies/seed_conditions_2d.lua --out seed_conditions --jobs 2
return {
  name = "seed_conditions_2d",
  protocols = { compression = "../uniaxial_compression_2d.lua", tension = "../uniaxial_tension_2d.lua" },
  set = { gap_t = 3.97e-7, gap_strict = false },
  vary = {
    kt_knc = {0.01, 4.0, log = true},
    rt_rn = {9.995, 10.005},
    knc_r_rn = {999.5, 1000.5},
    mu = {0.8386, 0.8394},
  },
  method = "lhs",
  samples = 8,
  seed = 2026,
  specimen_seed = 1,
  seeds = 3,
  report = "seed",
}
