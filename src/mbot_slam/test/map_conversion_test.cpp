// nav_msgs/OccupancyGrid <-> OccupancyMap: the round trip keeps every cell and the origin; a
// malformed grid from a topic is refused with the field named.
#include "mbot_slam/map_conversion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

mbot::common::OccupancyMap smallMap() {
  mbot::common::OccupancyMap map;
  map.width = 3;
  map.height = 2;
  map.resolution_m = 0.05;
  map.origin_x_m = -1.25;
  map.origin_y_m = 0.5;
  map.origin_yaw_rad = 0.4;
  map.cells = {-1, 0, 100, 42, -7, 127};
  return map;
}

TEST(MapConversion, RoundTripKeepsCellsAndOrigin) {
  const mbot::common::OccupancyMap map = smallMap();
  ros::Time stamp;
  stamp.fromSec(12.5);
  const nav_msgs::OccupancyGrid msg = mbot_slam::toOccupancyGrid(map, "world", stamp);
  EXPECT_EQ(msg.header.frame_id, "world");
  EXPECT_EQ(msg.header.stamp, stamp);
  EXPECT_EQ(msg.info.map_load_time, stamp);
  EXPECT_EQ(msg.info.width, 3u);
  EXPECT_EQ(msg.info.height, 2u);
  EXPECT_FLOAT_EQ(msg.info.resolution, 0.05f);
  EXPECT_NEAR(msg.info.origin.orientation.z, std::sin(0.2), 1e-12);
  EXPECT_NEAR(msg.info.origin.orientation.w, std::cos(0.2), 1e-12);
  EXPECT_EQ(msg.data, map.cells);

  mbot::common::OccupancyMap back;
  std::string error;
  ASSERT_TRUE(mbot_slam::fromOccupancyGrid(msg, &back, &error)) << error;
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_NEAR(back.resolution_m, 0.05, 1e-7);  // float in the message
  EXPECT_DOUBLE_EQ(back.origin_x_m, -1.25);
  EXPECT_DOUBLE_EQ(back.origin_y_m, 0.5);
  EXPECT_NEAR(back.origin_yaw_rad, 0.4, 1e-12);
  EXPECT_EQ(back.cells, map.cells);
}

TEST(MapConversion, UnsetOrientationIsYawZero) {
  nav_msgs::OccupancyGrid msg = mbot_slam::toOccupancyGrid(smallMap(), "map", ros::Time());
  msg.info.origin.orientation = geometry_msgs::Quaternion();
  msg.info.origin.orientation.w = 0.0;  // all four zero
  mbot::common::OccupancyMap back;
  std::string error;
  ASSERT_TRUE(mbot_slam::fromOccupancyGrid(msg, &back, &error)) << error;
  EXPECT_EQ(back.origin_yaw_rad, 0.0);
}

TEST(MapConversion, MalformedGridsAreRefusedNamingTheField) {
  const nav_msgs::OccupancyGrid good = mbot_slam::toOccupancyGrid(smallMap(), "map", ros::Time());
  struct Case {
    nav_msgs::OccupancyGrid msg;
    std::string expect;
  };
  std::vector<Case> cases;
  nav_msgs::OccupancyGrid m = good;
  m.data.pop_back();
  cases.push_back({m, "info.width x info.height = 3 x 2 = 6 cells, but data holds 5"});
  m = good;
  m.info.width = 0;
  cases.push_back({m, "the grid is 0 x 2 cells"});
  m = good;
  m.info.width = m.info.height = 0xFFFFFFFFu;  // 2^64 cells: no overflow, refused on the sides
  cases.push_back({m, "the grid is 4294967295 x 4294967295 cells"});
  m = good;
  m.info.resolution = std::numeric_limits<float>::quiet_NaN();
  cases.push_back({m, "info.resolution = nan must be finite and > 0"});
  m = good;
  m.info.resolution = -0.05f;
  cases.push_back({m, "info.resolution = -0.05"});
  m = good;
  m.info.origin.position.x = std::numeric_limits<double>::infinity();
  cases.push_back({m, "info.origin: position.x = inf is not finite"});
  m = good;
  m.info.origin.orientation.x = 0.7071;  // rolled 90 degrees
  m.info.origin.orientation.z = 0.0;
  m.info.origin.orientation.w = 0.7071;
  cases.push_back({m, "info.origin: orientation tilted"});
  for (const Case& c : cases) {
    mbot::common::OccupancyMap out;
    std::string error;
    EXPECT_FALSE(mbot_slam::fromOccupancyGrid(c.msg, &out, &error)) << c.expect;
    EXPECT_NE(error.find(c.expect), std::string::npos) << "error: " << error;
    EXPECT_EQ(out.width, 0) << "output touched on error";
  }
}

}  // namespace
