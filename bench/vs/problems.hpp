#pragma once
// The two problems of the side-by-side benchmark (issue 7, bench/vs/README.md):
// (a) a packing settled under gravity, then pressed by a lid; (b) a bonded
// block loaded between platens. prepare_* builds and settles a problem once
// and returns its specimen file (every code then starts from it); run_*
// times demlab on a specimen file and returns one JSON line of results.
#include <cstdint>
#include <nlohmann/json.hpp>

#include "bench/vs/specimen_file.hpp"

namespace demlab::bench {

VsSpecimen prepare_packing(int n, uint64_t seed);
VsSpecimen prepare_block(int n, uint64_t seed);
nlohmann::ordered_json run_packing(const VsSpecimen& s, int64_t steps, int threads);
nlohmann::ordered_json run_block(const VsSpecimen& s, int64_t steps, int threads);

}  // namespace demlab::bench
