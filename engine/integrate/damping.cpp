#include "engine/integrate/damping.hpp"

#include "engine/core/error.hpp"
#include "engine/core/archive.hpp"

namespace demlab {

void GlobalDamping::check() const {
  if (!(alpha_t >= 0.0) || !(alpha_r >= 0.0) || !std::isfinite(alpha_t) || !std::isfinite(alpha_r))
    input_error("global damping: alpha = (", alpha_t, ", ", alpha_r, "), expected finite values >= 0");
  if (kind == kLocal && (alpha_t >= 1.0 || alpha_r >= 1.0))
    input_error("local (non-viscous) damping: alpha = (", alpha_t, ", ", alpha_r, "), expected < 1");
}

void GlobalDamping::serialize(Archive& ar) {
  ar.value_as<int32_t>("damping.kind", kind);
  ar.value("damping.alpha_t", alpha_t), ar.value("damping.alpha_r", alpha_r);
  if (ar.loading() && (kind < kNone || kind > kLocal)) ar.fail("unknown damping kind");
}

}  // namespace demlab
