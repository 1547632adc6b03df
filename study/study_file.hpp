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
//     seeds     = 3,                                   -- optional, default 1: packings per sample
//     report    = "relations",                         -- optional: relations (one per protocol) | envelope | seed
//   }
//
// A protocol may carry --set overrides of its own, as {file, set = {...}}:
//     protocols = { confined_10 = { "../triaxial_2d.lua", set = { confinement_ratio = 0.1 } }, ... }
// (applied after the study's `set`, so they win). Without `vary` the study
// is of the material itself: every sample runs the protocols on the material
// unchanged, sample k on the packing seeded specimen_seed + k, so `samples`
// counts the seeds (tests_lab/studies/envelope_2d.lua: the strength envelope
// of one material on the same specimens).
//
// With `seeds = N` every sample runs on N packings, seeded specimen_seed + j
// (j = 0 … N − 1), the same N for every sample, so the seed-to-seed scatter
// of each relation is measured beside it; the results table has one row per
// sample and packing.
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
  std::map<std::string, std::string> set;  // this protocol's --set overrides, after the study's
};

// The report a finished sweep writes: the micro–macro relations of each
// protocol's runs, or one strength envelope over all runs.
// seed: the relations reports and the seed comparison over every run (a 2D relation atlas).
enum class StudyReport { relations, envelope, seed };

struct Study {
  std::string file, name;
  std::vector<StudyProtocol> protocols;  // sorted by label
  std::string material;                  // path, or "" for the embedded default
  std::map<std::string, std::string> set;
  std::vector<Factor> factors;           // sorted by name; empty: the material itself, one seed per sample
  SamplingMethod method = SamplingMethod::kLatinHypercube;
  int samples = 0;
  uint64_t seed = 1, specimen_seed = 1;
  int seeds = 1;  // packings per sample (micro groups varied only)
  StudyReport report = StudyReport::relations;

  // The specimen seed of sample k on its packing j: the same packings for all
  // samples when micro groups vary (the samples differ by their material
  // only), one per sample when nothing varies (the samples are the seeds).
  uint64_t specimen_seed_of(int sample, int packing = 0) const {
    return factors.empty() ? specimen_seed + sample : specimen_seed + packing;
  }
};

Study read_study_file(const std::string& path);

}  // namespace demlab
