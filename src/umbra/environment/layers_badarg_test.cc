#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "umbra/environment/layers.h"
#include "umbra/util/error.h"

namespace umbra::environment {
namespace {

using ::testing::HasSubstr;

TEST(PolygonMaskBadArg, RefusesPolygonsOfFewerThanThreePoints) {
  try {
    PolygonMask({{{0, 0}, {5, 5}}}, 10, 10, "capture.toml camera c1 blocking");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera c1 blocking"));
    EXPECT_THAT(e.what(), HasSubstr("polygon 0"));
    EXPECT_THAT(e.what(), HasSubstr("at least 3 points"));
  }
}

TEST(PolygonMaskBadArg, RefusesNonFiniteCoordinates) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(PolygonMask({{{0, 0}, {5, 0}, {5, 5}}, {{0, 0}, {nan, 1}, {2, 2}}}, 10, 10, "x"),
               InputError);
  EXPECT_THROW(PolygonMask({{{0, 0}, {1e9, 0}, {5, 5}}}, 10, 10, "x"), InputError);
}

TEST(ApplyLayersBadArg, RefusesMasksOfDifferentSizes) {
  EXPECT_THROW(ApplyLayers(image::Mask(10, 10), image::Mask::Full(10, 9), image::Mask()),
               InputError);
  EXPECT_THROW(ApplyLayers(image::Mask(10, 10), image::Mask(), image::Mask(9, 10)), InputError);
}

}  // namespace
}  // namespace umbra::environment
