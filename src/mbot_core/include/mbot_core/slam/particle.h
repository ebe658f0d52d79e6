// One MCL hypothesis: a body pose in the map frame and its importance weight.
#pragma once

#include <vector>

#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {

struct Particle {
  geometry::Pose2D pose;  // base_link in the map frame (m, rad)
  double weight = 0.0;    // normalized over the particle set after every filter update
};

using ParticleVector = std::vector<Particle>;

}  // namespace mbot::slam
