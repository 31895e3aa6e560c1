// Self-trained prediction (Alg. 6.1): re-rooting (Eq. 6.11), change detection, and a model that
// learns a walk while "tracking" it and predicts its next poses on the repetition.
#include "umbra/learn/prediction.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "umbra/sim/builtin_motion.h"

namespace umbra::learn::prediction_test {
namespace {

io::Motion Walk() { return sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale()); }

TEST(Prediction, RerootingKeepsTheRelativeMotion) {
  const io::Motion walk = Walk();
  const body::ParameterSet& set = *walk.set;
  const Eigen::VectorXd& current = walk.poses[100];
  const Eigen::VectorXd& matched = walk.poses[20];
  const Eigen::VectorXd& successor = walk.poses[22];
  const Eigen::VectorXd p = Reroot(set, current, matched, successor);
  // Eq. 6.11: H_c^-1 H'_p = H_i^-1 H_p.
  const Eigen::Isometry3d a = RootTransform(set, current).inverse() * RootTransform(set, p);
  const Eigen::Isometry3d b = RootTransform(set, matched).inverse() * RootTransform(set, successor);
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  // The joint angles are the successor's.
  for (int i = 6; i < set.size(); ++i) EXPECT_EQ(p[i], successor[i]);
  // Re-rooting on the match itself changes nothing.
  const Eigen::VectorXd same = Reroot(set, matched, matched, successor);
  EXPECT_LT((RootTransform(set, same).matrix() - RootTransform(set, successor).matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-6);
}

TEST(Prediction, ChangeDetectionCountsGreyDifferences) {
  ChangeDetector d(50, 271.0);  // 30 pixels at 384 x 288
  cv::Mat a(288, 384, CV_8U, cv::Scalar(0));
  EXPECT_TRUE(d.Moved({a}));  // the first frame
  EXPECT_FALSE(d.Moved({a.clone()}));
  cv::Mat b = a.clone();
  b(cv::Rect(10, 10, 5, 5)) = 255;  // 25 pixels: below eps_pc
  EXPECT_FALSE(d.Moved({b}));
  cv::Mat c = b.clone();
  c(cv::Rect(100, 100, 6, 6)) = 40;  // 36 pixels differ by 40 < eps_ad
  EXPECT_FALSE(d.Moved({c}));
  cv::Mat e = c.clone();
  e(cv::Rect(200, 100, 6, 6)) = 255;  // 36 pixels by 255
  EXPECT_TRUE(d.Moved({e}));
  EXPECT_EQ(d.changed()[0], 36);
}

TEST(Prediction, ALearnedWalkIsPredictedOnItsRepetition) {
  const io::Motion walk = Walk();
  const int n = walk.num_frames();
  SelfTrainedModel model(MotionGraph(), walk.fps);
  const JointComputer joints(*walk.set);
  int known = 0, good = 0;
  for (int f = 0; f < 2 * n; ++f) {
    const Eigen::VectorXd& truth = walk.poses[f % n];
    const Prediction p = model.Predict();
    FrameCase c = p.poses.empty() ? FrameCase::kUnknown : FrameCase::kKnown;
    int winner = -1;
    if (c == FrameCase::kKnown) {
      ++known;
      // The best predicted pose lies close to the true next pose.
      double best = 1e9;
      for (size_t k = 0; k < p.poses.size(); ++k) {
        const double d = MeanJointStep(joints.Compute(p.poses[k]), joints.Compute(truth));
        if (d < best) best = d, winner = p.vertices[k];
      }
      good += best < 15.0;
    }
    model.Observe(f, truth, c, winner);
  }
  // Unknown until the first vertices' delay has passed; from then on the gait cycles repeat
  // (within the first circle too, which is why the graph stays small) and are predicted.
  EXPECT_GT(model.graph().size(), 40);
  EXPECT_LT(model.graph().size(), n);
  EXPECT_GE(known, 2 * n - 4 * 25);
  EXPECT_GE(good, known * 95 / 100);
}

TEST(Prediction, NewVerticesWaitForTheirDelay) {
  const io::Motion walk = Walk();
  PredictionOptions o;
  o.update_delay_s = 2.0;
  SelfTrainedModel model(MotionGraph(), 25, o);
  for (int f = 0; f < 60; ++f) model.Observe(f, walk.poses[f], FrameCase::kUnknown);
  // Vertices from frame 6 on (a full history); those of the last 50 frames still wait.
  EXPECT_EQ(model.graph().size() + model.pending(), 60 - 6);
  EXPECT_EQ(model.pending(), 50);
  model.Flush();
  EXPECT_EQ(model.pending(), 0);
  EXPECT_EQ(model.graph().num_successor_edges(), model.graph().size() - 1);
}

}  // namespace
}  // namespace umbra::learn::prediction_test
