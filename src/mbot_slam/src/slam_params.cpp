#include "mbot_slam/slam_params.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

namespace mbot_slam {
namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string formatReal(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

// Parses text into the visited parameter of the same key.
class TextSetter {
 public:
  TextSetter(const std::map<std::string, std::string>& values, bool live_only)
      : values_(values), live_only_(live_only) {}

  template <typename T>
  void real(const std::string& key, T* value, double lo, double hi, bool live) {
    const std::string* text = find(key, live);
    if (!text) return;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text->c_str(), &end);
    if (text->empty() || *end != '\0' || errno != 0) {
      fail("parameter '" + key + "' = '" + *text + "' is not a number");
    } else if (!std::isfinite(v) || v < lo || v > hi) {
      fail("parameter '" + key + "' = " + *text + " is outside [" + formatReal(lo) + ", " +
           formatReal(hi) + "]");
    } else {
      *value = static_cast<T>(v);
    }
  }
  void integer(const std::string& key, int* value, double lo, double hi, bool live) {
    const std::string* text = find(key, live);
    if (!text) return;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text->c_str(), &end, 10);
    if (text->empty() || *end != '\0' || errno != 0) {
      fail("parameter '" + key + "' = '" + *text + "' is not an integer");
    } else if (v < lo || v > hi) {
      fail("parameter '" + key + "' = " + *text + " is outside [" + formatReal(lo) + ", " +
           formatReal(hi) + "]");
    } else {
      *value = static_cast<int>(v);
    }
  }
  void flag(const std::string& key, bool* value, bool live) {
    const std::string* text = find(key, live);
    if (!text) return;
    if (*text == "true" || *text == "True" || *text == "1") {
      *value = true;
    } else if (*text == "false" || *text == "False" || *text == "0") {
      *value = false;
    } else {
      fail("parameter '" + key + "' = '" + *text + "' is not true or false");
    }
  }
  void text(const std::string& key, std::string* value, bool live) {
    const std::string* text = find(key, live);
    if (text) *value = *text;
  }

  // Keys of `values` no visit asked for.
  std::string unknownKey() const {
    for (const auto& kv : values_) {
      if (seen_.count(kv.first) == 0) return kv.first;
    }
    return "";
  }
  const std::string& error() const { return error_; }

 private:
  const std::string* find(const std::string& key, bool live) {
    seen_.insert(key);
    auto it = values_.find(key);
    if (it == values_.end() || !error_.empty()) return nullptr;
    if (live_only_ && !live) {
      fail("parameter '" + key + "' can only be set at start-up");
      return nullptr;
    }
    return &it->second;
  }
  void fail(const std::string& message) {
    if (error_.empty()) error_ = message;
  }

  const std::map<std::string, std::string>& values_;
  const bool live_only_;
  std::set<std::string> seen_;
  std::string error_;
};

class TextWriter {
 public:
  template <typename T>
  void real(const std::string& key, T* value, double, double, bool) {
    out[key] = formatReal(*value);
  }
  void integer(const std::string& key, int* value, double, double, bool) {
    out[key] = std::to_string(*value);
  }
  void flag(const std::string& key, bool* value, bool) { out[key] = *value ? "true" : "false"; }
  void text(const std::string& key, std::string* value, bool) { out[key] = *value; }
  std::map<std::string, std::string> out;
};

}  // namespace

const std::string& SlamNodeOptions::activeSensorModel() const {
  return slam.mode == mbot::slam::SlamMode::kLocalization ? localization_sensor_model
                                                          : sensor_model;
}

std::string SlamNodeOptions::finalize() {
  if (!mbot::slam::parseSlamMode(mode, &slam.mode)) {
    return "parameter 'mode' = '" + mode + "' must be slam, localization or mapping";
  }
  mbot::slam::SensorModelType model;
  if (!mbot::slam::parseSensorModelType(sensor_model, &model)) {
    return "parameter 'sensor_model' = '" + sensor_model + "' must be simplified or gaussian";
  }
  if (!mbot::slam::parseSensorModelType(localization_sensor_model, &model)) {
    return "parameter 'localization_sensor_model' = '" + localization_sensor_model +
           "' must be simplified or gaussian";
  }
  mbot::slam::parseSensorModelType(activeSensorModel(), &slam.sensor_model);
  if (slam.mode == mbot::slam::SlamMode::kLocalization && map_file.empty()) {
    return "parameter 'map_file' must name a map_server YAML in localization mode";
  }
  for (const std::string* frame : {&map_frame, &odom_frame, &base_frame}) {
    if (frame->empty() || (*frame)[0] == '/') {
      return "frame '" + *frame + "' must be a non-empty name without a leading '/'";
    }
  }
  if (map_frame == odom_frame) return "parameters 'map_frame' and 'odom_frame' must differ";
  slam.grid.width_cells = static_cast<int>(std::ceil(grid_width_m / slam.grid.resolution_m));
  slam.grid.height_cells = static_cast<int>(std::ceil(grid_height_m / slam.grid.resolution_m));
  slam.gaussian.rays = slam.simplified.rays;
  slam.mapper.max_range_m = scan.max_range_m;
  slam.mapper.min_range_m = scan.min_range_m;
  slam.mapper.no_return_clear_m = scan.no_return_clear_m;
  if (!(scan.min_range_m < scan.max_range_m)) {
    return "parameter 'min_range_m' must be below 'max_range_m'";
  }
  if (backend != "none" && backend != "graph") {
    return "parameter 'backend' = '" + backend + "' must be none or graph";
  }
  std::string e = scan.validate();
  if (e.empty()) e = admission.validate("scan_");
  if (e.empty()) e = odom_jump.validate("odom_");
  if (e.empty()) e = slam.validate();
  if (e.empty()) {
    // Named as the keys are: graph/matcher_X, graph/X for the optimiser's.
    e = graph.validate("graph/");
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"graph/matcher.", "graph/matcher_"},
          {"graph/optimizer.", "graph/"}}) {
      const size_t at = e.find(from);
      if (at != std::string::npos) e.replace(at, from.size(), to);
    }
  }
  return e.empty() ? "" : "invalid parameters: " + e;
}

bool setParamsFromText(const std::map<std::string, std::string>& values, bool live_only,
                       SlamNodeOptions* o, std::string* error) {
  TextSetter setter(values, live_only);
  visitParams(o, setter);
  std::string e = setter.error();
  if (e.empty()) {
    const std::string unknown = setter.unknownKey();
    if (!unknown.empty()) e = "unknown parameter '" + unknown + "'";
  }
  if (!e.empty() && error) *error = e;
  return e.empty();
}

bool readFlatYaml(const std::string& path, std::map<std::string, std::string>* values,
                  std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot be read";
    return false;
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    // Drop comments (a '#' outside quotes).
    bool quoted = false;
    char quote = 0;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == quote) quoted = false;
      } else if (c == '"' || c == '\'') {
        quoted = true;
        quote = c;
      } else if (c == '#') {
        line.resize(i);
        break;
      }
    }
    if (trim(line).empty()) continue;
    if (line[0] == ' ' || line[0] == '\t' || line[0] == '-') {
      *error = path + ":" + std::to_string(number) + ": nested YAML is not supported here";
      return false;
    }
    const size_t colon = line.find(':');
    if (colon == std::string::npos) {
      *error = path + ":" + std::to_string(number) + ": expected 'key: value'";
      return false;
    }
    const std::string key = trim(line.substr(0, colon));
    std::string value = trim(line.substr(colon + 1));
    if (value.size() >= 2 && (value[0] == '"' || value[0] == '\'') && value.back() == value[0]) {
      value = value.substr(1, value.size() - 2);
    }
    if (key.empty()) {
      *error = path + ":" + std::to_string(number) + ": empty key";
      return false;
    }
    (*values)[key] = value;
  }
  return true;
}

std::map<std::string, std::string> paramsAsText(SlamNodeOptions o) {
  TextWriter writer;
  visitParams(&o, writer);
  return writer.out;
}

}  // namespace mbot_slam
