-- The reach of moment-carrying bonds (cimne_bonded kr, mr; docs/contact-laws.md)
-- in 2D: the default specimen (400 discs, embedded default material) over
-- the bending stiffness factor kr, the moment strength factor mr and the two
-- ratio groups of the plain law. Run it with
--   demlab sweep tests_lab/studies/moment_bonds_2d.lua --out moment_bonds_2d --jobs 2
-- (resumable: the same command again finishes what an interrupted one left).
return {
  name = "moment_bonds_2d",
  protocols = { compression = "../uniaxial_compression_2d.lua", tension = "../uniaxial_tension_2d.lua" },
  vary = {
    kr = {0.1, 10.0, log = true},
    mr = {1.0, 1000.0, log = true},
    kt_knc = {0.1, 0.6, log = true},
    rt_rn = {1.0, 10.0, log = true},
  },
  method = "lhs",
  samples = 48,
  seed = 2027,
}
