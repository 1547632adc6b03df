-- The sweep behind the shipped relation table (materials/relations_2d.csv):
-- the default 2D specimen (400 discs, embedded default material) over the
-- two ratio groups that set ν and σc/σt. Regenerate the table with
--   demlab sweep tests_lab/studies/relations_2d.lua --out relations_2d --jobs 2
--   cp relations_2d/results.csv materials/relations_2d.csv
return {
  name = "relations_2d",
  protocols = { compression = "../uniaxial_compression_2d.lua", tension = "../uniaxial_tension_2d.lua" },
  vary = { kt_knc = {0.05, 1.0, log = true}, rt_rn = {0.5, 10.0, log = true} },
  method = "lhs",
  samples = 16,
  seed = 2026,
}
