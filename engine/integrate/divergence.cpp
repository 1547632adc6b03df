#include "engine/integrate/divergence.hpp"

#include "engine/core/error.hpp"

namespace demlab {
namespace {

template <class V>
bool all_finite_each(const V& v) {
  if constexpr (std::is_same_v<V, Dim<2>::Rot>) return std::isfinite(v.c) && std::isfinite(v.s) && std::isfinite(v.theta);
  else if constexpr (std::is_same_v<V, Eigen::Quaterniond>) return v.coeffs().allFinite();
  else if constexpr (std::is_same_v<V, double>) return std::isfinite(v);
  else return v.allFinite();
}

}  // namespace

template <int D>
std::string non_finite_state(const ParticleStore<D>& p, int i) {
  std::string what;
  auto add = [&what](bool ok, const char* name) {
    if (!ok) what += (what.empty() ? "" : ", ") + std::string(name);
  };
  add(all_finite_each(p.f[i]), "force");
  add(all_finite_each(p.t[i]), "torque");
  add(all_finite_each(p.v[i]), "velocity");
  add(all_finite_each(p.w[i]), "angular velocity");
  add(all_finite_each(p.q[i]), "orientation");
  add(all_finite_each(p.x[i]), "position");
  return what;
}

template <int D>
void divergence_error(const ParticleStore<D>& p, int64_t step, int first_bad, int n_bad, double dt, double dt_crit) {
  const std::string what = non_finite_state(p, first_bad);
  simulation_error("step ", step, ": particle ", p.id[first_bad], " (index ", first_bad, ") ",
                   what.empty() ? std::string("has moved more than 1e154 m since the last contact search")
                                : "has a non-finite " + what,
                   n_bad > 1 ? cat(" (", n_bad, " particles in this step)") : std::string(),
                   "; the run diverged (time step ", dt, " s against a critical ", dt_crit,
                   " s; check the stiffnesses and Δt)");
}

template std::string non_finite_state<2>(const ParticleStore<2>&, int);
template std::string non_finite_state<3>(const ParticleStore<3>&, int);
template void divergence_error<2>(const ParticleStore<2>&, int64_t, int, int, double, double);
template void divergence_error<3>(const ParticleStore<3>&, int64_t, int, int, double, double);

}  // namespace demlab
