// A laser scan prepared for mapping and localization: every usable ray as a segment in the
// robot's body frame at one reference time, whatever the scanner's geometry (360 deg RPLidar
// listed clockwise, 180 deg SICK, the simulator's counter-clockwise scan).
//
// The laser's mounting pose and, with de-skew, the robot's own motion during the sweep are
// already applied, so consumers (the mapper, the MCL sensor models) only transform the points
// by the body pose in the map frame at the reference time.
#pragma once

#include <vector>

namespace mbot::common {

struct LaserRay {
  // Where the ray starts (the laser's position when it fired), body frame at reference time (m).
  float origin_x = 0.0f;
  float origin_y = 0.0f;
  // Where it ends, same frame (m): the return point for a hit, else the point at the usable
  // maximum range along the ray (free space up to it, no obstacle).
  float end_x = 0.0f;
  float end_y = 0.0f;
  bool hit = false;
};

struct LaserRays {
  double stamp_s = 0.0;  // the reference time the body frame refers to (s)
  std::vector<LaserRay> rays;
  int rays_skipped = 0;  // NaN / -inf / below minimum range / non-finite geometry
};

}  // namespace mbot::common
