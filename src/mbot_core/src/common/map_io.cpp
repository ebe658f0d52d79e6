#include "mbot_core/common/map_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace mbot::common {
namespace {

enum class Mode { kTrinary, kScale, kRaw };

struct MapYaml {
  std::string image;
  double resolution_m = 0.0;
  double origin[3] = {0.0, 0.0, 0.0};
  bool negate = false;
  double occupied_thresh = 0.0;
  double free_thresh = 0.0;
  Mode mode = Mode::kTrinary;
};

constexpr unsigned char kPgmFree = 254;
constexpr unsigned char kPgmOccupied = 0;
constexpr unsigned char kPgmUnknown = 205;
// Larger images are rejected rather than allocated (2^30 cells is a 1.6 km square at 5 cm).
constexpr long long kMaxCells = 1LL << 30;
// A map YAML is a few lines; an ASCII PGM of kMaxCells needs at most ~4 bytes a pixel.
constexpr long long kMaxYamlBytes = 1LL << 20;
constexpr long long kMaxImageBytes = 4 * kMaxCells + (1LL << 20);

bool fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::string unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

// Locale-independent, whole-string double parse (YAML allows a leading '+').
bool parseDouble(const std::string& text, double* out) {
  std::string s = trim(text);
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty()) return false;
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// Before reading a file whole: it must be a regular file (not a folder, FIFO or /dev/zero) of
// at most max_bytes.
bool checkInputFile(const std::string& path, long long max_bytes, std::string* error) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    return fail(error, path + ": cannot open (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) return fail(error, path + ": not a regular file");
  if (st.st_size > max_bytes) {
    return fail(error, path + ": too large (" + std::to_string(st.st_size) + " bytes, at most " +
                           std::to_string(max_bytes) + ")");
  }
  return true;
}

std::string folderOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// The flat subset of YAML map_server files use: `key: value` lines, `#` comments, quoted
// scalars and sequences of scalars (origin), in flow form `[a, b]` or block form (`key:` then
// `- a` lines; stored as the flow text `[a, b]`). Nested mappings are not needed.
bool parseYamlText(const std::string& path, const std::string& text,
                   std::map<std::string, std::string>* kv, std::string* error) {
  std::istringstream lines(text);
  std::string line;
  int line_no = 0;
  std::string list_key;  // the last key with an empty value: `- item` lines belong to it
  while (std::getline(lines, line)) {
    ++line_no;
    // Strip a comment: '#' at the line start or after whitespace, outside quotes.
    char quote = 0;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quote != 0) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
        line.erase(i);
        break;
      }
    }
    const std::string t = trim(line);
    if (t.empty() || t == "---" || t == "...") continue;
    if (t == "-" || t.compare(0, 2, "- ") == 0) {
      const std::string item = trim(t.substr(1));
      if (list_key.empty() || item.empty() || item.find(',') != std::string::npos) {
        return fail(error, path + ":" + std::to_string(line_no) + ": unexpected list item `" + t +
                               "` (a block list item must follow `key:` and hold one value)");
      }
      std::string& value = (*kv)[list_key];
      value =
          value.empty() ? "[" + item + "]" : value.substr(0, value.size() - 1) + ", " + item + "]";
      continue;
    }
    const size_t colon = t.find(':');
    if (colon == std::string::npos || colon == 0) {
      return fail(
          error, path + ":" + std::to_string(line_no) + ": expected `key: value`, got `" + t + "`");
    }
    const std::string key = trim(t.substr(0, colon));
    const std::string value = trim(t.substr(colon + 1));
    if (!kv->emplace(key, value).second) {
      return fail(error, path + ":" + std::to_string(line_no) + ": duplicate key `" + key + "`");
    }
    list_key = value.empty() ? key : std::string();
  }
  return true;
}

bool parseMapYaml(const std::string& path, const std::string& text, MapYaml* out,
                  std::string* error) {
  std::map<std::string, std::string> kv;
  if (!parseYamlText(path, text, &kv, error)) return false;
  for (const char* key :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    if (kv.count(key) == 0) return fail(error, path + ": missing required key `" + key + "`");
  }
  auto bad = [&](const std::string& key, const std::string& why) {
    return fail(error, path + ": key `" + key + "`: " + why + " (got `" + kv[key] + "`)");
  };
  MapYaml y;
  y.image = unquote(kv["image"]);
  if (y.image.empty()) return bad("image", "empty image path");
  if (!parseDouble(kv["resolution"], &y.resolution_m) || !(y.resolution_m > 0.0)) {
    return bad("resolution", "must be a number > 0");
  }
  {
    const std::string& o = kv["origin"];
    if (o.size() < 2 || o.front() != '[' || o.back() != ']') {
      return bad("origin", "must be a list [x, y, yaw]");
    }
    std::vector<std::string> items;
    std::string item;
    std::istringstream list(o.substr(1, o.size() - 2));
    while (std::getline(list, item, ',')) items.push_back(item);
    if (items.size() != 3) return bad("origin", "must have exactly 3 numbers [x, y, yaw]");
    for (int i = 0; i < 3; ++i) {
      if (!parseDouble(items[i], &y.origin[i])) return bad("origin", "must hold finite numbers");
    }
  }
  {
    const std::string n = unquote(kv["negate"]);
    if (n == "0" || n == "false" || n == "False") {
      y.negate = false;
    } else if (n == "1" || n == "true" || n == "True") {
      y.negate = true;
    } else {
      return bad("negate", "must be 0 or 1");
    }
  }
  if (!parseDouble(kv["occupied_thresh"], &y.occupied_thresh) || y.occupied_thresh < 0.0 ||
      y.occupied_thresh > 1.0) {
    return bad("occupied_thresh", "must be a number in [0, 1]");
  }
  if (!parseDouble(kv["free_thresh"], &y.free_thresh) || y.free_thresh < 0.0 ||
      y.free_thresh > 1.0) {
    return bad("free_thresh", "must be a number in [0, 1]");
  }
  if (y.free_thresh > y.occupied_thresh) {
    return bad("free_thresh", "must not exceed occupied_thresh");
  }
  if (kv.count("mode") != 0) {
    const std::string m = unquote(kv["mode"]);
    if (m == "trinary") {
      y.mode = Mode::kTrinary;
    } else if (m == "scale") {
      y.mode = Mode::kScale;
    } else if (m == "raw") {
      y.mode = Mode::kRaw;
    } else {
      return bad("mode", "must be trinary, scale or raw");
    }
  }
  *out = y;
  return true;
}

// Reads the next header token of a PGM, skipping whitespace and `#` comments.
bool nextToken(const std::string& d, size_t* pos, std::string* token) {
  size_t i = *pos;
  while (i < d.size()) {
    if (std::isspace(static_cast<unsigned char>(d[i]))) {
      ++i;
    } else if (d[i] == '#') {
      while (i < d.size() && d[i] != '\n' && d[i] != '\r') ++i;
    } else {
      break;
    }
  }
  const size_t b = i;
  while (i < d.size() && !std::isspace(static_cast<unsigned char>(d[i])) && d[i] != '#') ++i;
  if (i == b) return false;
  *token = d.substr(b, i - b);
  *pos = i;
  return true;
}

bool parseInt(const std::string& s, long long* out) {
  long long v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return false;
  *out = v;
  return true;
}

// Decodes a P5 or P2 PGM into pixels (top row first) rescaled to 0..255.
bool parsePgm(const std::string& path, const std::string& d, int* width, int* height,
              std::vector<unsigned char>* pixels, std::string* error) {
  if (d.size() < 2 || d[0] != 'P' || (d[1] != '5' && d[1] != '2')) {
    const std::string magic = d.substr(0, std::min<size_t>(2, d.size()));
    return fail(error, path + ": not a greyscale PGM (magic `" + magic +
                           "`); only P5 (binary) and P2 (ascii) are supported");
  }
  const bool binary = d[1] == '5';
  size_t pos = 2;
  long long header[3] = {0, 0, 0};
  const char* names[3] = {"width", "height", "maxval"};
  for (int i = 0; i < 3; ++i) {
    std::string tok;
    if (!nextToken(d, &pos, &tok) || !parseInt(tok, &header[i])) {
      return fail(error, path + ": bad PGM header: cannot read " + names[i]);
    }
  }
  if (header[0] <= 0 || header[1] <= 0) {
    return fail(error, path + ": bad PGM size " + std::to_string(header[0]) + "x" +
                           std::to_string(header[1]));
  }
  // Each side alone first: the product of two huge sides would overflow.
  if (header[0] > kMaxCells || header[1] > kMaxCells || header[0] * header[1] > kMaxCells) {
    return fail(error, path + ": PGM size " + std::to_string(header[0]) + "x" +
                           std::to_string(header[1]) + " exceeds the limit of " +
                           std::to_string(kMaxCells) + " cells");
  }
  if (header[2] < 1 || header[2] > 255) {
    return fail(error, path + ": PGM maxval " + std::to_string(header[2]) +
                           " unsupported (only 8-bit images, maxval 1..255)");
  }
  const long long n = header[0] * header[1];
  const long long maxval = header[2];
  // Before allocating: a header may promise far more pixels than the file holds. A binary
  // raster has one byte per pixel, an ASCII one at least a digit and a separator per pixel.
  const long long available = static_cast<long long>(d.size() - std::min(d.size(), pos));
  const long long needed = binary ? n + 1 : 2 * n - 1;
  if (available < needed) {
    return fail(error, path + ": truncated PGM: a " + std::to_string(header[0]) + "x" +
                           std::to_string(header[1]) + " image needs at least " +
                           std::to_string(needed) + " raster bytes, the file has " +
                           std::to_string(available));
  }
  pixels->assign(static_cast<size_t>(n), 0);
  auto rescale = [maxval](long long v) {
    return static_cast<unsigned char>((v * 255 + maxval / 2) / maxval);
  };
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (pos >= d.size() || !std::isspace(static_cast<unsigned char>(d[pos]))) {
      return fail(error, path + ": bad PGM header: no whitespace after maxval");
    }
    ++pos;  // the size check above leaves n bytes after it
    for (long long i = 0; i < n; ++i) {
      const long long v = static_cast<unsigned char>(d[pos + static_cast<size_t>(i)]);
      if (v > maxval) {
        return fail(error, path + ": pixel value " + std::to_string(v) + " exceeds maxval " +
                               std::to_string(maxval));
      }
      (*pixels)[static_cast<size_t>(i)] = rescale(v);
    }
  } else {
    for (long long i = 0; i < n; ++i) {
      std::string tok;
      long long v = 0;
      if (!nextToken(d, &pos, &tok)) {
        return fail(error, path + ": truncated PGM: expected " + std::to_string(n) +
                               " pixel values, found " + std::to_string(i));
      }
      if (!parseInt(tok, &v) || v < 0 || v > maxval) {
        return fail(error, path + ": bad pixel value `" + tok + "` (maxval " +
                               std::to_string(maxval) + ")");
      }
      (*pixels)[static_cast<size_t>(i)] = rescale(v);
    }
  }
  *width = static_cast<int>(header[0]);
  *height = static_cast<int>(header[1]);
  return true;
}

int8_t cellFromPixel(unsigned char pixel, const MapYaml& y) {
  const int v = y.negate ? 255 - pixel : pixel;
  if (y.mode == Mode::kRaw) return v <= 100 ? static_cast<int8_t>(v) : kUnknownCell;
  const double p = (255.0 - v) / 255.0;
  if (p > y.occupied_thresh) return kOccupiedCell;
  if (p < y.free_thresh) return kFreeCell;
  if (y.mode == Mode::kTrinary) return kUnknownCell;
  // Here free_thresh <= p <= occupied_thresh; equal thresholds leave p on both (no ratio).
  const double span = y.occupied_thresh - y.free_thresh;
  const double ratio = span > 0.0 ? (p - y.free_thresh) / span : 0.0;
  return static_cast<int8_t>(1.0 + 98.0 * ratio);
}

// Shortest text that reads back as the same double.
std::string formatDouble(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

}  // namespace

bool readFile(const std::string& path, std::string* contents, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(error, path + ": cannot open (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return fail(error, path + ": read error");
  *contents = ss.str();
  return true;
}

bool loadMap(const std::string& yaml_path, OccupancyMap* out, std::string* error) {
  if (out == nullptr) return fail(error, yaml_path + ": no output map given");
  std::string text;
  if (!checkInputFile(yaml_path, kMaxYamlBytes, error) || !readFile(yaml_path, &text, error)) {
    return false;
  }
  MapYaml y;
  if (!parseMapYaml(yaml_path, text, &y, error)) return false;
  const std::string image_path = y.image[0] == '/' ? y.image : folderOf(yaml_path) + y.image;
  std::string image;
  int width = 0;
  int height = 0;
  std::vector<unsigned char> pixels;
  std::string why;
  if (!checkInputFile(image_path, kMaxImageBytes, &why) || !readFile(image_path, &image, &why) ||
      !parsePgm(image_path, image, &width, &height, &pixels, &why)) {
    // Both files named: the YAML that points at the image, and the image's problem.
    return fail(error, yaml_path + ": key `image`: " + why);
  }

  OccupancyMap map;
  map.width = width;
  map.height = height;
  map.resolution_m = y.resolution_m;
  map.origin_x_m = y.origin[0];
  map.origin_y_m = y.origin[1];
  map.origin_yaw_rad = y.origin[2];
  map.cells.resize(static_cast<size_t>(width) * height);
  for (int img_row = 0; img_row < height; ++img_row) {
    const int row = height - 1 - img_row;  // image top row = map top row
    for (int col = 0; col < width; ++col) {
      map.cells[static_cast<size_t>(row) * width + col] =
          cellFromPixel(pixels[static_cast<size_t>(img_row) * width + col], y);
    }
  }
  *out = std::move(map);
  return true;
}

namespace {
// A temporary file this old belongs to a writer that died (kill -9, power loss): a live writer
// renames its file within milliseconds.
constexpr double kStaleTemporaryAgeS = 60.0;
}  // namespace

int removeStaleTemporaries(const std::string& path, double min_age_s) {
  const std::string folder = folderOf(path);
  const std::string base = path.substr(folder.size());
  const std::string prefix = base + ".tmp.";
  DIR* dir = opendir(folder.empty() ? "." : folder.c_str());
  if (dir == nullptr) return 0;
  const time_t now = time(nullptr);
  int removed = 0;
  while (const dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    // mkstemp's suffix: exactly six characters after the prefix.
    if (name.size() != prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string full = folder + name;
    struct stat st;
    if (lstat(full.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (difftime(now, st.st_mtime) < min_age_s) continue;  // maybe another writer's, in progress
    if (std::remove(full.c_str()) == 0) ++removed;
  }
  closedir(dir);
  return removed;
}

bool writeFileAtomically(const std::string& path, const std::string& data, std::string* error) {
  removeStaleTemporaries(path, kStaleTemporaryAgeS);
  std::string tmpl = path + ".tmp.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) {
    return fail(error, path + ": cannot create temporary file (" + std::strerror(errno) + ")");
  }
  const std::string tmp(name.data());
  size_t written = 0;
  bool ok = fchmod(fd, 0644) == 0;
  while (ok && written < data.size()) {
    const ssize_t w = ::write(fd, data.data() + written, data.size() - written);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      ok = false;
      break;
    }
    written += static_cast<size_t>(w);
  }
  std::string why = ok ? "" : std::strerror(errno);
  if (ok && ::fsync(fd) != 0) {
    ok = false;
    why = std::strerror(errno);
  }
  if (::close(fd) != 0 && ok) {
    ok = false;
    why = std::strerror(errno);
  }
  if (ok && std::rename(tmp.c_str(), path.c_str()) != 0) {
    ok = false;
    why = std::strerror(errno);
  }
  if (!ok) {
    std::remove(tmp.c_str());
    return fail(error, path + ": write failed (" + why + ")");
  }
  return true;
}

std::string checkMapSaveOptions(const MapSaveOptions& o) {
  if (o.occupied_min_percent < 1 || o.occupied_min_percent > 100) {
    return "--occ (occupied_min_percent) = " + std::to_string(o.occupied_min_percent) +
           " must be in 1..100";
  }
  if (o.free_max_percent < 0 || o.free_max_percent > 100) {
    return "--free (free_max_percent) = " + std::to_string(o.free_max_percent) +
           " must be in 0..100";
  }
  if (o.free_max_percent >= o.occupied_min_percent) {
    return "--free (free_max_percent) = " + std::to_string(o.free_max_percent) +
           " must be below --occ (occupied_min_percent) = " +
           std::to_string(o.occupied_min_percent);
  }
  return "";
}

bool saveMap(const std::string& yaml_path, const OccupancyMap& map, std::string* error) {
  return saveMap(yaml_path, map, MapSaveOptions{}, error);
}

bool saveMap(const std::string& yaml_path, const OccupancyMap& map, const MapSaveOptions& options,
             std::string* error) {
  const std::string bad_options = checkMapSaveOptions(options);
  if (!bad_options.empty()) return fail(error, yaml_path + ": " + bad_options);
  if (map.width <= 0 || map.height <= 0 ||
      map.cells.size() != static_cast<size_t>(map.width) * map.height) {
    return fail(error, yaml_path + ": map size " + std::to_string(map.width) + "x" +
                           std::to_string(map.height) + " does not match its " +
                           std::to_string(map.cells.size()) + " cells");
  }
  if (!std::isfinite(map.resolution_m) || !(map.resolution_m > 0.0)) {
    return fail(error, yaml_path + ": map resolution must be finite and > 0");
  }
  if (!std::isfinite(map.origin_x_m) || !std::isfinite(map.origin_y_m) ||
      !std::isfinite(map.origin_yaw_rad)) {
    return fail(error, yaml_path + ": map origin must be finite");
  }
  const size_t slash = yaml_path.find_last_of('/');
  const std::string file = slash == std::string::npos ? yaml_path : yaml_path.substr(slash + 1);
  const size_t dot = file.find_last_of('.');
  const std::string stem = (dot == std::string::npos || dot == 0) ? file : file.substr(0, dot);
  if (stem.empty()) return fail(error, yaml_path + ": not a file name");
  const std::string image_name = stem + ".pgm";
  if (folderOf(yaml_path) + image_name == yaml_path) {
    return fail(error, yaml_path + ": the YAML path must not end in .pgm");
  }

  std::string pgm = "P5\n# CREATOR: mbot_core saveMap " + formatDouble(map.resolution_m) +
                    " m/pix\n" + std::to_string(map.width) + " " + std::to_string(map.height) +
                    "\n255\n";
  const size_t header = pgm.size();
  pgm.resize(header + map.cells.size());
  for (int img_row = 0; img_row < map.height; ++img_row) {
    const int row = map.height - 1 - img_row;
    for (int col = 0; col < map.width; ++col) {
      const int v = map.cells[static_cast<size_t>(row) * map.width + col];
      unsigned char px = kPgmUnknown;
      if (v >= 0 && v <= options.free_max_percent) {
        px = kPgmFree;
      } else if (v >= options.occupied_min_percent) {
        px = kPgmOccupied;
      }
      pgm[header + static_cast<size_t>(img_row) * map.width + col] = static_cast<char>(px);
    }
  }
  const std::string yaml = "image: " + image_name +
                           "\nresolution: " + formatDouble(map.resolution_m) + "\norigin: [" +
                           formatDouble(map.origin_x_m) + ", " + formatDouble(map.origin_y_m) +
                           ", " + formatDouble(map.origin_yaw_rad) +
                           "]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: "
                           "trinary\n";
  // Image first: a reader that sees the new YAML finds the new image.
  if (!writeFileAtomically(folderOf(yaml_path) + image_name, pgm, error)) return false;
  return writeFileAtomically(yaml_path, yaml, error);
}

}  // namespace mbot::common
