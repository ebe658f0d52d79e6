// Reading and writing maps in ROS map_server format (a YAML file naming a greyscale PGM image).
//
// Load: the YAML keys image, resolution, origin [x, y, yaw], negate, occupied_thresh and
// free_thresh are required (as map_server requires them), mode (trinary | scale | raw, default
// trinary) is optional, other keys are ignored. origin may be a flow list `[x, y, yaw]` or a
// block list (`origin:` then one `- value` line each). A relative image path is relative to the
// YAML file's folder. The image is a PGM, binary (P5) or ASCII (P2), with maxval 1..255 (pixel
// values are rescaled to 0..255 when maxval < 255). Each pixel v becomes a cell as map_server
// does it: with negate, v is first replaced by 255 - v; then, with p = (255 - v) / 255,
//   trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, else -1;
//   scale:   as trinary, except that p between the thresholds becomes
//            1 + 98 * (p - free_thresh) / (occupied_thresh - free_thresh) (truncated) instead of
//            -1 (1 when the two thresholds are equal, where map_server would divide by zero);
//   raw:     v itself when v <= 100, else -1 (no thresholds; map_server would wrap 101..255).
// The image's top row becomes the map's top row (row height-1), as in map_server.
//
// The file is untrusted: every key is checked, images larger than 2^30 cells are refused before
// anything is allocated, and a truncated or malformed image is an error, never a crash.
//
// Save: writes <stem>.pgm (P5; free 254, occupied 0, unknown 205, as map_saver does: by default
// values 0..25 free, 65 and above occupied, others unknown; MapSaveOptions are map_saver's
// --free / --occ) beside the YAML (negate 0, occupied_thresh 0.65, free_thresh 0.196, mode
// trinary, as map_saver writes whatever the thresholds), each through a temporary file renamed
// over the target so a reader never sees half a file. Loading what was saved gives back the
// trinary map.
//
// Errors are return values: false with *error naming the file and the problem (an image problem
// names the YAML, its key `image` and the image file); *out is then left untouched.
#pragma once

#include <string>

#include "mbot_core/common/occupancy_map.h"

namespace mbot::common {

bool loadMap(const std::string& yaml_path, OccupancyMap* out, std::string* error);

// The whole file, bytes as they are. False with "<path>: cannot open (...)" or "<path>: read
// error" in *error (may be null).
bool readFile(const std::string& path, std::string* contents, std::string* error);

// How saveMap turns cell values (percent) into the image's three grey levels, as map_saver's
// flags do (map_saver 1.14: --free default 25, 0..100; --occ default 65, 1..100; free < occ):
// 0 <= v <= free_max_percent -> free (254); v >= occupied_min_percent -> occupied (0); anything
// else (unknown -1, other negatives, values in between) -> unknown (205).
struct MapSaveOptions {
  int free_max_percent = 25;
  int occupied_min_percent = 65;
};

// "" when the options are valid, else a message naming the flag and value, e.g.
// "--occ (occupied_min_percent) = 0 must be in 1..100".
std::string checkMapSaveOptions(const MapSaveOptions& options);

bool saveMap(const std::string& yaml_path, const OccupancyMap& map, std::string* error);
// As above with map_saver's thresholds; false (naming the flag) when checkMapSaveOptions fails.
bool saveMap(const std::string& yaml_path, const OccupancyMap& map, const MapSaveOptions& options,
             std::string* error);

// Writes `data` to a temporary file beside `path` (<path>.tmp.XXXXXX), flushes it to disk and
// renames it over `path`: readers see the old file or the new one, never a partial one. First
// removes the temporaries a writer of `path` left behind when it died mid-write (older than
// 60 s). False with *error naming the file on any failure; `path` is then unchanged.
bool writeFileAtomically(const std::string& path, const std::string& data, std::string* error);

// Removes the regular files <path>.tmp.XXXXXX (writeFileAtomically's temporaries) last modified
// at least min_age_s ago. Returns how many were removed.
int removeStaleTemporaries(const std::string& path, double min_age_s);

}  // namespace mbot::common
