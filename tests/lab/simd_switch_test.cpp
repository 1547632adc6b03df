// $DEMLAB_SIMD, the switch of the CIMNE law's four-lane path (docs/engine.md):
// off and auto are taken and named by demlab bench, any other value is
// refused before any work, naming the variable, with exit 2.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "materials/laws/cimne_bonded_lanes.hpp"
#include "tests/support/file_support.hpp"

namespace demlab {
namespace {

using ::testing::HasSubstr;
using test::shell;

std::string bench(const std::string& simd) {
  return "DEMLAB_SIMD=" + simd + " " + DEMLAB_BINARY + " bench --case bonded_block_3d --particles 500 --steps 5";
}

TEST(SimdSwitch, OffAndAutoAreNamedByTheBench) {
  const auto [rc_off, off] = shell(bench("off"));
  ASSERT_EQ(rc_off, 0) << off;
  EXPECT_THAT(off, HasSubstr("\"simd\":\"off\""));
  const auto [rc_auto, on] = shell(bench("auto"));
  ASSERT_EQ(rc_auto, 0) << on;
  EXPECT_THAT(on, HasSubstr(bonded_lanes_supported() ? "\"simd\":\"avx2\"" : "\"simd\":\"off\""));
}

TEST(SimdSwitch, AnotherValueIsRefused) {
  const auto [rc, out] = shell(bench("avx512"));
  EXPECT_EQ(rc, 2);
  EXPECT_THAT(out, HasSubstr("DEMLAB_SIMD='avx512': expected auto or off"));
  EXPECT_THAT(out, ::testing::Not(HasSubstr("particle_steps_per_s")));
}

}  // namespace
}  // namespace demlab
