#pragma once
// Particle files (sim:read_particles): plain text, one particle per line,
// "x y r" in 2D or "x y z r" in 3D, separated by white space; '#' starts a
// comment and blank lines are skipped. A packing made elsewhere (another DEM
// code, a scan) comes in this way, so every mistake names the file and line.
#include <istream>
#include <string>
#include <vector>

#include "engine/core/dim.hpp"

namespace demlab {

template <int D>
struct ParticleRows {
  std::vector<typename Dim<D>::Vec> x;  // centres [m]
  std::vector<double> r;                // radii [m], > 0
};

// The particles of `in`; `name` stands for the stream in the messages
// ("name:line: ..."). Throws InputError on a malformed line or when there is
// no particle at all.
template <int D>
ParticleRows<D> parse_particle_file(std::istream& in, const std::string& name);

// The same for the file at path; InputError also when it cannot be opened.
template <int D>
ParticleRows<D> read_particle_file(const std::string& path);

}  // namespace demlab
