#pragma once
// Benchmark specimens are shuffled after generation: a real specimen comes
// from random placement and compaction, so its particle order has nothing to
// do with space, and an engine must not profit from a lattice's tidy order.
// One Fisher–Yates over positions and radii together, for the throughput
// cases (bench/cases.cpp) and the side-by-side specimens (bench/vs/), with
// the engine's own generator (engine/specimen/generate.hpp), so a seed gives
// the same order with any standard library.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "engine/specimen/generate.hpp"

namespace demlab::bench {

template <class V>
void shuffle(std::vector<V>& x, std::vector<double>& r, Rng& rng) {
  for (size_t k = x.size(); k > 1; --k) {
    const size_t j = std::min(static_cast<size_t>(rng.uniform() * static_cast<double>(k)), k - 1);
    std::swap(x[k - 1], x[j]);
    std::swap(r[k - 1], r[j]);
  }
}

}  // namespace demlab::bench
