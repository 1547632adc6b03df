-- Brazilian (indirect tension) test of a 3D bonded cylinder, thickness / diameter
-- about 0.5 (ISRM), cored from the compacted prism and loaded across a diameter
-- (demlab.brazilian; docs/protocol-library.md): sigma_t,BTS = 2 F_max / (pi D t).
-- The loose box's aspect 0.6 compacts to a thickness / diameter of about 0.5;
-- kappa = 0.01 as in the 3D tension test keeps the CI run short.
-- demlab run tests_lab/brazilian_3d.lua [--material FILE] [--set n=3000 ...]
local lab = require "demlab.lab"
local P = demlab.params(lab.parameters{dim = 3, test = "brazilian", n = 1500, aspect = 0.6, shape = "cylinder",
  kappa = 0.01})
lab.brazilian(P)
