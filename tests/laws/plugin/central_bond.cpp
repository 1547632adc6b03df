// An example third-party contact law, built as a shared library and loaded
// by path (DEMLAB_LAW_PLUGINS, LawRegistry::load_plugin): the whole law is
// this file and its registry row at the end. It proves that a law needs no
// other file of demlab: the material reader, the protocol library's radius
// scaling, compaction softening and gap checks, and the studies' groups all
// come from its schema.
//
// central_bond: a normal spring K_n between particle centres. Pairs closer
// than the bonding gap are bonded at their distance then (stress-free
// reference d0) and carry K_n (d − d0) in tension and compression until the
// tension exceeds R_n; unbonded pairs carry K_n (d − r_i − r_j) in
// compression only. No tangential force and no torque: a pure
// central-force network.
// History per contact: [β, d0].
#include <cmath>
#include <limits>
#include <memory>

#include "engine/laws/contact_law.hpp"
#include "engine/laws/law_schema.hpp"
#include "engine/laws/registry.hpp"

namespace demlab {
namespace {

const LawSchema& central_bond_schema() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const LawSchema schema{
      "central_bond",
      "example plugin: bonded central springs, brittle in tension (tests/laws/plugin)",
      true,
      true,
      {
          {"kn", "N/m^2 per unit thickness (2D), N/m (3D)", "normal spring stiffness", ParamKind::stiffness,
           ParamRole::normal_stiffness, 0, 1, kRequired, ParamBounds{0.0, inf, true, false}, 1.0},
          {"rn", "N/m per unit thickness (2D), N (3D)", "bond strength in tension", ParamKind::strength,
           ParamRole::tensile_strength, 1, 2, kRequired, ParamBounds{0.0, inf, false, false}},
          {"gap", "m", "bonding gap tolerance", ParamKind::length, ParamRole::bonding_gap, 1, 1, 0.0,
           ParamBounds{0.0, inf, false, false}},
      },
      {{"kn_r_rn", "K_n R/R_n, which sets the strength", "kn", "rn", 1, "rn"}}};
  return schema;
}

template <int D>
class CentralBond final : public ContactLaw<D> {
 public:
  using Vec = typename Dim<D>::Vec;

  CentralBond(const LawParams& params, double thickness) : params_(params) {
    const LawSchema& s = central_bond_schema();
    const LawParams in = checked_params(s, params);
    kn_ = param(s, in, "kn") * thickness;
    rn_ = param(s, in, "rn") * thickness;
    gap_ = param(s, in, "gap");
  }
  std::string name() const override { return "central_bond"; }
  const LawSchema& schema() const override { return central_bond_schema(); }
  const LawParams& params() const override { return params_; }
  double bonding_gap() const override { return gap_; }
  int history_size() const override { return 2; }
  int persistent_slot() const override { return 0; }
  bool can_turn() const override { return true; }  // [β, d0] is symmetric in i, j

  void compute(ContactBatch<D>& b) const override {
    const ParticleStore<D>& p = *b.p;
    LawTally tally;
    for (int k = b.begin; k < b.end; ++k) {
      const int i = b.pairs[k].i, j = b.pairs[k].j;
      double* h = b.history + 2 * static_cast<size_t>(k);
      const Vec d = p.x[j] - p.x[i];
      const double dist = d.norm();
      double stretch = h[0] != 0.0 ? dist - h[1] : dist - p.r[i] - p.r[j];
      if (h[0] != 0.0 && kn_ * stretch > rn_) {
        tally.broken_bond_energy += 0.5 * kn_ * stretch * stretch;
        ++tally.broke_tension;
        h[0] = 0.0;
        stretch = dist - p.r[i] - p.r[j];
      }
      if (h[0] != 0.0) ++tally.bonds_intact;
      if (h[0] == 0.0 && stretch > 0.0) {
        b.emit_none(k);
        continue;
      }
      const Vec f = (kn_ * stretch / dist) * d;  // on i, towards j when stretched
      if (b.instant) {
        tally.elastic_energy += 0.5 * kn_ * stretch * stretch;
        tally.force_sum += std::abs(kn_ * stretch);
      }
      ++tally.active;
      b.emit(k, i, j, f, Dim<D>::ang_zero(), Dim<D>::ang_zero());
    }
    *b.tally += tally;
  }

  void compute_walls(WallBatch<D>& b) const override {
    const ParticleStore<D>& p = *b.p;
    for (int k = b.begin; k < b.end; ++k) {
      const int i = b.pairs[k].i;
      const PlaneWall<D>& wall = b.walls[b.pairs[k].wall];
      WallContactResult<D>& out = b.out[k];
      const double gap = (p.x[i] - wall.point).dot(wall.normal) - p.r[i];
      out.active = gap < 0.0;
      if (!out.active) continue;
      out.f = -kn_ * gap * wall.normal;
      out.t = Dim<D>::ang_zero();
      out.friction_work = out.damping_work = 0.0;
      out.elastic_energy = 0.5 * kn_ * gap * gap;
      out.force_norm = -kn_ * gap;
    }
  }

  int64_t create_bonds(ContactBatch<D>& b, double gap_tol) const override {
    const double tol = gap_tol < 0.0 ? gap_ : gap_tol;
    int64_t made = 0;
    for (int k = b.begin; k < b.end; ++k) {
      const int i = b.pairs[k].i, j = b.pairs[k].j;
      double* h = b.history + 2 * static_cast<size_t>(k);
      const double dist = (b.p->x[j] - b.p->x[i]).norm();
      if (h[0] != 0.0 || dist - b.p->r[i] - b.p->r[j] > tol) continue;
      h[0] = 1.0;
      h[1] = dist;  // stress-free at bonding
      ++made;
    }
    return made;
  }
  int64_t count_bonds(const double* h, int n) const override {
    int64_t c = 0;
    for (int k = 0; k < n; ++k) c += h[2 * static_cast<size_t>(k)] != 0.0;
    return c;
  }
  StiffnessEstimate stiffness(double, double) const override { return {kn_, 0.0, 0.0}; }

 private:
  LawParams params_;
  double kn_, rn_, gap_;
};

template <int D>
std::unique_ptr<ContactLaw<D>> make(const LawParams& params, double thickness) {
  return std::make_unique<CentralBond<D>>(params, thickness);
}

}  // namespace
}  // namespace demlab

extern "C" void demlab_register_laws(demlab::LawRegistry& registry) {
  registry.add({&demlab::central_bond_schema(), &demlab::make<2>, &demlab::make<3>});
}
