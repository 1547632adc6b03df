#include "engine/integrate/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.hpp"
#include "engine/core/archive.hpp"

namespace demlab {

template <int D>
double critical_time_step(const ParticleStore<D>& p, const std::vector<const ContactLaw<D>*>& material_law) {
  double dt_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p.size(); ++i) {
    if (p.is_fixed(i)) continue;
    const StiffnessEstimate k = material_law[p.material[i]]->stiffness(p.r[i], p.m[i]);
    const double w_n = std::sqrt(k.kn / p.m[i]);                         // eq. 29
    const double w_t = std::sqrt(k.kt * p.r[i] * p.r[i] / p.inertia[i]);  // eq. 28, 30
    const double w_max = std::max(w_n, w_t);
    dt_min = std::min(dt_min, 2.0 / w_max * (std::sqrt(1.0 + k.xi * k.xi) - k.xi));  // eq. 20
  }
  return dt_min;
}

template double critical_time_step<2>(const ParticleStore<2>&, const std::vector<const ContactLaw<2>*>&);
template double critical_time_step<3>(const ParticleStore<3>&, const std::vector<const ContactLaw<3>*>&);

void TimeStep::set(double dt_, bool force) {
  if (!(dt_ > 0.0) || !std::isfinite(dt_)) input_error("time step = ", dt_, " s, expected a finite value > 0");
  dt = dt_;
  forced = force;
  automatic = false;
}

void TimeStep::set_fraction(double f) {
  if (!(f > 0.0 && f <= 1.0)) input_error("time-step fraction = ", f, ", expected in (0, 1]");
  fraction = f;
}

void TimeStep::resolve(double dt_crit) {
  if (dt <= 0.0 || automatic) {
    dt = fraction * dt_crit;
    automatic = true;
  } else if (dt > dt_crit && !forced) {
    input_error("time step ", dt, " s exceeds the critical time step ", dt_crit,
                " s (eq. 20, from the stiffest contact law and the lightest particle); "
                "choose a smaller one or force it explicitly");
  }
}

void TimeStep::serialize(Archive& ar) {
  ar.value("dt", dt), ar.value("dt_fraction", fraction);
  ar.value_as<uint8_t>("dt_forced", forced), ar.value_as<uint8_t>("dt_auto", automatic);
}

}  // namespace demlab
