// The command line of map_saver (ROS map_server 1.14's tool, which mbot_slam's map_saver
// replaces): what to save where, with which thresholds, and how long to wait for a map.
//
//   map_saver [-f BASENAME] [--occ PERCENT] [--free PERCENT] [--timeout SECONDS] [-h]
//
// -f       files BASENAME.pgm and BASENAME.yaml (default "map", as map_saver); ".yaml" is
//          appended even when BASENAME ends in it, as map_saver does.
// --occ    cells >= this are saved occupied (1..100, default 65)
// --free   cells 0..this are saved free (0..100, default 25; must be below --occ)
// --timeout  seconds (wall clock) to wait for a map, 0 = forever (default 60; map_saver has no
//          such flag and waits forever)
// ROS remappings (`map:=/other_map`) and __name:= style arguments are removed by ros::init
// before these are parsed.
#pragma once

#include <string>
#include <vector>

#include "mbot_core/common/map_io.h"

namespace mbot::common {

struct MapSaverArgs {
  std::string basename = "map";
  MapSaveOptions save;
  double timeout_s = 60.0;  // 0: wait forever
  bool help = false;        // -h / --help: print the usage and exit 0
};

struct MapSaverArgsResult {
  bool ok = false;
  MapSaverArgs args;
  std::string error;  // when !ok: names the argument, e.g. "--occ: `abc` is not an integer"
};

// args: the arguments after the program name. Values must be whole numbers (no `65%`, `6.5`).
MapSaverArgsResult parseMapSaverArgs(const std::vector<std::string>& args);

// The usage text (several lines, ending in a newline).
const char* mapSaverUsage();

// BASENAME.yaml, the file saveMap is given (it writes BASENAME.pgm beside it).
std::string mapSaverYamlPath(const MapSaverArgs& args);

}  // namespace mbot::common
