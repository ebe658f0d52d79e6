#include "mbot_core/common/map_saver_args.h"

#include <charconv>
#include <cmath>

namespace mbot::common {
namespace {

bool parseWholeInt(const std::string& s, int* out) {
  int v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}

bool parseSeconds(const std::string& s, double* out) {
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) {
    return false;
  }
  *out = v;
  return true;
}

}  // namespace

const char* mapSaverUsage() {
  return "usage: map_saver [-f BASENAME] [--occ PERCENT] [--free PERCENT] [--timeout SECONDS] "
         "[ROS remapping args]\n"
         "  -f BASENAME        write BASENAME.pgm and BASENAME.yaml (default: map)\n"
         "  --occ PERCENT      cells >= PERCENT are saved occupied (1..100, default 65)\n"
         "  --free PERCENT     cells 0..PERCENT are saved free (0..100, default 25, below --occ)\n"
         "  --timeout SECONDS  wait at most this long for a map (default 60, 0 = forever)\n"
         "  map:=/other_map    save another topic's nav_msgs/OccupancyGrid\n";
}

MapSaverArgsResult parseMapSaverArgs(const std::vector<std::string>& args) {
  MapSaverArgsResult r;
  MapSaverArgs& a = r.args;
  auto fail = [&r](const std::string& why) {
    r.ok = false;
    r.error = why;
    return r;
  };
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      a.help = true;
      continue;
    }
    if (arg != "-f" && arg != "--occ" && arg != "--free" && arg != "--timeout") {
      return fail("unknown argument `" + arg + "`");
    }
    if (i + 1 >= args.size()) return fail(arg + ": a value must follow");
    const std::string& value = args[++i];
    if (arg == "-f") {
      if (value.empty() || value.back() == '/') {
        return fail("-f: `" + value + "` is not a file base name");
      }
      a.basename = value;
    } else if (arg == "--timeout") {
      if (!parseSeconds(value, &a.timeout_s) || a.timeout_s < 0.0) {
        return fail("--timeout: `" + value + "` must be a number of seconds >= 0");
      }
    } else {
      int* target = arg == "--occ" ? &a.save.occupied_min_percent : &a.save.free_max_percent;
      if (!parseWholeInt(value, target)) {
        return fail(arg + ": `" + value + "` is not a whole number (percent)");
      }
    }
  }
  const std::string bad = checkMapSaveOptions(a.save);
  if (!bad.empty()) return fail(bad);
  r.ok = true;
  return r;
}

std::string mapSaverYamlPath(const MapSaverArgs& args) { return args.basename + ".yaml"; }

}  // namespace mbot::common
