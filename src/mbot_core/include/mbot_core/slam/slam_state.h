// What a restarted mbot_slam resumes from: the map being built (log odds, so mapping goes on
// exactly where it stopped), the pose and map -> odom, stamped with the ROS time and the roscore
// run it was taken in. Saved atomically (a kill -9 mid-save leaves the previous file), read
// back with every field checked: a truncated, corrupt or foreign file is refused with a reason.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {

struct SlamSnapshot {
  std::string mode;              // slamModeName() of the system that took it
  std::string run_id;            // the roscore's /run_id (a respawn sees the same one)
  double stamp_s = 0.0;          // ROS time of the last scan in it
  geometry::Pose2D pose;         // base in map
  geometry::Pose2D map_to_odom;  // the correction SLAM published
  bool has_grid = false;         // kSlam / kMapping: the grid below is the map
  common::LogOddsGridOptions grid;
  std::vector<float> log_odds;    // row-major, grid.width_cells * grid.height_cells
  std::vector<uint8_t> observed;  // 0/1 per cell
};

// Binary encoding: magic, version, fields, a 64-bit FNV-1a checksum of everything before it.
std::string encodeSlamSnapshot(const SlamSnapshot& snapshot);
// False with *error naming the problem (bad magic/version/checksum, truncated, sizes that do
// not match the grid, non-finite poses or grid geometry); *out is then untouched.
bool decodeSlamSnapshot(const std::string& bytes, SlamSnapshot* out, std::string* error);

bool saveSlamSnapshot(const std::string& path, const SlamSnapshot& snapshot, std::string* error);
bool loadSlamSnapshot(const std::string& path, SlamSnapshot* out, std::string* error);

}  // namespace mbot::slam
