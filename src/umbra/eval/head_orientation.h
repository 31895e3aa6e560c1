// How far the head of an estimate is turned from the truth's (thesis 5.1: the silhouette of a
// head is round from every side, so shape alone cannot tell where the face points; the colour
// term is meant to). The head frame of a frame's joint points: x from the right to the left eye
// (KO000 -> KO00), z from the head joint towards the skull top (KO -> KO0) made orthogonal to x;
// the error is the angle of the rotation between the true and the estimated frames.
#pragma once

#include <string>
#include <vector>

#include "umbra/io/joint_track.h"

namespace umbra::eval {

struct HeadOrientationSummary {
  std::vector<int> frames;         // frames present in both tracks
  std::vector<double> errors_deg;  // per frame
  double mean_deg = 0;
  double median_deg = 0;
  double max_deg = 0;
};

// Throws InputError when a track lacks KO, KO0, KO00 or KO000 or the tracks share no frame.
HeadOrientationSummary CompareHeadOrientation(const io::JointTrack& truth,
                                              const io::JointTrack& estimate,
                                              const std::string& truth_name = "truth",
                                              const std::string& estimate_name = "estimate");

}  // namespace umbra::eval
