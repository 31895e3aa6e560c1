// Bad arguments to the silhouette renderer: a level-of-detail tolerance that is negative or not
// a number (it comes from a command-line option) throws umbra::InputError naming it.
#include <gtest/gtest.h>

#include <limits>

#include "umbra/body/body_model.h"
#include "umbra/render/silhouette.h"
#include "umbra/testing/shared_data.h"

namespace umbra::render {
namespace {

using umbra::testing::InputErrorOf;

TEST(SilhouetteRendererBadArgTest, RejectsNegativeOrNonFiniteTolerance) {
  const body::BodyModel model;
  EXPECT_EQ(
      InputErrorOf([&] { SilhouetteRenderer(model.surface(), -0.5f); }),
      "renderer, detail_tolerance_px: expected a non-negative number of pixels, got -0.500000");
  EXPECT_NE(InputErrorOf([&] {
              SilhouetteRenderer(model.surface(), std::numeric_limits<float>::quiet_NaN());
            }),
            "");
  EXPECT_NE(InputErrorOf([&] {
              SilhouetteRenderer(model.surface(), std::numeric_limits<float>::infinity());
            }),
            "");
  EXPECT_NO_THROW(SilhouetteRenderer(model.surface(), 0.0f));
}

}  // namespace
}  // namespace umbra::render
