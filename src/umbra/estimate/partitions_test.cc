// The 11 partitions of 4.6.1.3 as shipped in data/schedules/partitions.toml.
#include "umbra/estimate/partitions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/body/skeleton.h"
#include "umbra/estimate/strategy.h"

namespace umbra::estimate {
namespace {

using ::testing::ElementsAre;
using ::testing::UnorderedElementsAreArray;

std::vector<PartitionDef> Shipped() {
  return ParsePartitions(BuiltinScheduleFile("partitions.toml"), "builtin:partitions.toml");
}

std::vector<std::string> Names(const body::ParameterSet& set, const Partition& p) {
  std::vector<std::string> out;
  for (int i : p.params) out.push_back(set.parameter(i).name);
  return out;
}

body::PartMask Mask(std::initializer_list<int> parts) {
  body::PartMask m;
  for (int p : parts) m.set(p);
  return m;
}

TEST(Partitions, ElevenPartitionsCoverTheTrackingSetOnce) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const PartitionTable t(Shipped(), set, "partitions.toml");
  ASSERT_EQ(t.partitions().size(), 11u);
  std::vector<int> count(set.size(), 0);
  for (const Partition& p : t.partitions()) {
    EXPECT_FALSE(p.params.empty()) << p.name;
    for (int i : p.params) ++count[i];
  }
  for (int i = 0; i < set.size(); ++i) EXPECT_EQ(count[i], 1) << set.parameter(i).name;
  EXPECT_TRUE(t.Uncovered().empty());
  for (const char* name : {"lower_torso", "upper_torso", "upper_leg_left", "lower_leg_left",
                           "upper_leg_right", "lower_leg_right", "upper_arm_left", "lower_arm_left",
                           "upper_arm_right", "lower_arm_right", "head"})
    EXPECT_NE(t.Find(name), nullptr) << name;
}

TEST(Partitions, UpperArmTorsionBelongsToTheForearm) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const PartitionTable t(Shipped(), set, "partitions.toml");
  EXPECT_THAT(Names(set, *t.Find("upper_arm_left")), ElementsAre("OAL.rn", "OAL.rb"));
  EXPECT_THAT(Names(set, *t.Find("lower_arm_left")), ElementsAre("OAL.rt", "UAL.rt", "UAL.rn"));
  EXPECT_THAT(Names(set, *t.Find("lower_arm_right")), ElementsAre("OAR.rt", "UAR.rt", "UAR.rn"));
  EXPECT_THAT(Names(set, *t.Find("upper_leg_right")), ElementsAre("OSR.rn", "OSR.rb"));
  EXPECT_THAT(Names(set, *t.Find("lower_leg_right")), ElementsAre("OSR.rt", "USR.rt", "USR.rn"));
  EXPECT_THAT(Names(set, *t.Find("head")), ElementsAre("HS.qt", "HS.qn", "HS.qb"));
  EXPECT_EQ(t.Find("lower_torso")->params.size(), 9u);  // root 6 + LS 3
  EXPECT_EQ(t.Find("upper_torso")->params.size(), 9u);  // US 3 + shoulder blades 6
}

TEST(Partitions, DrawnPartsFollowTheParameters) {
  using namespace body;
  const PartitionTable t(Shipped(), ParameterSet::Tracking(), "partitions.toml");
  EXPECT_EQ(t.Find("lower_torso")->parts, Mask({kBEC, kULW, kOLW}));
  EXPECT_EQ(t.Find("upper_torso")->parts, Mask({kUBW, kOBW, kUHW, kBRK, kSBL, kSBR}));
  EXPECT_EQ(t.Find("head")->parts, Mask({kOHW, kKO, kSEH}));
  EXPECT_EQ(t.Find("upper_leg_left")->parts, Mask({kOSL}));
  // The thigh torsion moves the thigh too; the foot has no parameters in `tracking`.
  EXPECT_EQ(t.Find("lower_leg_left")->parts, Mask({kOSL, kUSL, kFUL, kFBL}));
  EXPECT_EQ(t.Find("upper_arm_right")->parts, Mask({kOAR}));
  EXPECT_EQ(t.Find("lower_arm_right")->parts, Mask({kOAR, kUAR, kHAR, kFIR}));
  PartMask all;
  for (const Partition& p : t.partitions()) all |= p.parts;
  EXPECT_TRUE(all.all());
}

TEST(Partitions, OneFileServesEverySet) {
  using namespace body;
  const PartitionTable full(Shipped(), ParameterSet::Full(), "partitions.toml");
  EXPECT_TRUE(full.Uncovered().empty());
  EXPECT_EQ(full.Find("lower_leg_left")->params.size(), 5u);  // + ankle rt, rb
  EXPECT_EQ(full.Find("lower_arm_left")->params.size(), 6u);  // + wrist rn, rb, fingers rn
  const PartitionTable upright(Shipped(), ParameterSet::Upright(), "partitions.toml");
  EXPECT_TRUE(upright.Uncovered().empty());
  EXPECT_EQ(upright.Find("lower_torso")->params.size(), 6u);  // no lower spine
  // The fixed lower spine follows the pelvis.
  EXPECT_EQ(upright.Find("lower_torso")->parts, Mask({kBEC, kULW, kOLW}));
  const PartitionTable raw(Shipped(), ParameterSet::Raw(), "partitions.toml");
  EXPECT_FALSE(raw.Uncovered().empty());  // raw spine axes are named per part
}

TEST(Partitions, ExplicitPartsOverrideTheRule) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const PartitionTable t({{"legs", {"OSL.rn", "OSR.rn"}, {"OSL", "OSR", "USL", "USR"}}}, set,
                         "inline");
  EXPECT_EQ(t.partitions()[0].parts, Mask({body::kOSL, body::kOSR, body::kUSL, body::kUSR}));
  EXPECT_EQ(t.Uncovered().size(), static_cast<size_t>(set.size() - 2));
  EXPECT_EQ(t.PartsOf({set.Find("USL.rn")}), Mask({body::kUSL, body::kFUL, body::kFBL}));
}

}  // namespace
}  // namespace umbra::estimate
