#pragma once
// The CIMNE bonded contact law (monograph §3.6): linear springs with a
// different normal stiffness in compression (K_nc) and tension (K_nt), a
// tangential spring K_T, brittle bonds that fail for good on R_n (tension) or
// R_T (shear), Coulomb friction with a return mapping once unbonded
// (eq. 54–57), and a normal dashpot at a fraction ξ of critical (eq. 38–40).
//
// Sign convention: the contact force F is the force on particle i (the lower
// index) from particle j; j receives −F. n points from i to j. A positive
// normal gap u_rn is separation (tension), a negative one overlap.
//
// History per contact: [β, r_c1 (D), r_c2 (D), F_T (D)]: the bond flag, the
// contact point in each body's frame at bonding (eq. 42), and the friction
// spring (world frame, force on i); with moment-carrying bonds (kr > 0) then
// the bond's moment spring M (2D: about z; 3D: world frame), the moment on i.
//
// Moment-carrying bonds (an extension beyond the monograph, as PFC's parallel
// bond): the relative rotation of the two particles since bonding, taken
// incrementally as (ω_j − ω_i) Δt, loads a bending spring
// k_b = kr K_nt I/A and, in 3D, a twisting spring k_t = kr K_T J/A about n,
// for a bond section of radius r_c = min(r_i, r_j) (2D, per unit thickness:
// I/A = r_c²/3; 3D: I/A = r_c²/4, J/A = r_c²/2). The moment adds to the
// peak stress on the section: the bond breaks in tension when
// F_n + |M_b| A r_c/(mr I) > R_n and in shear when |F_T| + |M_t| A r_c/(mr J) > R_T.
#include "engine/laws/contact_law.hpp"
#include "engine/laws/law_schema.hpp"
#include "materials/laws/cimne_bonded_lanes.hpp"

namespace demlab {

const LawSchema& cimne_bonded_schema();

template <int D>
class CimneBonded final : public ContactLaw<D> {
 public:
  // thickness: disc thickness in 2D (stiffnesses and strengths are per unit
  // thickness there), 1 in 3D.
  CimneBonded(const LawParams& params, double thickness);

  std::string name() const override { return "cimne_bonded"; }
  const LawSchema& schema() const override { return cimne_bonded_schema(); }
  double bonding_gap() const override { return gap_; }
  double bonding_reach(double sum_radii) const override { return (range_ - 1.0) * sum_radii; }
  int history_size() const override { return stride_; }
  int wall_history_size() const override { return D; }
  int persistent_slot() const override { return 0; }
  void compute(ContactBatch<D>& batch) const override;
  void compute_walls(WallBatch<D>& batch) const override;
  int64_t create_bonds(ContactBatch<D>& batch, double gap_tol) const override;
  int64_t count_bonds(const double* history, int n) const override;
  bool can_turn() const override { return true; }
  void turn(double* history) const override;
  StiffnessEstimate stiffness(double, double) const override;
  double wall_normal_stiffness() const override { return knc_; }  // compute_walls: f_n = K_nc × gap
  bool has_samples() const override { return true; }
  void sample(const SampleBatch<D>& batch) const override;
  void sample_walls(const WallSampleBatch<D>& batch) const override;
  const LawParams& params() const override { return params_; }

  // What the four-lane kernels read (cimne_bonded_lanes.hpp).
  LaneConstants lane_constants(double dt) const {
    return {.knc = knc_, .knt = knt_, .kt = kt_, .rn = rn_, .rt = rt_, .mub = mub_, .hide = hide_, .xi = xi_,
            .mu = mu_, .kr = kr_, .mr = mr_, .dt = dt, .half_inv_knc = half_inv_knc_, .half_inv_knt = half_inv_knt_,
            .half_inv_kt = half_inv_kt_};
  }

  static constexpr int kBeta = 0, kRc1 = 1, kRc2 = 1 + D, kFt = 1 + 2 * D, kHist = 1 + 3 * D;
  static constexpr int kMoment = kHist, kMomentSize = D == 2 ? 1 : 3;
  // release = 1: once the bond is broken, r_c1's first slot holds the
  // overlap the unbonded contact is measured from (<= 0; 0: touching).
  static constexpr int kReference = kRc1;

 private:
  template <bool Moment, bool Release>
  void compute_batch(ContactBatch<D>& batch) const;

 private:
  LawParams params_;
  double knc_, knt_, kt_;  // effective stiffnesses (× thickness in 2D) [N/m]
  double rn_, rt_;         // effective bond strengths [N]
  double hide_;            // R_n / K_nc: the most compression a rolled bond may hide [m] (see compute)
  // 1 / (2 K): the energy tallies multiply where they would divide (a
  // division costs the force loop as much as a dozen multiplies).
  double half_inv_knc_, half_inv_knt_, half_inv_kt_;
  double mu_, xi_, gap_;   // friction coefficient, damping fraction, bonding gap tolerance [m]
  bool release_ = false;   // keep the bonding reference after breakage (release = 1)
  double range_;           // interaction range factor (1: touching neighbours and the gap only)
  double kr_, mr_;         // moment-carrying bonds: stiffness and strength factors (kr = 0: none)
  double mub_;             // friction of the bond's shear strength (Mohr-Coulomb bond; 0: R_T alone)
  bool moment_ = false;
  bool lanes_ = false;     // release = 0: contacts four at a time (cimne_bonded_lanes.hpp)
  int stride_ = kHist;     // history doubles per contact
};

}  // namespace demlab
