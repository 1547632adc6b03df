#pragma once
// The monograph's own closed-form micro parameters for a material's E and ν
// (§4.6.1, Table 1) and the analytic relations of §4.10 that can be inverted
// for the rest, so that `demlab estimate` can print them beside demlab's
// fitted relations and a test can hold them against the monograph's table.
//
// Table 1 (K_nc = K_nt, 2D discs, stiffness per unit thickness) was computed
// with the regression lines of figures 34 and 35; 44 of its 47 rows lie on
// them to 1 part in 10^4, 42 of those to 8 digits:
//   E/K_nc   = 0.9476 − 1.7087 ν        (fig. 34, eq. 95 with its fitted a_c, b_c)
//   K_T/K_nc = 3.8945 (2ν − 1)^4         (fig. 35)
// The text rounds the first to 0.95 at ν = 0 and 0.093 at ν = 0.5, which it
// matches; it quotes K_T/K_nc = 3.817 at ν = 0 for the second, which the
// table's 3.8945 does not (2 % apart): the table is what is reproduced here.
// Three rows carry scan typos (docs/calibration.md names them).
//
// With strength targets two of §4.10's relations invert directly:
//   eq. 97: E/K_nc = (1 − 2ν) σc R/R_n          → R_n = (1 − 2ν) σc R K_nc/E
//   eq. 99 with E and ν the same in tension and compression:
//           K_nc/K_nt = 1 − σt/σc               → K_nt = K_nc/(1 − σt/σc)
// Both were derived for σt ≪ σc. The others are not used: eq. 104 needs the
// shear strength factor a_0 (τ = (1 − a_0) σc), which no target gives, and
// eq. 109–115 as printed put a modulus over a stress where the figures have
// a ratio of order one (eq. 111 gives K_T/K_nc ≈ 170 for granite, against
// fig. 35's 0–3.9).
#include <cmath>
#include <string>

namespace demlab {

struct SeedTable1 {
  // The ν the regression lines were fitted over (fig. 34, 35: 0 to 1/2).
  static constexpr double kNuLo = 0.0, kNuHi = 0.5;
  static constexpr double kEknc0 = 0.9476, kEkncSlope = 1.7087;  // E/K_nc = kEknc0 − kEkncSlope ν
  static constexpr double kKtKnc = 3.8945;                        // K_T/K_nc = kKtKnc (2ν − 1)^4

  bool applies = false;
  std::string why_not;  // when it does not: the reason, one phrase
  double knc = NAN, kt = NAN, knt = NAN;  // Table 1 [N/m², per unit thickness]; knt = knc there
  double knt_eq99 = NAN;                  // eq. 99; NaN without σc, σt
  double rn_eq97 = NAN;                   // eq. 97 [N/m]; NaN without σc
};

// The seed's parameters for a 2D material of these targets (σc, σt NaN when
// not given) at reference radius R [m]. Does not apply (and says why)
// outside ν in [0, 0.5) or in 3D: the monograph's table is of 2D discs.
SeedTable1 seed_table1(int dim, double E, double nu, double sigma_c, double sigma_t, double R);

}  // namespace demlab
