-- Brazilian (indirect tension) test of a 2D bonded disc cut from the compacted
-- square (demlab.brazilian; docs/protocol-library.md): sigma_t,BTS = 2 F_max / (pi D t).
-- demlab run tests_lab/brazilian_2d.lua [--material FILE] [--set n=1000 ...]
local lab = require "demlab.lab"
local P = demlab.params(lab.parameters{dim = 2, test = "brazilian", n = 500, aspect = 1.0, shape = "disc"})
lab.brazilian(P)
