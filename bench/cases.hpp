#pragma once
// The throughput cases of `demlab bench` (DESIGN.md §2, issues 2 and 7). Each
// case builds its specimen untimed, then times a fixed number of steps and
// reports particle-steps per second. Cases are plain functions in a table so
// that the command, the side-by-side comparison (bench/compare) and anyone
// profiling can run exactly the same problem.
//
// Specimens are shuffled after generation (bench/shuffle.hpp).
#include <cstdint>
#include <string>
#include <vector>

namespace demlab::bench {

struct CaseOptions {
  int particles = 20000;
  int64_t steps = -1;        // -1: the case's default
  int threads = 1;
  uint64_t seed = 1;
  std::string input;         // specimen file "x y z r" per line (cases that read one)
  std::string dump;          // write the final state here (id x v w f per line), for checking physics
};

struct CaseResult {
  std::string name;
  int dim = 3;
  int threads = 1;
  int particles = 0;
  int64_t contacts = 0;        // particle–particle contacts carrying force at the end
  double mean_contacts = 0.0;  // averaged over the timed steps
  int64_t bonds = 0;           // intact bonds at the end
  int64_t steps = 0;
  int64_t rebuilds = 0;        // Verlet rebuilds during the timed steps
  double setup_seconds = 0.0;
  double wall_seconds = 0.0;   // the timed steps only
  double particle_steps_per_s = 0.0;
  double bytes_per_particle = 0.0;  // resident memory added by the case / particles
};

struct CaseInfo {
  const char* name;
  int64_t default_steps;
  CaseResult (*run)(const CaseOptions&);
  const char* help;
};

const std::vector<CaseInfo>& cases();
const CaseInfo* find_case(const std::string& name);

}  // namespace demlab::bench
