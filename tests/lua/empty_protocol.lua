-- A protocol with nothing in it but comments (and a long comment below):
-- `demlab run` must refuse it before any work, exit 2, and write no run file.
--[==[
local sim = demlab.simulation{dim = 2}
]==]
   
