-- The reach of the interaction range (cimne_bonded range; docs/contact-laws.md)
-- in 2D: the default specimen (400 discs, embedded default material) bonded
-- over every pair within range × (r_i + r_j), over the range and the two
-- ratio groups of the plain law. Run it with
--   demlab sweep tests_lab/studies/range_bonds_2d.lua --out range_bonds_2d --jobs 2
-- (resumable: the same command again finishes what an interrupted one left).
return {
  name = "range_bonds_2d",
  protocols = { compression = "../uniaxial_compression_2d.lua", tension = "../uniaxial_tension_2d.lua" },
  vary = {
    range = {1.0, 1.6},
    kt_knc = {0.1, 0.6, log = true},
    rt_rn = {1.0, 20.0, log = true},
  },
  method = "lhs",
  samples = 48,
  seed = 2029,
}
