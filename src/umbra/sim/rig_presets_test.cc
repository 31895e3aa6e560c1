// Rig presets: camera placement constraints of 4.6.1.1 and the capture volume kept in view.
#include "umbra/sim/rig_presets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/util/error.h"

namespace umbra::sim {
namespace {

// A standing subject and the walk-circle's ~4 m floor area, off the origin.
std::vector<Volume> TestVolumes() {
  return {Volume{{-400, -450, 0}, {400, 450, 1900}}, Volume{{-1700, -2500, 0}, {2300, 1400, 2000}}};
}

TEST(RigPresets, KeepTheVolumeInViewWithAMargin) {
  for (const std::string& name : RigPresetNames()) {
    for (const Volume& v : TestVolumes()) {
      const camera::Rig rig = MakeRigPreset(name, v);
      ASSERT_FALSE(rig.empty());
      const camera::Camera& c = rig[0];
      const double margin = kViewMarginFraction * std::min(c.width(), c.height()) - 0.5;
      EXPECT_GE(VolumeViewMarginPx(rig, v), margin) << name;
      for (const camera::Camera& cam : rig) {
        // Tight on at least one side (the focal length is as long as fits), field of view at
        // most 90 deg horizontally.
        EXPECT_GE(cam.fx(), 0.5 * cam.width() - 1e-9) << name << " " << cam.name();
        EXPECT_NEAR(cam.ToCamera(v.Centre()).head<2>().norm(), 0.0, 1e-6) << "aims at the centre";
      }
    }
  }
}

TEST(RigPresets, ThesisSetsAreSpreadAndNeverOpposite) {
  for (const char* name : {"thesis-low3", "thesis-ceiling3", "thesis-6"}) {
    for (const Volume& v : TestVolumes()) {
      const camera::Rig rig = MakeRigPreset(name, v);
      EXPECT_EQ(rig.size(), std::string(name) == "thesis-6" ? 6u : 3u);
      for (std::size_t i = 0; i < rig.size(); ++i) {
        EXPECT_EQ(rig[i].width(), 384);
        EXPECT_EQ(rig[i].height(), 288);
        for (std::size_t j = i + 1; j < rig.size(); ++j) {
          const double d = AzimuthDifferenceDeg(CameraAzimuthDeg(rig[i], v.Centre()),
                                                CameraAzimuthDeg(rig[j], v.Centre()));
          EXPECT_GE(d, 30.0) << name << " " << i << "," << j;
          EXPECT_GE(std::abs(d - 180.0), 20.0) << name << " " << i << "," << j;
        }
      }
    }
  }
  const Volume v = TestVolumes()[0];
  for (const camera::Camera& c : MakeRigPreset("thesis-low3", v)) {
    EXPECT_NEAR(c.Centre().z(), 1000.0, 1e-9);         // hip height
    EXPECT_LT(std::abs(c.ViewDirection().z()), 0.05);  // nearly parallel to the ground
  }
  for (const camera::Camera& c : MakeRigPreset("thesis-ceiling3", v)) {
    EXPECT_NEAR(c.Centre().z(), 2600.0, 1e-9);
    EXPECT_LT(c.ViewDirection().z(), -0.2);  // looking down
  }
}

TEST(RigPresets, OtherPresetsAndResolution) {
  const Volume v = TestVolumes()[0];
  const camera::Rig he = MakeRigPreset("humaneva4", v);
  ASSERT_EQ(he.size(), 4u);
  EXPECT_EQ(he[0].width(), 640);
  EXPECT_EQ(he[0].height(), 480);
  const camera::Rig kitchen = MakeRigPreset("kitchen4", v);
  ASSERT_EQ(kitchen.size(), 4u);
  for (const camera::Camera& c : kitchen) {
    EXPECT_EQ(c.width(), 384);
    EXPECT_GT(c.Centre().z(), 2500.0);
  }
  const camera::Rig hd = MakeRigPreset("thesis-low3", v, camera::ImageSize{1920, 1080});
  EXPECT_EQ(hd[2].width(), 1920);
  EXPECT_EQ(hd[2].height(), 1080);
  EXPECT_GE(VolumeViewMarginPx(hd, v), kViewMarginFraction * 1080 - 0.5);
}

TEST(RigPresets, RefusesUnknownNamesAndSizes) {
  const Volume v = TestVolumes()[0];
  EXPECT_THAT(
      [&] {
        try {
          MakeRigPreset("thesis-9", v);
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string("no error");
      }(),
      ::testing::AllOf(::testing::HasSubstr("--rig"), ::testing::HasSubstr("thesis-low3")));
  EXPECT_THROW(MakeRigPreset("thesis-low3", v, camera::ImageSize{3840, 2160}), InputError);
  EXPECT_THROW(MakeRigPreset("thesis-low3", v, camera::ImageSize{0, 10}), InputError);
}

}  // namespace
}  // namespace umbra::sim
