-- The reach of moment-carrying bonds (cimne_bonded kr, mr; docs/contact-laws.md)
-- in 3D: cylinders cored from the default 1,000-sphere prism (embedded
-- default material's params_3d) over the bending/twisting stiffness factor
-- kr, the moment strength factor mr and the two ratio groups of the plain law.
-- Run it with
--   demlab sweep tests_lab/studies/moment_bonds_3d.lua --dim 3 --out moment_bonds_3d --jobs 2
-- (resumable: the same command again finishes what an interrupted one left).
return {
  name = "moment_bonds_3d",
  protocols = { compression = "../uniaxial_compression_3d.lua", tension = "../uniaxial_tension_3d.lua" },
  set = { shape = "cylinder" },
  vary = {
    kr = {0.1, 10.0, log = true},
    mr = {1.0, 1000.0, log = true},
    kt_knc = {0.1, 0.6, log = true},
    rt_rn = {1.0, 20.0, log = true},
  },
  method = "lhs",
  samples = 24,
  seed = 2028,
}
