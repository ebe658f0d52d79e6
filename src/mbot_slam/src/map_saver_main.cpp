// map_saver: saves the map on /map to BASENAME.pgm + BASENAME.yaml in map_server's format, as
// ROS map_server's map_saver does (Debian has no map_server package), then exits.
//
// Usage      rosrun mbot_slam map_saver [-f BASENAME] [--occ PERCENT] [--free PERCENT]
//                                       [--timeout SECONDS] [map:=/other_map]
//            (flags and thresholds: mbot_core/common/map_saver_args.h; format:
//            mbot_core/common/map_io.h)
// Subscribes /map (nav_msgs/OccupancyGrid; latched publishers deliver at once)
// Exit code  0 when both files are written (each through a temporary file renamed into place,
//            so a reader never sees half a map); 1 with a message on bad arguments, no ROS master
//            or no map within --timeout (wall clock, default 60 s, 0 = forever), a malformed
//            grid, or a file that cannot be written.
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <cstdio>
#include <string>
#include <vector>

#include "mbot_core/common/map_io.h"
#include "mbot_core/common/map_saver_args.h"
#include "mbot_slam/map_conversion.h"

namespace {

constexpr double kPollS = 0.01;

// True when `deadline` (wall clock; zero = none) has passed.
bool expired(const ros::WallTime& deadline) {
  return !deadline.isZero() && ros::WallTime::now() > deadline;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "map_saver", ros::init_options::AnonymousName);
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  args.erase(args.begin());
  const mbot::common::MapSaverArgsResult parsed = mbot::common::parseMapSaverArgs(args);
  if (!parsed.ok) {
    std::fprintf(stderr, "map_saver: %s\n%s", parsed.error.c_str(), mbot::common::mapSaverUsage());
    return 1;
  }
  const mbot::common::MapSaverArgs& a = parsed.args;
  if (a.help) {
    std::fputs(mbot::common::mapSaverUsage(), stdout);
    return 0;
  }
  const ros::WallTime deadline =
      a.timeout_s > 0.0 ? ros::WallTime::now() + ros::WallDuration(a.timeout_s) : ros::WallTime();

  // roscpp would block (retrying for ever) on a missing master: look first.
  while (!ros::master::check()) {
    if (expired(deadline) || !ros::ok()) {
      std::fprintf(stderr, "map_saver: no ROS master at %s within %.0f s\n",
                   ros::master::getURI().c_str(), a.timeout_s);
      return 1;
    }
    ros::WallDuration(0.2).sleep();
  }

  ros::NodeHandle nh;
  nav_msgs::OccupancyGrid::ConstPtr received;
  const ros::Subscriber sub = nh.subscribe<nav_msgs::OccupancyGrid>(
      "map", 1, [&received](const nav_msgs::OccupancyGrid::ConstPtr& m) { received = m; });
  ROS_INFO("map_saver: waiting for the map on %s", sub.getTopic().c_str());
  while (!received && ros::ok() && !expired(deadline)) {
    ros::spinOnce();
    if (!received) ros::WallDuration(kPollS).sleep();
  }
  if (!received) {
    if (!ros::ok()) {
      ROS_ERROR("map_saver: interrupted before a map arrived on %s", sub.getTopic().c_str());
    } else {
      ROS_ERROR(
          "map_saver: no map on %s within %.1f s (is mbot_slam or map_server running? "
          "--timeout 0 waits for ever)",
          sub.getTopic().c_str(), a.timeout_s);
    }
    return 1;
  }
  ROS_INFO("map_saver: received a %u X %u map @ %.3f m/pix", received->info.width,
           received->info.height, received->info.resolution);

  mbot::common::OccupancyMap map;
  std::string error;
  if (!mbot_slam::fromOccupancyGrid(*received, &map, &error)) {
    ROS_ERROR("map_saver: the map on %s is malformed, nothing saved: %s", sub.getTopic().c_str(),
              error.c_str());
    return 1;
  }
  const std::string yaml_path = mbot::common::mapSaverYamlPath(a);
  if (!mbot::common::saveMap(yaml_path, map, a.save, &error)) {
    ROS_ERROR("map_saver: %s", error.c_str());
    return 1;
  }
  ROS_INFO("map_saver: wrote %s.pgm and %s (free 0..%d, occupied >= %d)", a.basename.c_str(),
           yaml_path.c_str(), a.save.free_max_percent, a.save.occupied_min_percent);
  return 0;
}
