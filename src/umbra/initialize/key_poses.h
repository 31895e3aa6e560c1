// The key pose library of the automatic initialisation (not in the thesis; its open problem,
// 7.2, proposes detecting "distinct keyposes that are well-suited for initialization" and
// optimising from there). Each key pose is a pose of the `tracking` set with the pelvis at the
// origin and heading 0 (facing world +x); the initialisation places it on the floor at the
// visual hull's footprint, turns it through several headings and refines the best.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "umbra/body/body_model.h"

namespace umbra::initialize {

struct KeyPose {
  std::string name;      // "standing", "walking-left", ...
  Eigen::VectorXd pose;  // tracking set; BEC.x/y/z = 0 and BEC.rt = 0 (heading)
};

// standing, walking-left (left foot forward), walking-right, seated, arms-raised (both arms
// overhead), arms-out (both arms stretched sideways), left-arm-raised, right-arm-raised,
// arms-forward (both reaching forwards at shoulder height) and bent-over. Every pose is within
// the joint limits of the tracking set.
const std::vector<KeyPose>& KeyPoses();

// `key` turned to `heading` (radians about world z, 0 = facing +x) and moved so that the pelvis
// is at (x, y) on the floor and the lowest surface vertex of `model` touches floor_z.
Eigen::VectorXd PlaceKeyPose(const body::BodyModel& model, const Eigen::VectorXd& key,
                             double heading, const Eigen::Vector2d& pelvis_xy, double floor_z);

}  // namespace umbra::initialize
