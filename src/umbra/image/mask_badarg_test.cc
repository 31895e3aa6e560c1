// Bad arguments to the mask functions: mismatched sizes (masks come from user data) and
// negative sizes or radii throw umbra::InputError with a clear message; spans outside the image
// are clipped, never an error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <opencv2/core.hpp>

#include "umbra/image/components.h"
#include "umbra/image/foreground_index.h"
#include "umbra/image/mask.h"
#include "umbra/image/morphology.h"
#include "umbra/image/row_spans.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::image {
namespace {

using ::testing::HasSubstr;

using umbra::testing::InputErrorOf;

TEST(MaskBadArgTest, BinaryOpsRejectDifferentSizes) {
  const Mask a(384, 288), b(640, 480);
  const std::string expected = "mask: sizes 384x288 and 640x480 differ";
  EXPECT_EQ(InputErrorOf([&] { And(a, b); }), expected);
  EXPECT_EQ(InputErrorOf([&] { Or(a, b); }), expected);
  EXPECT_EQ(InputErrorOf([&] { Diff(a, b); }), expected);
  EXPECT_EQ(InputErrorOf([&] { Xor(a, b); }), expected);
  EXPECT_EQ(InputErrorOf([&] { CountAnd(a, b); }), expected);
  EXPECT_EQ(InputErrorOf([&] { CountXor(a, b); }), expected);
  // Same area, transposed.
  EXPECT_THAT(InputErrorOf([] { And(Mask(10, 20), Mask(20, 10)); }),
              HasSubstr("sizes 10x20 and 20x10 differ"));
}

TEST(MaskBadArgTest, NegativeSizes) {
  EXPECT_EQ(InputErrorOf([] { Mask(-1, 5); }), "mask: size -1x5 is negative");
  EXPECT_THAT(InputErrorOf([] { Mask::Full(5, -2); }), HasSubstr("is negative"));
  EXPECT_EQ(InputErrorOf([] { RowSpans(3, -1); }), "spans: size 3x-1 is negative");
}

TEST(MaskBadArgTest, FromMatRejectsOtherTypes) {
  EXPECT_THAT(InputErrorOf([] { Mask::FromMat(cv::Mat(4, 4, CV_8UC3), "cam1/fg.png"); }),
              HasSubstr("cam1/fg.png: expected a single-channel 8-bit image"));
  EXPECT_THAT(InputErrorOf([] { Mask::FromMat(cv::Mat(4, 4, CV_32FC1)); }),
              HasSubstr("mask: expected a single-channel 8-bit image"));
  EXPECT_THAT(InputErrorOf([] { Mask::FromMat(cv::Mat(4, 4, CV_16UC1)); }), HasSubstr("CV_8UC1"));
}

TEST(MaskBadArgTest, NegativeRadius) {
  const Mask a = Mask::Full(8, 8);
  const std::string expected = "mask: structuring element radius -1 is negative";
  for (StructuringElement shape : {StructuringElement::kSquare, StructuringElement::kDisc}) {
    EXPECT_EQ(InputErrorOf([&] { Dilate(a, -1, shape); }), expected);
    EXPECT_EQ(InputErrorOf([&] { Erode(a, -1, shape); }), expected);
    EXPECT_EQ(InputErrorOf([&] { Open(a, -1, shape); }), expected);
    EXPECT_EQ(InputErrorOf([&] { Close(a, -1, shape); }), expected);
  }
}

TEST(MaskBadArgTest, FillWithSpansOfAnotherSize) {
  Mask m(20, 10);
  RowSpans s(10, 20);
  EXPECT_EQ(InputErrorOf([&] { m.Fill(s); }), "mask: sizes 20x10 and 10x20 differ");
}

TEST(MaskBadArgTest, ForegroundIndexSizes) {
  ForegroundIndex idx;
  EXPECT_EQ(InputErrorOf([&] { idx.Build(Mask(384, 288), Mask(640, 480)); }),
            "mask: sizes 384x288 and 640x480 differ");
  EXPECT_THAT(InputErrorOf([&] { idx.Build(Mask(70000, 1)); }), HasSubstr("exceeds 65535"));
  idx.Build(Mask(384, 288));
  RowSpans s(640, 480);
  s.Normalize();
  EXPECT_EQ(InputErrorOf([&] { XorCount(s, idx); }), "spans: sizes 640x480 and 384x288 differ");
  EXPECT_EQ(InputErrorOf([&] { XorCountUnblocked(s, idx); }),
            "spans: sizes 640x480 and 384x288 differ");
  UnionScratch bits;
  EXPECT_EQ(InputErrorOf([&] { CountShapeOfUnion(s, idx, bits); }),
            "spans: sizes 640x480 and 384x288 differ");
}

TEST(MaskBadArgTest, SpansOutsideTheImageAreClipped) {
  // Documented behaviour: the parts outside the image are dropped, nothing throws.
  RowSpans s(10, 4);
  s.Add(-5, 0, 10);
  s.Add(4, 0, 10);
  s.Add(1, -100, 3);
  s.Add(2, 8, 100);
  s.Add(3, 20, 30);
  s.Add(3, 5, 2);  // reversed: empty
  s.Normalize();
  EXPECT_EQ(s.Count(), 3 + 2);
  const ForegroundIndex idx(Mask::Full(10, 4));
  EXPECT_EQ(XorCount(s, idx), 40 - 5);
  Mask m(10, 4);
  m.Fill(-1, 0, 10);
  m.Fill(0, 9, 1000);
  m.Fill(1, -7, -1);
  EXPECT_EQ(m.Count(), 1);
  EXPECT_FALSE(m.Get(-1, 0));
  EXPECT_FALSE(m.Get(0, 100));
}

TEST(MaskBadArgTest, SmallOrNegativeMinAreaKeepsEverything) {
  const Mask a = Mask::Full(5, 5);
  EXPECT_EQ(RemoveSmallComponents(a, -3), a);
  EXPECT_EQ(RemoveSmallComponents(a, 0), a);
}

}  // namespace
}  // namespace umbra::image
