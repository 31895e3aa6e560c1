// Internal to learn/: where a parameter set keeps the root's free translation and rotation, which
// the prediction and the sequence code treat apart from the joint angles.
#pragma once

#include <string>

#include "umbra/body/pose.h"
#include "umbra/util/error.h"

namespace umbra::learn {

struct RootIndex {
  int t[3];  // BEC.x, BEC.y, BEC.z
  int r[3];  // BEC.rt, BEC.rn, BEC.rb
};

// UMBRA_CHECKs that the set frees all six.
inline RootIndex RootIndexOf(const body::ParameterSet& set) {
  RootIndex idx;
  for (int a = 0; a < 3; ++a) {
    idx.t[a] = set.Find(std::string("BEC.") + "xyz"[a]);
    idx.r[a] = set.Find(std::string("BEC.r") + "tnb"[a]);
    UMBRA_CHECK(idx.t[a] >= 0 && idx.r[a] >= 0, "parameter set without a free root");
  }
  return idx;
}

}  // namespace umbra::learn
