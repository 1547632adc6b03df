#pragma once
// Hertz–Mindlin for unbonded granular media (spheres only): F_n = 4/3 E* √R*
// δ^{3/2}, a tangential spring of stiffness 8 G* √(R* δ) with Coulomb
// friction, and the usual δ^{1/4} dashpot set from a restitution
// coefficient. The second law exists to prove the interface is real; it
// shares nothing with the CIMNE law but the batch signature.
// History: the friction spring F_T (D), world frame, force on i.
#include "engine/laws/contact_law.hpp"
#include "engine/laws/law_schema.hpp"

namespace demlab {

const LawSchema& hertz_mindlin_schema();

template <int D>
class HertzMindlin final : public ContactLaw<D> {
 public:
  HertzMindlin(const LawParams& params, double thickness);

  std::string name() const override { return "hertz_mindlin"; }
  const LawSchema& schema() const override { return hertz_mindlin_schema(); }
  int history_size() const override { return D; }
  int wall_history_size() const override { return D; }
  void compute(ContactBatch<D>& batch) const override;
  void compute_walls(WallBatch<D>& batch) const override;
  StiffnessEstimate stiffness(double r_eff, double m_eff) const override;
  bool can_turn() const override { return true; }
  // i ↔ j: the friction spring, the force on i, changes sign.
  void turn(double* h) const override {
    for (int a = 0; a < D; ++a) h[a] = -h[a];
  }
  bool has_samples() const override { return true; }
  void sample(const SampleBatch<D>& batch) const override;
  void sample_walls(const WallSampleBatch<D>& batch) const override;
  const LawParams& params() const override { return params_; }

 private:
  LawParams params_;
  double e_star_;     // effective modulus for two like particles [Pa]
  double g_star_;     // effective shear modulus [Pa]
  double mu_;
  double beta_;       // damping factor from the restitution coefficient
  double e_star_wall_, g_star_wall_;  // the wall is of the same material
};

}  // namespace demlab
