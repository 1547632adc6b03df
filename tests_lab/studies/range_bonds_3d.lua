-- The reach of the interaction range (cimne_bonded range; docs/contact-laws.md)
-- in 3D: cylinders cored from the default 1,000-sphere prism (embedded default material's params_3d) bonded
-- over every pair within range × (r_i + r_j), over the range and the two
-- ratio groups of the plain law. Run it with
--   demlab sweep tests_lab/studies/range_bonds_3d.lua --dim 3 --out range_bonds_3d --jobs 2
-- (resumable: the same command again finishes what an interrupted one left).
return {
  name = "range_bonds_3d",
  protocols = { compression = "../uniaxial_compression_3d.lua", tension = "../uniaxial_tension_3d.lua" },
  set = { shape = "cylinder" },
  vary = {
    range = {1.0, 1.6},
    kt_knc = {0.1, 0.6, log = true},
    rt_rn = {1.0, 20.0, log = true},
  },
  method = "lhs",
  samples = 24,
  seed = 2030,
}
