#include "engine/sim/reorder.hpp"

#include <algorithm>

#include "engine/core/archive.hpp"
#include "engine/core/error.hpp"

namespace demlab {

std::vector<int> removal_map(std::vector<int> indices, int n) {
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  if (indices.empty()) return {};
  if (indices.front() < 0 || indices.back() >= n)
    input_error("remove_particles: index ", indices.front() < 0 ? indices.front() : indices.back(),
                " out of range [0, ", n, ")");
  std::vector<int> keep(n, 0);
  for (int i : indices) keep[i] = -1;
  for (int i = 0, next = 0; i < n; ++i)
    if (keep[i] >= 0) keep[i] = next++;
  return keep;
}

void rank_of(const std::vector<int>& order, std::vector<int>& rank) {
  rank.resize(order.size());
  for (size_t k = 0; k < order.size(); ++k) rank[order[k]] = static_cast<int>(k);
}

void SortSchedule::set_interval(int rebuilds) {
  if (rebuilds < 0) input_error("sort interval = ", rebuilds, " rebuilds, expected >= 0 (0: never re-order)");
  interval = rebuilds;
  since = -1;
}

void SortSchedule::serialize(Archive& ar) {
  ar.value_as<int32_t>("sort_interval", interval), ar.value_as<int32_t>("rebuilds_since_sort", since);
}

}  // namespace demlab
