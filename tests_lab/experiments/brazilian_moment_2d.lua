-- Why the Brazilian strength of moment-carrying bonds is about 3 x their
-- direct tensile strength (docs/seed-comparison.md is for the seed; this is
-- issue 19's calibration against sigma_t_brazilian, docs/calibration.md):
-- the calibrated 2D granite with moment-carrying bonds (kr 1, mr 10) over the
-- bending stiffness factor kr and the moment strength factor mr, with the
-- compression, direct tension and Brazilian tests on the same packings.
-- The plain law on the same packings gives sigma_t,BTS/sigma_t = 1.04.
--   demlab sweep tests_lab/experiments/brazilian_moment_2d.lua --out brazilian_moment --jobs 2
return {
  name = "brazilian_moment_2d",
  material = "../../materials/granite_ldb_moment.json",
  protocols = {
    compression = "../uniaxial_compression_2d.lua",
    tension = "../uniaxial_tension_2d.lua",
    brazilian = "../brazilian_2d.lua",
  },
  vary = {
    kr = {0.1, 10.0, log = true},
    mr = {1.0, 100.0, log = true},
  },
  method = "lhs",
  samples = 16,
  seed = 2028,
  specimen_seed = 1,
  seeds = 2,
}
