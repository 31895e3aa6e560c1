// Offline tracking of a finished recording (umbra track --offline; docs/tracking.md).
//
// Every lost frame of the forward tracking so far has been a search failure: the true pose
// explains the silhouettes better than the estimate (docs/experiments.md). A second pass that
// looks at the recording from the other end finds much of what the first missed. The offline
// mode runs
//   1. the forward pass (the plain tracking) into out/forward/,
//   2. a backward pass into out/backward/, from the last frame down, started from the forward
//      estimate of the last frame; before each frame, when the forward pass explained the frame
//      just finished better than the backward pass did, the backward pass restarts from the
//      forward estimate (with its velocity), so it follows the forward pass where that is good
//      and searches on its own where it is not;
//   3. per frame the estimate with the lower silhouette error (Eq. 4.26), smoothed (thesis 3.4)
//      around the frames where the choice switches pass or the motion breaks the velocity limits
//      of Table 3.4, into out/ (joints.csv, estimates.bin, stats.csv, motion.json/.bvh/.trc and
//      offline.csv: per frame both errors and the pass taken).
// Each pass writes its frames as it goes and resumes on its own (--resume); the merge is cheap
// and is redone on every run.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/io/capture.h"
#include "umbra/track/tracker.h"

namespace umbra::track {

// One pass's estimates of the run's frames, in frame order (index: frame - first frame).
struct PassEstimates {
  std::vector<Eigen::VectorXd> poses;
  std::vector<double> errors;  // the silhouette error of each estimate (FrameResult)
};

struct MergedMotion {
  std::vector<Eigen::VectorXd> poses;  // after smoothing
  std::vector<double> errors;          // of the chosen estimate, before smoothing
  std::vector<bool> from_backward;     // the chosen estimate came from the backward pass
  std::vector<bool> smoothed;          // the pose was replaced by its smoothed value
  int velocity_violations_before = 0;  // CountVelocityViolations of the chosen estimates
  int velocity_violations = 0;         // ... and of the result
};

// Frames t >= 1 of `poses` (vectors of `set`) whose change from frame t-1 exceeds the
// biomechanical inter-frame limit vmax / fps (Table 3.4; the pelvis's assumed maximum speed for
// the translation) in some parameter; root rotations compared on the circle.
int CountVelocityViolations(const body::ParameterSet& set, double fps,
                            const std::vector<Eigen::VectorXd>& poses);

// Step 3 above: per frame the pass with the lower error (the forward pass on a tie), then the
// temporal smoothing of thesis 3.4 (Eq. 3.29-3.43, window 5) applied to the frames within two
// of a switch between the passes or of a velocity violation. UMBRA_CHECKs that both passes hold
// the same, non-zero number of frames.
MergedMotion MergePasses(const body::BodyModel& model, const body::ParameterSet& set, double fps,
                         const PassEstimates& forward, const PassEstimates& backward);

// The offline mode of Track (TrackOptions::offline). Refuses (InputError) what it does not do
// yet: a self-trained motion model.
TrackSummary TrackOffline(const io::Capture& capture, const std::filesystem::path& out,
                          const TrackOptions& options,
                          const std::function<void(const FrameReport&)>& progress = {});

}  // namespace umbra::track
