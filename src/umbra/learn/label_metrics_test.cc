// Precision, recall (Eq. 6.12), accuracy and the confusion matrix on a hand-computed example.
#include "umbra/learn/label_metrics.h"

#include <gtest/gtest.h>

#include "umbra/testing/shared_data.h"

namespace umbra::learn {
namespace {

TEST(LabelMetrics, HandComputedConfusionMatrix) {
  // truth:    a a a a b b b c c -  (the last frame unlabelled: not counted)
  // estimate: a a b u b b a c b a
  const std::vector<std::string> truth = {"a", "a", "a", "a", "b", "b", "b", "c", "c", ""};
  const std::vector<std::string> est = {"a", "a", "b", "unknown", "b", "b", "a", "c", "b", "a"};
  const LabelEvaluation e = EvaluateLabels(truth, est, "trunk");
  EXPECT_EQ(e.frames, 9);
  EXPECT_EQ(e.correct, 5);
  EXPECT_DOUBLE_EQ(e.accuracy(), 5.0 / 9);
  ASSERT_EQ(e.rows, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(e.columns, (std::vector<std::string>{"a", "b", "c", "unknown"}));
  Eigen::MatrixXi expected(3, 4);
  expected << 2, 1, 0, 1,  //
      1, 2, 0, 0,          //
      0, 1, 1, 0;
  EXPECT_EQ(e.confusion, expected);
  ASSERT_EQ(e.classes.size(), 3u);
  // a: TP 2, FP 1 (a b estimated a), FN 2.
  EXPECT_EQ(e.classes[0].tp, 2);
  EXPECT_EQ(e.classes[0].fp, 1);
  EXPECT_EQ(e.classes[0].fn, 2);
  EXPECT_DOUBLE_EQ(e.classes[0].precision(), 2.0 / 3);
  EXPECT_DOUBLE_EQ(e.classes[0].recall(), 2.0 / 4);
  // b: TP 2, FP 2, FN 1.
  EXPECT_DOUBLE_EQ(e.classes[1].precision(), 2.0 / 4);
  EXPECT_DOUBLE_EQ(e.classes[1].recall(), 2.0 / 3);
  // c: TP 1, FP 0, FN 1.
  EXPECT_DOUBLE_EQ(e.classes[2].precision(), 1.0);
  EXPECT_DOUBLE_EQ(e.classes[2].recall(), 0.5);
  EXPECT_EQ(ToJson(e)["accuracy"], 5.0 / 9);
  const std::string table = ConfusionTable(e);
  EXPECT_NE(table.find("| a | 2 (50 %) | 1 (25 %) | 0 | 1 (25 %) |"), std::string::npos) << table;
}

TEST(LabelMetrics, EstimatesOfClassesTheTruthLacksAreFalsePositives) {
  const LabelEvaluation e = EvaluateLabels({"a", "a"}, {"a", "z"});
  ASSERT_EQ(e.columns, (std::vector<std::string>{"a", "z", "unknown"}));
  ASSERT_EQ(e.classes.size(), 2u);
  EXPECT_EQ(e.classes[1].label, "z");
  EXPECT_EQ(e.classes[1].fp, 1);
  EXPECT_EQ(e.classes[1].truth_frames, 0);
}

TEST(LabelMetrics, FramesAreMatchedByNumber) {
  FrameLabels truth, est;
  truth.tracks = est.tracks = {"activity"};
  truth.frames = {0, 1, 2, 3};
  truth.labels = {{"a", "a", "b", "b"}};
  est.frames = {1, 2, 3, 4};
  est.labels = {{"a", "b", "a", "a"}};
  const auto e = EvaluateFrameLabels(truth, est, "activity", "est.csv");
  EXPECT_EQ(e.frames, 4);
  EXPECT_EQ(e.correct, 2);  // frame 0 is missing in the estimate: unknown
  EXPECT_EQ(e.confusion(0, 2), 1);
}

TEST(LabelMetrics, ConfusionImageIsWritten) {
  const auto dir = testing::ScratchDir("confusion_image");
  const LabelEvaluation e = EvaluateLabels({"walk", "walk", "turn"}, {"walk", "turn", "turn"});
  WriteConfusionImage(e, dir / "c.png");
  EXPECT_GT(std::filesystem::file_size(dir / "c.png"), 500u);
}

}  // namespace
}  // namespace umbra::learn
