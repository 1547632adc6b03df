// A diverging run stops at the first non-finite value (issue #9, part 5).
// The reference is computed here, independently of the engine's own check:
// a twin simulation is stepped one step at a time and after every step every
// per-particle array (force, torque, velocity, angular velocity, orientation,
// position) is scanned. The first step after which any value is non-finite
// (or a displacement overflows its square, see first_diverged) is the step
// the engine must name, and the run must stop there: no step may complete
// with a non-finite value left in the state.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>

#include "engine/sim/simulation.hpp"
#include "tests/support/dem_test_support.hpp"

namespace demlab {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

template <class V>
bool finite_each(const V& v) {
  return v.allFinite();
}
bool finite_each(double v) { return std::isfinite(v); }
bool finite_each(const Dim<2>::Rot& q) { return std::isfinite(q.c) && std::isfinite(q.s) && std::isfinite(q.theta); }
bool finite_each(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

// Index of the first particle holding a non-finite value in any array, or
// whose displacement since the last contact search has a square that
// overflows (|Δx| > 1e154 m: the engine's other divergence criterion, for
// runs that saturate there with every value finite); -1 if none.
template <int D>
int first_diverged(const ParticleStore<D>& p, const std::vector<typename Dim<D>::Vec>& x_build) {
  for (int i = 0; i < p.size(); ++i)
    if (!finite_each(p.f[i]) || !finite_each(p.t[i]) || !finite_each(p.v[i]) || !finite_each(p.w[i]) ||
        !finite_each(p.q[i]) || !finite_each(p.x[i]) || !std::isfinite((p.x[i] - x_build[i]).squaredNorm()))
      return i;
  return -1;
}

// A bonded block (square / simple cubic lattice, 4 per side) whose bottom
// row is clamped, every other particle given a small seeded random velocity
// and spin, and Δt forced to `factor` × Δt_crit (or a stiffness typo: `knc`
// × `typo` after Δt was fixed for the nominal one).
template <int D>
void build(Simulation<D>& sim, double factor, double typo) {
  using Vec = typename Dim<D>::Vec;
  const double K = 1e9, r = 1e-3;
  const int side = 4;
  const int mat = sim.add_material(test::cimne("rock", 2650, K * typo, K * typo, 0.3 * K * typo, 1e300, 1e300, 0.5, 0.05));
  std::vector<int> bottom;
  for (int n = 0; n < (D == 2 ? side * side : side * side * side); ++n) {
    Vec x = Vec::Zero();
    int k = n;
    for (int c = 0; c < D; ++c) {
      x[c] = 2 * r * (k % side);
      k /= side;
    }
    const int i = sim.add_particle(x, r, mat);
    if (x[D - 1] == 0.0) bottom.push_back(i);
  }
  sim.add_group("base", bottom);
  ASSERT_GT(sim.create_bonds(1e-9), 0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  auto& p = sim.particles();
  for (int i = 0; i < p.size(); ++i) {
    if (p.is_fixed(i)) continue;
    for (int c = 0; c < D; ++c) p.v[i][c] = u(rng);
    if constexpr (D == 2) p.w[i] = u(rng) / r;
    else for (int c = 0; c < 3; ++c) p.w[i][c] = u(rng) / r;
  }
  // Δt from the nominal stiffness; with a typo it is that far above critical.
  const double crit_nominal = sim.critical_time_step() * std::sqrt(typo);
  sim.set_time_step(factor * crit_nominal, /*force=*/true);
}

struct Divergence {
  int64_t step = -1;      // the step the engine named
  int64_t particle = -1;  // its id
  std::string message;
};

Divergence parse(const std::string& msg) {
  Divergence d;
  d.message = msg;
  std::smatch m;
  if (std::regex_search(msg, m, std::regex("^step (\\d+): particle (\\d+) ")))
    d = {std::stoll(m[1]), std::stoll(m[2]), msg};
  return d;
}

template <int D>
void check_first_non_finite(double factor, double typo) {
  SCOPED_TRACE(::testing::Message() << D << "D, dt factor " << factor << ", stiffness x" << typo);
  // Reference: one step at a time, every array scanned after every step.
  Simulation<D> ref;
  build(ref, factor, typo);
  int64_t first_step = -1;
  int first_index = -1;
  Divergence one_by_one;
  // The positions of the last contact search: a step that rebuilds the list
  // (stats().rebuilds goes up) does so from the positions it started with.
  auto x_build = ref.particles().x;
  int64_t rebuilds = ref.stats().rebuilds;
  for (int64_t s = 0; s < 200000 && first_step < 0; ++s) {
    const auto x_before = ref.particles().x;
    try {
      ref.step(1);
    } catch (const SimulationError& e) {
      one_by_one = parse(e.what());
    }
    if (ref.stats().rebuilds != rebuilds) {
      ASSERT_EQ(ref.stats().rebuilds, rebuilds + 1);
      rebuilds = ref.stats().rebuilds;
      x_build = x_before;
    }
    const int bad = first_diverged(ref.particles(), x_build);
    if (bad >= 0) {
      first_step = s;
      first_index = bad;
    }
    if (!one_by_one.message.empty()) {
      ASSERT_GE(bad, 0) << "SimulationError with every value finite and no overflowing displacement: "
                        << one_by_one.message;
    }
  }
  ASSERT_GE(first_step, 0) << "the run did not diverge";
  // Stopped within the step that produced the first non-finite value, naming it and the particle.
  ASSERT_FALSE(one_by_one.message.empty()) << "step " << first_step << " left non-finite values and did not throw";
  EXPECT_EQ(one_by_one.step, first_step) << one_by_one.message;
  EXPECT_EQ(one_by_one.particle, ref.particles().id[first_index]) << one_by_one.message;
  EXPECT_EQ(ref.steps(), first_step);  // the failed step is not counted as taken
  EXPECT_THAT(one_by_one.message, AllOf(HasSubstr("diverged"), HasSubstr(cat(ref.time_step()))));
  // The quantities named are those of the particle named, as found here.
  const auto& p = ref.particles();
  const int i = first_index;
  for (const auto& [name, ok] : std::vector<std::pair<std::string, bool>>{
           {"force", finite_each(p.f[i])}, {"torque", finite_each(p.t[i])}, {"velocity", finite_each(p.v[i])},
           {"angular velocity", finite_each(p.w[i])}, {"orientation", finite_each(p.q[i])}, {"position", finite_each(p.x[i])}}) {
    if (!ok) {
      EXPECT_THAT(one_by_one.message, HasSubstr(name));
    }
  }
  std::printf("%dD dt x%g stiffness x%g: \"%s\"\n", D, factor, typo, one_by_one.message.c_str());

  // One long call stops at the same step with the same message.
  Simulation<D> sim;
  build(sim, factor, typo);
  std::string msg;
  try {
    sim.step(200000);
  } catch (const SimulationError& e) {
    msg = e.what();
  }
  EXPECT_EQ(msg, one_by_one.message);
  EXPECT_EQ(sim.steps(), first_step);
}

TEST(Divergence, TimeStepForcedAboveCritical2D) { check_first_non_finite<2>(3.0, 1.0); }
TEST(Divergence, TimeStepForcedAboveCritical3D) { check_first_non_finite<3>(3.0, 1.0); }
// Δt fixed (and forced) for the intended stiffness, K_nc typed 1e6 times too large.
TEST(Divergence, StiffnessTypo2D) { check_first_non_finite<2>(0.2, 1e6); }
TEST(Divergence, StiffnessTypo3D) { check_first_non_finite<3>(0.2, 1e6); }

// A fixed Δt that is not forced meets the typo before step 0.
TEST(Divergence, StiffnessTypoWithUnforcedTimeStepRefusedAtOnce) {
  Simulation<2> sim;
  build(sim, 0.2, 1e6);
  sim.set_time_step(sim.time_step(), /*force=*/false);
  EXPECT_THROW(sim.step(1), InputError);
  EXPECT_EQ(sim.steps(), 0);
}

// A non-finite torque alone (a particle whose translation is finite) is a
// divergence of this step, not of the next one through the contacts.
TEST(Divergence, NonFiniteAngularVelocityCaughtAtOnce) {
  Simulation<2> sim;
  const int mat = sim.add_material(test::cimne("rock", 2650, 1e9, 1e9, 3e8, 1e300, 1e300, 0.5));
  for (int i = 0; i < 3; ++i) sim.add_particle(Eigen::Vector2d(0.1 * i, 0), 0.01, mat);
  sim.step(5);
  sim.particles().w[2] = std::numeric_limits<double>::infinity();
  std::string msg;
  try {
    sim.step(10);
  } catch (const SimulationError& e) {
    msg = e.what();
  }
  EXPECT_THAT(msg, AllOf(HasSubstr("step 5: particle 2 "), HasSubstr("angular velocity"), HasSubstr("orientation")));
  EXPECT_THAT(msg, ::testing::Not(HasSubstr("position")));
}

}  // namespace
}  // namespace demlab
