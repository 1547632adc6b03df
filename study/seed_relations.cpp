#include "study/seed_relations.hpp"

namespace demlab {

SeedTable1 seed_table1(int dim, double E, double nu, double sigma_c, double sigma_t, double R) {
  SeedTable1 s;
  if (dim != 2) {
    s.why_not = "the monograph's Table 1 is of 2D discs (stiffness per unit thickness)";
    return s;
  }
  if (!(nu >= SeedTable1::kNuLo && nu < SeedTable1::kNuHi)) {
    s.why_not = "its regression lines cover nu from 0 to 0.5";
    return s;
  }
  s.applies = true;
  s.knc = E / (SeedTable1::kEknc0 - SeedTable1::kEkncSlope * nu);
  s.kt = SeedTable1::kKtKnc * std::pow(2 * nu - 1, 4) * s.knc;
  s.knt = s.knc;
  if (std::isfinite(sigma_c)) s.rn_eq97 = (1 - 2 * nu) * sigma_c * R * s.knc / E;
  if (std::isfinite(sigma_c) && std::isfinite(sigma_t)) s.knt_eq99 = s.knc / (1 - sigma_t / sigma_c);
  return s;
}

}  // namespace demlab
