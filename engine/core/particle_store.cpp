#include "engine/core/particle_store.hpp"

#include "engine/core/archive.hpp"

namespace demlab {

template <int D>
void ParticleStore<D>::serialize(Archive& ar) {
  Archive::Name scope(ar, "particles");
  fixed_array(ar, "x", x);
  const size_t n = x.size();
  fixed_array_of(ar, "v", v, n), fixed_array_of(ar, "f", f, n);
  if constexpr (D == 2) {
    ar.array_of("w", w, n), ar.array_of("t", t, n);
    static_assert(sizeof(Rot) == 3 * sizeof(double));
    ar.array_of("q", q, n);  // c, s, theta
  } else {
    fixed_array_of(ar, "w", w, n), fixed_array_of(ar, "t", t, n);
    // Stored w, x, y, z (Eigen keeps x, y, z, w).
    std::vector<double> wxyz;
    if (!ar.loading()) {
      wxyz.reserve(4 * q.size());
      for (const Rot& r : q) wxyz.insert(wxyz.end(), {r.w(), r.x(), r.y(), r.z()});
    }
    Archive::Name name(ar, "q");
    const uint64_t k = ar.count(q.size(), 4 * sizeof(double));
    if (ar.loading()) {
      if (k != n) ar.fail("particle arrays of different lengths");
      wxyz.resize(4 * k);
    }
    if (k) ar.raw(wxyz.data(), wxyz.size() * sizeof(double));
    if (ar.loading()) {
      q.resize(k);
      for (size_t i = 0; i < k; ++i) q[i] = Rot(wxyz[4 * i], wxyz[4 * i + 1], wxyz[4 * i + 2], wxyz[4 * i + 3]);
    }
  }
  ar.array_of("r", r, n), ar.array_of("m", m, n), ar.array_of("inv_m", inv_m, n);
  ar.array_of("inertia", inertia, n), ar.array_of("inv_inertia", inv_inertia, n);
  ar.array_of("material", material, n), ar.array_of("flags", flags, n);
  ar.array_of("group", group, n), ar.array_of("id", id, n), ar.array_of("density_factor", density_factor, n);
  ar.value("next_id", next_id);
}

template struct ParticleStore<2>;
template struct ParticleStore<3>;

}  // namespace demlab
