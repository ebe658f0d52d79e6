#include "mbot_core/planning/movingai.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "mbot_core/common/map_io.h"

namespace mbot::planning {
namespace {

// Larger maps are rejected rather than allocated (the benchmark's largest are 8k x 8k cells).
constexpr int kMaxSide = 1 << 16;
constexpr long long kMaxCells = 1LL << 28;

bool fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

std::string at(const std::string& source, int line_no) {
  return source + ":" + std::to_string(line_no) + ": ";
}

// Splits `text` into lines without their '\n' and a trailing '\r' (files from Windows).
std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    begin = end + 1;
  }
  return lines;
}

bool isBlank(const std::string& s) { return s.find_first_not_of(" \t") == std::string::npos; }

// Whitespace-separated fields, or tab-separated ones when the line holds a tab.
std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  if (line.find('\t') != std::string::npos) {
    std::string field;
    std::istringstream ss(line);
    while (std::getline(ss, field, '\t')) fields.push_back(field);
    if (!line.empty() && line.back() == '\t') fields.push_back("");
    return fields;
  }
  std::istringstream ss(line);
  std::string field;
  while (ss >> field) fields.push_back(field);
  return fields;
}

// Whole-string, locale-independent number parses.
bool parseInt(const std::string& s, int* out) {
  if (s.empty()) return false;
  int v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}

bool parseDouble(const std::string& s, double* out) {
  if (s.empty()) return false;
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

bool parseMovingAiMap(const std::string& text, const std::string& source, common::OccupancyMap* out,
                      std::string* error) {
  const std::vector<std::string> lines = splitLines(text);
  int width = -1;
  int height = -1;
  bool have_type = false;
  size_t i = 0;
  // Header: `key value` lines up to `map`.
  for (;; ++i) {
    if (i == lines.size()) return fail(error, source + ": no `map` line (header not finished)");
    const int line_no = static_cast<int>(i) + 1;
    const std::vector<std::string> f = splitFields(lines[i]);
    if (f.size() == 1 && f[0] == "map") break;
    if (f.size() != 2) {
      return fail(error, at(source, line_no) +
                             "expected `type octile`, `height H`, `width W` or "
                             "`map`, got `" +
                             lines[i] + "`");
    }
    const std::string& key = f[0];
    if (key == "type") {
      if (have_type) return fail(error, at(source, line_no) + "duplicate `type`");
      if (f[1] != "octile") {
        return fail(error, at(source, line_no) + "map type `" + f[1] + "` (only octile)");
      }
      have_type = true;
    } else if (key == "height" || key == "width") {
      int* target = key == "height" ? &height : &width;
      if (*target != -1) return fail(error, at(source, line_no) + "duplicate `" + key + "`");
      int v = 0;
      if (!parseInt(f[1], &v) || v <= 0 || v > kMaxSide) {
        return fail(error, at(source, line_no) + "`" + key + "` must be an integer in 1.." +
                               std::to_string(kMaxSide) + ", got `" + f[1] + "`");
      }
      *target = v;
    } else {
      return fail(error, at(source, line_no) + "unknown header key `" + key + "`");
    }
  }
  if (height == -1) return fail(error, source + ": header has no `height`");
  if (width == -1) return fail(error, source + ": header has no `width`");
  if (static_cast<long long>(width) * height > kMaxCells) {
    return fail(error, source + ": map of " + std::to_string(width) + " x " +
                           std::to_string(height) + " cells is too large");
  }
  ++i;  // past `map`

  common::OccupancyMap map;
  map.width = width;
  map.height = height;
  map.resolution_m = 1.0;
  map.cells.assign(static_cast<size_t>(width) * height, common::kOccupiedCell);
  for (int y = 0; y < height; ++y, ++i) {
    if (i == lines.size()) {
      return fail(error, source + ": " + std::to_string(y) + " map rows, header says " +
                             std::to_string(height));
    }
    const int line_no = static_cast<int>(i) + 1;
    const std::string& row = lines[i];
    if (static_cast<int>(row.size()) != width) {
      return fail(error, at(source, line_no) + "row " + std::to_string(y) + " has " +
                             std::to_string(row.size()) + " characters, width is " +
                             std::to_string(width));
    }
    for (int x = 0; x < width; ++x) {
      int8_t value = common::kOccupiedCell;
      switch (row[x]) {
        case '.':
        case 'G':
        case 'S':
          value = common::kFreeCell;
          break;
        case '@':
        case 'O':
        case 'T':
        case 'W':
          break;
        default:
          return fail(error, at(source, line_no) + "column " + std::to_string(x) +
                                 ": unknown terrain character `" + std::string(1, row[x]) + "`");
      }
      map.cells[static_cast<size_t>(y) * width + x] = value;
    }
  }
  for (; i < lines.size(); ++i) {
    if (!isBlank(lines[i])) {
      return fail(error, at(source, static_cast<int>(i) + 1) + "text after the " +
                             std::to_string(height) + " map rows");
    }
  }
  *out = std::move(map);
  return true;
}

bool loadMovingAiMap(const std::string& path, common::OccupancyMap* out, std::string* error) {
  std::string text;
  if (!common::readFile(path, &text, error)) return false;
  return parseMovingAiMap(text, path, out, error);
}

bool parseMovingAiScenarios(const std::string& text, const std::string& source,
                            std::vector<MovingAiScenario>* out, std::string* error) {
  const std::vector<std::string> lines = splitLines(text);
  std::vector<MovingAiScenario> scenarios;
  bool first = true;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (isBlank(lines[i])) continue;
    const int line_no = static_cast<int>(i) + 1;
    const std::vector<std::string> f = splitFields(lines[i]);
    if (first) {
      first = false;
      if (!f.empty() && f[0] == "version") {
        double version = 0.0;
        if (f.size() != 2 || !parseDouble(f[1], &version)) {
          return fail(error, at(source, line_no) + "expected `version V`, got `" + lines[i] + "`");
        }
        continue;
      }
    }
    if (f.size() != 9) {
      return fail(error, at(source, line_no) +
                             "expected 9 fields (bucket map mapW mapH startX "
                             "startY goalX goalY optimalLength), got " +
                             std::to_string(f.size()));
    }
    MovingAiScenario s;
    s.map_name = f[1];
    const char* names[] = {"bucket", "mapW", "mapH", "startX", "startY", "goalX", "goalY"};
    int* targets[] = {&s.bucket,    &s.map_width, &s.map_height, &s.start.col,
                      &s.start.row, &s.goal.col,  &s.goal.row};
    const int columns[] = {0, 2, 3, 4, 5, 6, 7};
    for (int k = 0; k < 7; ++k) {
      if (!parseInt(f[columns[k]], targets[k])) {
        return fail(error, at(source, line_no) + names[k] + " must be an integer, got `" +
                               f[columns[k]] + "`");
      }
    }
    if (!parseDouble(f[8], &s.optimal_length) || s.optimal_length < 0.0) {
      return fail(error, at(source, line_no) + "optimalLength must be a finite number >= 0, got `" +
                             f[8] + "`");
    }
    if (s.map_width <= 0 || s.map_height <= 0) {
      return fail(error, at(source, line_no) + "map size " + std::to_string(s.map_width) + " x " +
                             std::to_string(s.map_height) + " must be positive");
    }
    const auto inside = [&s](const Cell& c) {
      return c.col >= 0 && c.row >= 0 && c.col < s.map_width && c.row < s.map_height;
    };
    if (!inside(s.start) || !inside(s.goal)) {
      return fail(error, at(source, line_no) + (inside(s.start) ? "goal" : "start") +
                             " is outside the " + std::to_string(s.map_width) + " x " +
                             std::to_string(s.map_height) + " map");
    }
    scenarios.push_back(std::move(s));
  }
  *out = std::move(scenarios);
  return true;
}

bool loadMovingAiScenarios(const std::string& path, std::vector<MovingAiScenario>* out,
                           std::string* error) {
  std::string text;
  if (!common::readFile(path, &text, error)) return false;
  return parseMovingAiScenarios(text, path, out, error);
}

std::string checkScenariosFitMap(const std::vector<MovingAiScenario>& scenarios,
                                 const common::OccupancyMap& map) {
  for (size_t i = 0; i < scenarios.size(); ++i) {
    const MovingAiScenario& s = scenarios[i];
    if (s.map_width != map.width || s.map_height != map.height) {
      return "scenario " + std::to_string(i) + " is for a " + std::to_string(s.map_width) + " x " +
             std::to_string(s.map_height) + " map, the map is " + std::to_string(map.width) +
             " x " + std::to_string(map.height);
    }
  }
  return "";
}

bool isUnreachableScenario(const MovingAiScenario& scenario) {
  return scenario.optimal_length == 0.0 && scenario.start != scenario.goal;
}

std::string checkMovingAiResult(const MovingAiScenario& scenario, const PlanResult& result,
                                double relative_tolerance) {
  char buf[160];
  if (isUnreachableScenario(scenario)) {
    if (result.status == PlanStatus::kUnreachable) return "";
    std::snprintf(buf, sizeof(buf),
                  "%s (cost %.6f), expected unreachable (optimal length 0, start != goal)",
                  toString(result.status), result.cost);
    return buf + std::string(result.message.empty() ? "" : ": ") + result.message;
  }
  const double tol = relative_tolerance * std::max(1.0, scenario.optimal_length);
  if (result.ok() && std::abs(result.cost - scenario.optimal_length) <= tol) return "";
  std::snprintf(buf, sizeof(buf), "%s, cost %.6f, optimal %.6f", toString(result.status),
                result.cost, scenario.optimal_length);
  return buf + std::string(result.message.empty() ? "" : ": ") + result.message;
}

std::string movingAiDatasetDir(const std::string& repository_root) {
  const char* env = std::getenv("MBOT_DATASETS");
  if (env != nullptr && env[0] != '\0') return std::string(env) + "/movingai";
  return repository_root + "/../shared/datasets/movingai";
}

}  // namespace mbot::planning
