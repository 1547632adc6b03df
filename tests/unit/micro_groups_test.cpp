// The micro-group map against hand-computed parameters, and its inverse.
#include <gtest/gtest.h>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "study/micro_groups.hpp"

namespace demlab {
namespace {

const LawSchema& cimne() { return law_schema("cimne_bonded"); }

const LawParams kBase = {{"knc", 1e10}, {"knt", 1e10}, {"kt", 3e9}, {"rn", 1e4}, {"rt", 2e4}, {"mu", 0.5}};

TEST(MicroGroups, MapsGroupsOntoParameters) {
  const LawParams p =
      apply_micro_groups(cimne(), kBase, 1e-3, {{"knc", 2e10}, {"kt_knc", 0.25}, {"knc_r_rn", 500}, {"rt_rn", 3}, {"knc_knt", 2}});
  EXPECT_DOUBLE_EQ(p.at("knc"), 2e10);
  EXPECT_DOUBLE_EQ(p.at("kt"), 5e9);      // 0.25 · 2e10
  EXPECT_DOUBLE_EQ(p.at("knt"), 1e10);    // 2e10 / 2
  EXPECT_DOUBLE_EQ(p.at("rn"), 4e4);      // 2e10 · 1e-3 / 500
  EXPECT_DOUBLE_EQ(p.at("rt"), 1.2e5);    // 3 · 4e4
  EXPECT_DOUBLE_EQ(p.at("mu"), 0.5);      // untouched
}

TEST(MicroGroups, InverseRecoversTheGroups) {
  const auto g = micro_groups_of(cimne(), kBase, 1e-3);
  EXPECT_DOUBLE_EQ(g.at("kt_knc"), 0.3);
  EXPECT_DOUBLE_EQ(g.at("knc_r_rn"), 1000.0);
  EXPECT_DOUBLE_EQ(g.at("rt_rn"), 2.0);
  const LawParams back = apply_micro_groups(cimne(), kBase, 1e-3, g);
  for (const auto& [k, v] : kBase) EXPECT_NEAR(back.at(k), v, 1e-9 * std::abs(v)) << k;
}

TEST(MicroGroups, UnknownAndNonPositiveGroupsAreRefused) {
  EXPECT_THROW(apply_micro_groups(cimne(), kBase, 1e-3, {{"kt_kn", 0.3}}), InputError);
  EXPECT_THROW(apply_micro_groups(cimne(), kBase, 1e-3, {{"rt_rn", 0.0}}), InputError);
  EXPECT_THROW(apply_micro_groups(cimne(), kBase, 1e-3, {{"mu", -0.1}}), InputError);
  EXPECT_NO_THROW(apply_micro_groups(cimne(), kBase, 1e-3, {{"mu", 0.0}}));
}

}  // namespace
}  // namespace demlab
