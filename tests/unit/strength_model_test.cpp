// The calibrator's choice between the plain law and its strength extension
// (study/strength_model.hpp), case by case against what the rule says:
// extension on when the material switches it on or the target σc/σt exceeds
// the plain reach by more than the tolerance, off otherwise, forced by mode.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "study/strength_model.hpp"

namespace demlab {
namespace {

const LawParams kPlain{{"knc", 1e10}, {"knt", 1e10}, {"kt", 3e9}, {"rn", 1e4}, {"rt", 4e4}, {"mu", 0.5}};
const StrengthReach kReach{3.0, "relations_2d.csv", 0.0, ""};  // the extension's reach unknown

TEST(StrengthModel, ATargetBeyondTheStrengthReachSwitchesTheExtensionOn) {
  const StrengthModel m =
      choose_strength_model(law_schema("cimne_bonded"), kPlain, 21.5, ExtensionMode::automatic, kReach, 0.05);
  EXPECT_TRUE(m.extended);
  EXPECT_EQ(m.params.at("kr"), 1.0);  // the schema's extension_on values
  EXPECT_EQ(m.params.at("mr"), 10.0);
  EXPECT_EQ(m.params.at("knc"), 1e10);  // the rest untouched
  EXPECT_THAT(m.reason, ::testing::HasSubstr("21.5 is beyond the plain law's reach of 3"));
  EXPECT_THAT(m.name, ::testing::HasSubstr("kr = 1, mr = 10"));
}

TEST(StrengthModel, ATargetWithinTheTolerantReachKeepsThePlainLaw) {
  // 3.14 ≤ 3 × 1.05: within reach; 3.16 is not.
  const LawSchema& s = law_schema("cimne_bonded");
  EXPECT_FALSE(choose_strength_model(s, kPlain, 3.14, ExtensionMode::automatic, kReach, 0.05).extended);
  EXPECT_TRUE(choose_strength_model(s, kPlain, 3.16, ExtensionMode::automatic, kReach, 0.05).extended);
  const StrengthModel m = choose_strength_model(s, kPlain, 2.0, ExtensionMode::automatic, kReach, 0.05);
  EXPECT_EQ(m.params.count("kr"), 0u);
  EXPECT_EQ(m.name, "plain law");
}

// Beyond the extension's reach too (by more than the tolerance), σc is out
// of reach either way and the plain law is kept; within it, the extension.
TEST(StrengthModel, ATargetBeyondBothReachesKeepsThePlainLaw) {
  const StrengthReach both{3.0, "relations_2d.csv", 20.0, "relations_moment_2d.csv"};
  const LawSchema& s = law_schema("cimne_bonded");
  const StrengthModel m = choose_strength_model(s, kPlain, 63.0, ExtensionMode::automatic, both, 0.05);
  EXPECT_FALSE(m.extended);
  EXPECT_EQ(m.params.count("kr"), 0u);
  EXPECT_THAT(m.reason, ::testing::HasSubstr("and the largest of the extension's table, 20 (relations_moment_2d.csv)"));
  EXPECT_TRUE(choose_strength_model(s, kPlain, 20.9, ExtensionMode::automatic, both, 0.05).extended);  // ≤ 21
  EXPECT_FALSE(choose_strength_model(s, kPlain, 21.1, ExtensionMode::automatic, both, 0.05).extended);
  EXPECT_TRUE(choose_strength_model(s, kPlain, 63.0, ExtensionMode::on, both, 0.05).extended);
}

TEST(StrengthModel, TheMaterialsOwnExtensionValuesAreKept) {
  LawParams p = kPlain;
  p["kr"] = 0.5;
  const StrengthModel m =
      choose_strength_model(law_schema("cimne_bonded"), p, 2.0, ExtensionMode::automatic, kReach, 0.05);
  EXPECT_TRUE(m.extended);  // asked for by the material, whatever the ratio
  EXPECT_EQ(m.params.at("kr"), 0.5);
  EXPECT_EQ(m.params.at("mr"), 10.0);
  EXPECT_THAT(m.reason, ::testing::HasSubstr("kr = 0.5"));
  p["kr"] = 0.0;  // the default: off, not asked for
  EXPECT_FALSE(choose_strength_model(law_schema("cimne_bonded"), p, 2.0, ExtensionMode::automatic, kReach, 0.05).extended);
}

TEST(StrengthModel, ModesForceTheChoice) {
  LawParams p = kPlain;
  p["kr"] = 2.0;
  const StrengthModel off = choose_strength_model(law_schema("cimne_bonded"), p, 21.5, ExtensionMode::off, kReach, 0.05);
  EXPECT_FALSE(off.extended);
  EXPECT_EQ(off.params.count("kr"), 0u);  // back to the law's default: no moments
  const StrengthModel on = choose_strength_model(law_schema("cimne_bonded"), kPlain, 2.0, ExtensionMode::on, kReach, 0.05);
  EXPECT_TRUE(on.extended);
  // No reach known: automatic keeps the plain law and says why.
  const StrengthModel unknown =
      choose_strength_model(law_schema("cimne_bonded"), kPlain, 21.5, ExtensionMode::automatic, {}, 0.05);
  EXPECT_FALSE(unknown.extended);
  EXPECT_THAT(unknown.reason, ::testing::HasSubstr("no relation table"));
}

TEST(StrengthModel, ALawWithoutExtensionStaysPlainOrIsRefused) {
  const LawSchema& hertz = law_schema("hertz_mindlin");
  const StrengthModel m = choose_strength_model(hertz, {}, 21.5, ExtensionMode::automatic, kReach, 0.05);
  EXPECT_FALSE(m.extended);
  EXPECT_THAT(m.reason, ::testing::HasSubstr("has no strength extension"));
  EXPECT_THAT([&] { choose_strength_model(hertz, {}, 21.5, ExtensionMode::on, kReach, 0.05); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("hertz_mindlin")));
  EXPECT_THAT([] { parse_extension_mode("yes"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("expected auto, on or off")));
}

}  // namespace
}  // namespace demlab
