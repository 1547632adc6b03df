#pragma once
// Study files (STUDY.lua): a Lua chunk returning a table that names the
// protocols to run on each sample, the material, the micro groups to vary
// with their bounds, the sampling method, the sample count and the seed.
//
//   return {
//     name      = "kt_rt_sweep",                       -- optional, default: file stem
//     protocols = { compression = "../tests_lab/uniaxial_compression_2d.lua",
//                   tension     = "../tests_lab/uniaxial_tension_2d.lua" },
//     material  = "../materials/granite_ldb.json",     -- optional: the embedded default
//     set       = { n = 300 },                         -- optional: fixed --set for every run
//     vary      = { kt_knc = {0.1, 1.0}, rt_rn = {0.5, 5.0, log = true} },
//     method    = "lhs",                               -- random | stratified | lhs
//     samples   = 20,
//     seed      = 1,                                   -- sampling; the specimen seed is 'specimen_seed'
//     specimen_seed = 1,                               -- optional, default: seed (one packing for all samples)
//   }
//
// Paths are relative to the study file. The file runs in the strictest
// sandbox (lua/sandbox.hpp: the base, string, table and math libraries) under
// a budget of instructions and memory. Every field is checked;
// an unknown one is an error naming the file and the field.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "study/sampling.hpp"

namespace demlab {

struct StudyProtocol {
  std::string label;  // e.g. "compression"; names the run files
  std::string path;   // absolute or relative to the working directory
};

struct Study {
  std::string file, name;
  std::vector<StudyProtocol> protocols;  // sorted by label
  std::string material;                  // path, or "" for the embedded default
  std::map<std::string, std::string> set;
  std::vector<Factor> factors;           // sorted by name
  SamplingMethod method = SamplingMethod::kLatinHypercube;
  int samples = 0;
  uint64_t seed = 1, specimen_seed = 1;
};

Study read_study_file(const std::string& path);

}  // namespace demlab
