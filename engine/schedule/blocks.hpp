#pragma once
// Fixed work blocks. The cut depends on the problem only, never on the
// thread count, so partial sums kept per block and added in block order come
// out the same for any number of threads; every parallel pass over the
// particles (force schedule, integrator, wall search) cuts them this way.
namespace demlab {

constexpr int kParticleBlock = 2048;

inline int blocks_of(int n, int block = kParticleBlock) { return (n + block - 1) / block; }

}  // namespace demlab
