#include "materials/laws/builtin_laws.hpp"

#include "materials/laws/cimne_bonded.hpp"
#include "materials/laws/hertz_mindlin.hpp"

namespace demlab {
namespace {

template <template <int> class Law, int D>
std::unique_ptr<ContactLaw<D>> make(const LawParams& params, double thickness) {
  return std::make_unique<Law<D>>(params, thickness);
}

}  // namespace

void register_builtin_laws(LawRegistry& registry) {
  registry.add({&cimne_bonded_schema(), &make<CimneBonded, 2>, &make<CimneBonded, 3>});
  registry.add({&hertz_mindlin_schema(), &make<HertzMindlin, 2>, &make<HertzMindlin, 3>});
}

}  // namespace demlab
