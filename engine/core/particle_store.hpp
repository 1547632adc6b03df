#pragma once
// Particles as a structure of arrays. The integrator and the force kernels
// touch position, velocity, force, angular velocity and torque every step;
// those live in their own contiguous arrays, apart from the cold fields
// (ids, material, flags) that only set-up and output read.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "engine/core/dim.hpp"

namespace demlab {

class Archive;

enum ParticleFlag : uint8_t {
  kFree = 0,
  kFixed = 1,     // velocity imposed (walls made of particles, clamped layers)
  kNoRotate = 2,  // angular velocity held at zero
  // Velocity imposed along axis c only (kImposedAxis0 << c): a member of a
  // sliding clamp, free across the loading axis and in rotation.
  kImposedAxis0 = 8,
  kImposedAxes = 8 | 16 | 32,
};

// The ParticleFlag bits of an imposed-axes mask (bit c: axis c).
inline uint8_t imposed_axis_flags(unsigned axes) { return static_cast<uint8_t>((axes & 7u) * kImposedAxis0); }

template <int D>
struct ParticleStore {
  using T = Dim<D>;
  using Vec = typename T::Vec;
  using Ang = typename T::Ang;
  using Rot = typename T::Rot;

  // hot
  std::vector<Vec> x;      // position [m]
  std::vector<Vec> v;      // velocity at the last half step n-1/2 [m/s]
  std::vector<Vec> f;      // force accumulated this step [N]
  std::vector<Ang> w;      // angular velocity at n-1/2 [rad/s]
  std::vector<Ang> t;      // torque accumulated this step [N m]
  std::vector<Rot> q;      // orientation Λ
  std::vector<double> r;   // radius [m]
  std::vector<double> m;   // mass [kg]
  std::vector<double> inv_m;
  std::vector<double> inertia;  // rotational inertia, after any scaling [kg m²]
  std::vector<double> inv_inertia;
  // cold
  std::vector<uint16_t> material;
  std::vector<uint8_t> flags;
  std::vector<int> group;  // clamp group index, -1 for none
  std::vector<int64_t> id; // stable id, survives re-ordering and removals
  // The particle's density over its material's (§3.3): 1 unless a protocol
  // gives the particle another density (bulk or micro density, lua/demlab/density.lua).
  // A factor, not a density, so that it survives a change of material.
  std::vector<double> density_factor;
  int64_t next_id = 0;     // ids are never reused, even after a removal

  int size() const { return static_cast<int>(x.size()); }

  int add(const Vec& pos, double radius, uint16_t mat) {
    x.push_back(pos);
    v.push_back(Vec::Zero());
    f.push_back(Vec::Zero());
    w.push_back(T::ang_zero());
    t.push_back(T::ang_zero());
    if constexpr (D == 3) q.push_back(Rot::Identity());
    else q.push_back(Rot());
    r.push_back(radius);
    m.push_back(0.0);
    inv_m.push_back(0.0);
    inertia.push_back(0.0);
    inv_inertia.push_back(0.0);
    material.push_back(mat);
    flags.push_back(kFree);
    group.push_back(-1);
    id.push_back(next_id++);
    density_factor.push_back(1.0);
    return size() - 1;
  }

  // Removes particles: keep[i] is the new index of particle i, or -1 to drop
  // it. The map must be increasing over the kept particles, so the order (and
  // every sorted (i, j) list remapped with it) is preserved. Every field above
  // must be compacted here.
  void compact(const std::vector<int>& keep) {
    auto squeeze = [&](auto& a) {
      int o = 0;
      for (size_t i = 0; i < keep.size(); ++i)
        if (keep[i] >= 0) a[o++] = a[i];
      a.resize(o);
    };
    squeeze(x), squeeze(v), squeeze(f), squeeze(w), squeeze(t), squeeze(q), squeeze(r), squeeze(m);
    squeeze(inv_m), squeeze(inertia), squeeze(inv_inertia);
    squeeze(material), squeeze(flags), squeeze(group), squeeze(id), squeeze(density_factor);
  }

  // Re-orders the particles: the particle now at order[k] moves to k (order
  // is a permutation). Every field above must be permuted here.
  void permute(const std::vector<int>& order) {
    auto move = [&](auto& a) {
      std::remove_reference_t<decltype(a)> out(a.size());
      for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
      a.swap(out);
    };
    move(x), move(v), move(f), move(w), move(t), move(q), move(r), move(m);
    move(inv_m), move(inertia), move(inv_inertia);
    move(material), move(flags), move(group), move(id), move(density_factor);
  }

  bool is_fixed(int i) const { return flags[i] & kFixed; }

  // Every field above, for checkpoints (engine/core/archive.hpp); on
  // loading, arrays of different lengths are refused.
  void serialize(Archive& ar);
};

}  // namespace demlab
