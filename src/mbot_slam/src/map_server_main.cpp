// map_server: serves a map file the way ROS map_server does (Debian has no map_server package),
// for localization-only setups and tools that expect it.
//
// Usage      rosrun mbot_slam map_server MAP.yaml [__name:=map_server] [_frame_id:=map]
//            (map_server's YAML + PGM format: mbot_core/common/map_io.h; the deprecated form
//            `map_server IMAGE RESOLUTION` is not supported)
// Publishes  /map (nav_msgs/OccupancyGrid, latched), /map_metadata (nav_msgs/MapMetaData, latched)
// Services   /static_map (nav_msgs/GetMap): the map as published
// Subscribes ~reload (std_msgs/String): load another YAML (empty: the same file again) and
//            publish it; a file that fails to load is reported and the current map kept
// Parameters ~frame_id (string, default "map")
// A file that fails to load at start-up stops the node (exit 1) with the error naming the file
// and the key or problem.
#include <nav_msgs/GetMap.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <cstdio>
#include <string>
#include <vector>

#include "mbot_core/common/map_io.h"
#include "mbot_ros_common/param_reader.h"
#include "mbot_slam/map_conversion.h"

namespace {

const char* kUsage =
    "usage: map_server MAP.yaml [_frame_id:=map] [ROS remapping args]\n"
    "  MAP.yaml  a map_server map description (image, resolution, origin, negate,\n"
    "            occupied_thresh, free_thresh, optional mode) naming a PGM image\n";

class MapServer {
 public:
  MapServer(ros::NodeHandle nh, ros::NodeHandle pnh, std::string frame_id)
      : nh_(nh), pnh_(pnh), frame_id_(std::move(frame_id)) {}

  // Loads the file and starts the topics; false with *error naming the file.
  bool start(const std::string& yaml_path, std::string* error) {
    if (!load(yaml_path, error)) return false;
    map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    metadata_pub_ = nh_.advertise<nav_msgs::MapMetaData>("map_metadata", 1, true);
    service_ = nh_.advertiseService("static_map", &MapServer::onStaticMap, this);
    reload_sub_ = pnh_.subscribe("reload", 1, &MapServer::onReload, this);
    publish();
    return true;
  }

 private:
  bool load(const std::string& yaml_path, std::string* error) {
    mbot::common::OccupancyMap map;
    if (!mbot::common::loadMap(yaml_path, &map, error)) return false;
    response_.map = mbot_slam::toOccupancyGrid(map, frame_id_, ros::Time::now());
    yaml_path_ = yaml_path;
    ROS_INFO("map_server: read a %d X %d map @ %.3f m/cell from %s", map.width, map.height,
             map.resolution_m, yaml_path.c_str());
    return true;
  }

  void publish() {
    metadata_pub_.publish(response_.map.info);
    map_pub_.publish(response_.map);
  }

  bool onStaticMap(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& res) {
    res = response_;
    return true;
  }

  void onReload(const std_msgs::String::ConstPtr& msg) {
    const std::string path = msg->data.empty() ? yaml_path_ : msg->data;
    std::string error;
    if (!load(path, &error)) {
      ROS_ERROR("map_server: reload refused, still serving %s: %s", yaml_path_.c_str(),
                error.c_str());
      return;
    }
    publish();
  }

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  const std::string frame_id_;
  std::string yaml_path_;
  nav_msgs::GetMap::Response response_;
  ros::Publisher map_pub_, metadata_pub_;
  ros::ServiceServer service_;
  ros::Subscriber reload_sub_;
};

}  // namespace

int main(int argc, char** argv) {
  // Anonymous, as ROS map_server: several may run at once (in namespaces).
  ros::init(argc, argv, "map_server", ros::init_options::AnonymousName);
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  args.erase(args.begin());
  if (args.size() == 1 && (args[0] == "-h" || args[0] == "--help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.size() != 1) {
    std::fprintf(stderr, "map_server: %s\n%s",
                 args.size() == 2 ? "the deprecated form `map_server IMAGE RESOLUTION` is not "
                                    "supported: describe the image in a YAML file"
                                  : "expected one argument, the map YAML",
                 kUsage);
    return 1;
  }
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string frame_id = "map";
  mbot_ros_common::ParamReader params(pnh);
  params.readNonEmpty("frame_id", &frame_id);
  if (!params.finish()) {
    ROS_FATAL("map_server: %s", params.error().c_str());
    return 1;
  }
  MapServer server(nh, pnh, frame_id);
  std::string error;
  if (!server.start(args[0], &error)) {
    ROS_FATAL("map_server: %s", error.c_str());
    return 1;
  }
  ros::spin();
  return 0;
}
