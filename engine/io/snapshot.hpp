#pragma once
// Copies a particle store into a Snapshot, the dimension-free form that the
// run file (run_file.hpp) and the VTK writer (vtk.hpp) take. Kept out of
// run_file.hpp so that readers of run files (reports, regression) do not pull
// in Eigen and the particle store.
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "engine/contact/broken_bonds.hpp"
#include "engine/core/particle_store.hpp"
#include "engine/io/run_file.hpp"
#include "engine/thermal/thermal.hpp"

namespace demlab {

// Positions, radii and velocities of every particle, plus the fields "id"
// (stable particle id) and "material" (material index) so that a viewer can
// colour by them. Callers add more fields (temperature, wear, ...) to
// snap.fields afterwards.
template <int D>
Snapshot make_snapshot(const ParticleStore<D>& p, long step, double time) {
  Snapshot s;
  s.dim = D;
  s.step = step;
  s.time = time;
  const int n = p.size();
  s.x.reserve(static_cast<std::size_t>(n) * D);
  s.v.reserve(static_cast<std::size_t>(n) * D);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < D; ++d) {
      s.x.push_back(p.x[i][d]);
      s.v.push_back(p.v[i][d]);
    }
  s.r.assign(p.r.begin(), p.r.end());
  if (p.id.size() == static_cast<std::size_t>(n)) {
    auto& ids = s.fields["id"];
    ids.assign(p.id.begin(), p.id.end());
  }
  if (p.material.size() == static_cast<std::size_t>(n)) {
    auto& mats = s.fields["material"];
    mats.assign(p.material.begin(), p.material.end());
  }
  return s;
}

// The bonds broken so far (Simulation::broken_bonds, kept by stable id) as
// rows of this snapshot, in the order they failed. A bond one of whose
// particles has left the simulation (worn out, removed) has no row to name
// and is left out.
template <int D>
void add_broken_bonds(Snapshot& s, const ParticleStore<D>& p, const std::vector<BrokenBond>& broken) {
  s.broken.clear();
  if (broken.empty()) return;
  std::vector<std::pair<int64_t, int64_t>> row_of(p.id.size());  // (id, row), sorted by id
  for (std::size_t k = 0; k < p.id.size(); ++k) row_of[k] = {p.id[k], static_cast<int64_t>(k)};
  std::sort(row_of.begin(), row_of.end());
  auto row = [&](int64_t id) -> int64_t {
    auto it = std::lower_bound(row_of.begin(), row_of.end(), std::make_pair(id, int64_t(-1)));
    return it != row_of.end() && it->first == id ? it->second : -1;
  };
  s.broken.reserve(broken.size());
  for (const BrokenBond& b : broken) {
    const int64_t i = row(b.id_i), j = row(b.id_j);
    if (i >= 0 && j >= 0) s.broken.push_back({i, j, b.mode, b.step});
  }
}

// The thermal module's per-particle fields (§3.8): "temperature" [K], "wear"
// (accumulated Archard wear depth [m]) and "tool" (1 on a tool). Snapshots of
// runs without the module carry none of them.
template <int D>
void add_thermal_fields(Snapshot& s, const ThermalModel<D>& th) {
  s.fields["temperature"].assign(th.temperature.begin(), th.temperature.end());
  s.fields["wear"].assign(th.wear.begin(), th.wear.end());
  s.fields["tool"].assign(th.tool.begin(), th.tool.end());
}

}  // namespace demlab
