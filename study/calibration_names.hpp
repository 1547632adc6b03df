#pragma once
// The five micro parameters calibration and its relation table are written
// in, by their role in the material's law (engine/laws/law_schema.hpp):
// normal stiffness in compression and in tension, shear stiffness, tensile
// and shear strength. The calibrator steps E by the first, ν by the ratio
// K_T/K_nc, σt by R_n and σc/σt by R_T/R_n (eq. 95–115), for any law whose
// schema gives it these roles.
#include <string>

#include "engine/laws/registry.hpp"

namespace demlab {

struct CalibrationNames {
  std::string knc, knt, kt, rn, rt;

  double kt_knc(const LawParams& p) const { return p.at(kt) / p.at(knc); }
  double rt_rn(const LawParams& p) const { return p.at(rt) / p.at(rn); }
};

// Throws InputError naming the law and the role it lacks.
inline CalibrationNames calibration_names(const std::string& law) {
  const LawSchema& s = law_schema(law);
  const char* why = "calibration";
  return {s.need_role(ParamRole::normal_stiffness, why).name, s.need_role(ParamRole::tension_stiffness, why).name,
          s.need_role(ParamRole::shear_stiffness, why).name, s.need_role(ParamRole::tensile_strength, why).name,
          s.need_role(ParamRole::shear_strength, why).name};
}

}  // namespace demlab
