-- every field of a study file
return {
  name = "kt_rt",
  protocols = { compression = "p.lua", tension = "q.lua" },
  material = "m.json",
  set = { n = 300, dense = true, law = "cimne_bonded", r = 1.5e-3 },
  vary = { kt_knc = {0.05, 1.0, log = true}, rt_rn = {0.5, 10.0, log = true}, mu = {0, 0.8}, knc = {1e9, 1e11} },
  method = "stratified",
  samples = 16, seed = 2026,
  specimen_seed = 7,
}
