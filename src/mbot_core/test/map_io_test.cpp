#include "mbot_core/common/map_io.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mbot::common {
namespace {

namespace fs = std::filesystem;

// A fresh temporary folder per test, removed afterwards.
class MapIo : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "mbot_map_io_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& data) const {
    std::ofstream out(path(name), std::ios::binary);
    out << data;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  // A P5 image from bytes, top row first.
  static std::string p5(int w, int h, const std::vector<int>& px, int maxval = 255) {
    std::string s = "P5\n# a comment\n" + std::to_string(w) + " " + std::to_string(h) + "\n" +
                    std::to_string(maxval) + "\n";
    for (int v : px) s.push_back(static_cast<char>(v));
    return s;
  }
  static std::string yaml(const std::string& image, const std::string& extra = "") {
    return "image: " + image +
           "\nresolution: 0.05\norigin: [-1.5, 2.25, 0.0]\nnegate: 0\noccupied_thresh: 0.6\n"
           "free_thresh: 0.2\n" +
           extra;
  }
  std::string loadError(const std::string& yaml_name) const {
    OccupancyMap map;
    std::string error;
    EXPECT_FALSE(loadMap(path(yaml_name), &map, &error));
    EXPECT_EQ(map.width, 0) << "output touched on error";
    return error;
  }

  fs::path dir_;
};

// 4x2 image chosen around the thresholds (occupied_thresh 0.6, free_thresh 0.2):
// p = (255 - v) / 255; v=102 gives p = 0.6 exactly (not > 0.6: unknown), v=204 gives p = 0.2
// exactly (not < 0.2: unknown).
const std::vector<int> kPixels = {0,   101, 102, 103,   // top image row: p 1, .604, .6, .596
                                  203, 204, 205, 255};  // bottom row: p .204, .2, .196, 0

TEST_F(MapIo, TrinaryThresholdsAndBottomRowFirst) {
  write("m.pgm", p5(4, 2, kPixels));
  write("m.yaml", yaml("m.pgm"));
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("m.yaml"), &map, &error)) << error;
  EXPECT_EQ(map.width, 4);
  EXPECT_EQ(map.height, 2);
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(map.origin_x_m, -1.5);
  EXPECT_DOUBLE_EQ(map.origin_y_m, 2.25);
  EXPECT_DOUBLE_EQ(map.origin_yaw_rad, 0.0);
  // Row 0 = bottom image row.
  const std::vector<int8_t> expected = {-1, -1, 0, 0, 100, 100, -1, -1};
  EXPECT_EQ(map.cells, expected);
  EXPECT_EQ(map.at(0, 1), 100);           // top-left pixel 0 (black)
  EXPECT_EQ(map.at(3, 0), 0);             // bottom-right pixel 255 (white)
  EXPECT_EQ(map.at(4, 0), kUnknownCell);  // outside
}

TEST_F(MapIo, NegateInvertsPixels) {
  write("m.pgm", p5(4, 2, kPixels));
  write("m.yaml", yaml("m.pgm").replace(yaml("m.pgm").find("negate: 0"), 9, "negate: 1"));
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("m.yaml"), &map, &error)) << error;
  // v -> 255 - v: bottom row 52,51,50,0 -> p .796,.8,.804,1 -> 100; top 255,154,153,152 ->
  // p 0 (free), .396, .4, .404 (unknown).
  const std::vector<int8_t> expected = {100, 100, 100, 100, 0, -1, -1, -1};
  EXPECT_EQ(map.cells, expected);
}

TEST_F(MapIo, ScaleAndRawModes) {
  write("m.pgm", p5(4, 2, kPixels));
  write("s.yaml", yaml("m.pgm", "mode: scale\n"));
  write("r.yaml", yaml("m.pgm", "mode: raw\n"));
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("s.yaml"), &map, &error)) << error;
  // v=102: p = 0.6 -> 1 + 98 * 1 = 99; v=103: 1 + 98 * (0.596 - 0.2) / 0.4 = 98.07 -> 98;
  // v=203: 1 + 98 * 0.0039 / 0.4 = 1.96 -> 1; v=204: p = 0.2 -> 1.
  std::vector<int8_t> expected = {1, 1, 0, 0, 100, 100, 99, 98};
  EXPECT_EQ(map.cells, expected);
  ASSERT_TRUE(loadMap(path("r.yaml"), &map, &error)) << error;
  expected = {-1, -1, -1, -1, 0, -1, -1, -1};  // only v <= 100 are kept
  EXPECT_EQ(map.cells, expected);
}

TEST_F(MapIo, AsciiPgmWithCommentsAndSmallMaxval) {
  // maxval 15 is rescaled: 0 -> 0, 15 -> 255, 12 -> 204 (p = 0.2 exactly: unknown).
  write("a.pgm", "P2\n# made by hand\n3 2\n# maxval next\n15\n0 15 12\n 15\n0 # tail\n 6\n");
  write("a.yaml", yaml("a.pgm"));
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("a.yaml"), &map, &error)) << error;
  // 6 -> 102 (p = 0.6 exactly: unknown).
  const std::vector<int8_t> expected = {0, 100, -1, 100, 0, -1};
  EXPECT_EQ(map.cells, expected);
}

TEST_F(MapIo, YamlSyntaxVariants) {
  write("m.pgm", p5(4, 2, kPixels));
  write("q.yaml",
        "# map made by hand\n"
        "image: \"m.pgm\"   # quoted\n"
        "resolution: 5e-2\n"
        "origin: [ +1.0,-2,  0.5 ]\n"
        "negate: 0\n"
        "occupied_thresh: 0.6\n"
        "free_thresh: 0.2\n"
        "unknown_key: ignored\n");
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("q.yaml"), &map, &error)) << error;
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(map.origin_x_m, 1.0);
  EXPECT_DOUBLE_EQ(map.origin_y_m, -2.0);
  EXPECT_DOUBLE_EQ(map.origin_yaw_rad, 0.5);
}

TEST_F(MapIo, ImagePathRelativeToYamlFolderOrAbsolute) {
  fs::create_directory(dir_ / "maps");
  write("maps/m.pgm", p5(4, 2, kPixels));
  write("maps/rel.yaml", yaml("m.pgm"));
  write("abs.yaml", yaml(path("maps/m.pgm")));
  OccupancyMap map;
  std::string error;
  EXPECT_TRUE(loadMap(path("maps/rel.yaml"), &map, &error)) << error;
  EXPECT_TRUE(loadMap(path("abs.yaml"), &map, &error)) << error;
}

TEST_F(MapIo, SaveThenLoadRoundTrip) {
  OccupancyMap map;
  map.width = 3;
  map.height = 2;
  map.resolution_m = 0.05;
  map.origin_x_m = -1.5;
  map.origin_y_m = 0.1;  // not exact in binary: must survive the text round trip
  map.origin_yaw_rad = 0.3;
  map.cells = {-1, 0, 100, 30, 10, 70};  // 30 -> unknown, 10 -> free, 70 -> occupied
  std::string error;
  ASSERT_TRUE(saveMap(path("saved.yaml"), map, &error)) << error;
  EXPECT_TRUE(fs::exists(path("saved.pgm")));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
  // The image is what map_saver writes: top row first, 254 / 0 / 205.
  std::ifstream in(path("saved.pgm"), std::ios::binary);
  const std::string pgm((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string raster = pgm.substr(pgm.size() - 6);
  EXPECT_EQ(raster, std::string("\xcd\xfe\x00\xcd\xfe\x00", 6));
  OccupancyMap back;
  ASSERT_TRUE(loadMap(path("saved.yaml"), &back, &error)) << error;
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.resolution_m, map.resolution_m);
  EXPECT_EQ(back.origin_x_m, map.origin_x_m);
  EXPECT_EQ(back.origin_y_m, map.origin_y_m);
  EXPECT_EQ(back.origin_yaw_rad, map.origin_yaw_rad);
  const std::vector<int8_t> expected = {-1, 0, 100, -1, 0, 100};
  EXPECT_EQ(back.cells, expected);
  // Saving what was loaded gives the same bytes (the format is a fixed point), also over the
  // same files (rename replaces).
  ASSERT_TRUE(saveMap(path("again.yaml"), back, &error)) << error;
  EXPECT_EQ(read("again.pgm"), pgm);
  const std::string y1 = read("saved.yaml"), y2 = read("again.yaml");
  EXPECT_EQ(y1.substr(y1.find('\n')), y2.substr(y2.find('\n')));  // all but the image name
  ASSERT_TRUE(saveMap(path("saved.yaml"), back, &error)) << error;
  EXPECT_EQ(read("saved.yaml"), y1);
}

TEST_F(MapIo, SaveRemovesTemporariesOfADeadWriterOnly) {
  // A writer killed mid-save (kill -9) leaves <name>.tmp.XXXXXX behind; the next save of the
  // same file removes those older than a minute and keeps fresh ones (a live writer's) and
  // other files.
  write("map.yaml.tmp.abc123", "half a yaml");
  write("map.pgm.tmp.def456", "half a pgm");
  write("map.yaml.tmp.fresh1", "a live writer's");
  write("map.yaml.tmp.toolong7", "not a temporary name");
  write("other.yaml.tmp.abc123", "another map's");
  const auto old = fs::file_time_type::clock::now() - std::chrono::seconds(61);
  for (const char* name : {"map.yaml.tmp.abc123", "map.pgm.tmp.def456", "map.yaml.tmp.toolong7",
                           "other.yaml.tmp.abc123"}) {
    fs::last_write_time(path(name), old);
  }
  OccupancyMap map;
  map.width = 2;
  map.height = 1;
  map.resolution_m = 0.05;
  map.cells = {kFreeCell, kOccupiedCell};
  std::string error;
  ASSERT_TRUE(saveMap(path("map.yaml"), map, &error)) << error;
  EXPECT_FALSE(fs::exists(path("map.yaml.tmp.abc123")));
  EXPECT_FALSE(fs::exists(path("map.pgm.tmp.def456")));
  EXPECT_TRUE(fs::exists(path("map.yaml.tmp.fresh1")));
  EXPECT_TRUE(fs::exists(path("map.yaml.tmp.toolong7")));
  EXPECT_TRUE(fs::exists(path("other.yaml.tmp.abc123")));
  EXPECT_EQ(removeStaleTemporaries(path("map.yaml"), 0.0), 1);  // the fresh one, now
  EXPECT_FALSE(fs::exists(path("map.yaml.tmp.fresh1")));
}

TEST_F(MapIo, SaveErrors) {
  OccupancyMap map;
  map.width = 2;
  map.height = 2;
  map.cells = {0, 0, 0};  // one short
  std::string error;
  EXPECT_FALSE(saveMap(path("bad.yaml"), map, &error));
  EXPECT_NE(error.find("bad.yaml"), std::string::npos) << error;
  map.cells.push_back(0);
  EXPECT_FALSE(saveMap(path("no_such_dir/m.yaml"), map, &error));
  EXPECT_NE(error.find("no_such_dir"), std::string::npos) << error;
  map.resolution_m = 0.0;
  EXPECT_FALSE(saveMap(path("m.yaml"), map, &error));
  EXPECT_NE(error.find("resolution"), std::string::npos) << error;
}

TEST_F(MapIo, MissingFilesNameTheFile) {
  std::string error = loadError("absent.yaml");
  EXPECT_NE(error.find("absent.yaml"), std::string::npos) << error;
  write("m.yaml", yaml("absent.pgm"));
  error = loadError("m.yaml");
  EXPECT_NE(error.find("absent.pgm"), std::string::npos) << error;
}

TEST_F(MapIo, BadYamlNamesTheKey) {
  write("m.pgm", p5(4, 2, kPixels));
  struct Case {
    std::string yaml;
    std::string expect;
  };
  const std::string good = yaml("m.pgm");
  auto without = [&](const std::string& key) {
    const size_t b = good.find(key + ":");
    return good.substr(0, b) + good.substr(good.find('\n', b) + 1);
  };
  auto with = [&](const std::string& key, const std::string& value) {
    const size_t b = good.find(key + ":");
    return good.substr(0, b) + key + ": " + value + good.substr(good.find('\n', b));
  };
  const std::vector<Case> cases = {
      {without("resolution"), "missing required key `resolution`"},
      {without("negate"), "`negate`"},
      {without("image"), "`image`"},
      {with("resolution", "-0.05"), "`resolution`"},
      {with("resolution", "0.05m"), "`resolution`"},
      {with("origin", "[1, 2]"), "`origin`"},
      {with("origin", "1, 2, 3"), "`origin`"},
      {with("origin", "[1, nan, 0]"), "`origin`"},
      {with("negate", "2"), "`negate`"},
      {with("occupied_thresh", "1.5"), "`occupied_thresh`"},
      {with("free_thresh", "0.7"), "must not exceed occupied_thresh"},
      {good + "mode: fancy\n", "`mode`"},
      {good + "resolution: 0.1\n", "duplicate key `resolution`"},
      {good + "just text\n", "m.yaml:7"},
  };
  for (const Case& c : cases) {
    write("m.yaml", c.yaml);
    const std::string error = loadError("m.yaml");
    EXPECT_NE(error.find(c.expect), std::string::npos) << "error: " << error << "\nyaml:\n"
                                                       << c.yaml;
    EXPECT_NE(error.find("m.yaml"), std::string::npos) << error;
  }
}

TEST_F(MapIo, BadImagesNameTheProblem) {
  write("m.yaml", yaml("m.pgm"));
  struct Case {
    std::string pgm;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"P6\n1 1\n255\nabc", "magic `P6`"},
      {"", "magic ``"},
      {"P5\n4 2\n255\n\x01\x02\x03", "truncated"},
      {"P5\n4 2\n65535\n", "maxval 65535"},
      {"P5\n4\n", "height"},
      {"P5\n0 2\n255\n", "size 0x2"},
      {"P2\n2 1\n255\n1 300\n", "bad pixel value `300`"},
      {"P2\n2 1\n255\n1\n", "truncated"},
      {"P5\n1 1\n10\n\x0b", "exceeds maxval"},
      // Headers promising gigabytes in a file of a few bytes: refused before allocating.
      {"P5\n30000 30000\n255\n\x01\x02", "a 30000x30000 image needs at least 900000001 raster"},
      {"P2\n30000 30000\n255\n1 2 3", "needs at least 1799999999 raster bytes"},
      {"P5\n40000 40000\n255\n", "exceeds the limit of 1073741824 cells"},
      {"P5\n9223372036854775807 9223372036854775807\n255\n", "exceeds the limit"},
      {"P5\n99999999999999999999 2\n255\n", "cannot read width"},
      {"P5\n-3 2\n255\n", "bad PGM size -3x2"},
  };
  for (const Case& c : cases) {
    write("m.pgm", c.pgm);
    const std::string error = loadError("m.yaml");
    EXPECT_NE(error.find(c.expect), std::string::npos) << "error: " << error;
    EXPECT_NE(error.find("m.pgm"), std::string::npos) << error;
    EXPECT_NE(error.find("m.yaml: key `image`: "), std::string::npos) << error;
  }
}

// map_server / map_saver compatibility: map_saver's --occ / --free thresholds, YAML block
// lists, scale mode with equal thresholds, untrusted files refused before allocation.

// One row of cells around map_saver's thresholds.
OccupancyMap rowMap(const std::vector<int8_t>& cells) {
  OccupancyMap map;
  map.width = static_cast<int>(cells.size());
  map.height = 1;
  map.resolution_m = 0.05;
  map.cells = cells;
  return map;
}

const std::vector<int8_t> kCells = {-1, 0, 19, 20, 21, 25, 26, 64, 65, 69, 70, 100, -50, 120};

// The raster of a saved one-row map as grey levels.
std::vector<int> raster(const std::string& pgm, size_t n) {
  std::vector<int> px;
  for (size_t i = pgm.size() - n; i < pgm.size(); ++i)
    px.push_back(static_cast<unsigned char>(pgm[i]));
  return px;
}

TEST_F(MapIo, DefaultThresholdsAreMapSaversFreeTo25OccupiedFrom65) {
  std::string error;
  ASSERT_TRUE(saveMap(path("d.yaml"), rowMap(kCells), &error)) << error;
  const std::vector<int> expected = {205, 254, 254, 254, 254, 254, 205, 205, 0, 0, 0, 0, 205, 0};
  EXPECT_EQ(raster(read("d.pgm"), kCells.size()), expected);
  // The YAML is map_saver's: fixed thresholds whatever the flags.
  const std::string y = read("d.yaml");
  EXPECT_NE(y.find("image: d.pgm\n"), std::string::npos) << y;
  EXPECT_NE(y.find("negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"), std::string::npos)
      << y;
}

TEST_F(MapIo, OccAndFreeFlagsMoveTheThresholds) {
  MapSaveOptions o;
  o.free_max_percent = 20;
  o.occupied_min_percent = 70;
  std::string error;
  ASSERT_TRUE(saveMap(path("t.yaml"), rowMap(kCells), o, &error)) << error;
  // 0..20 free; 70 and above (120 too, as map_saver does) occupied; -1, -50, 21..69 unknown.
  const std::vector<int> expected = {205, 254, 254, 254, 205, 205, 205,
                                     205, 205, 205, 0,   0,   205, 0};
  EXPECT_EQ(raster(read("t.pgm"), kCells.size()), expected);
  // Read back by the map_server loader: the trinary map of the same classes.
  OccupancyMap back;
  ASSERT_TRUE(loadMap(path("t.yaml"), &back, &error)) << error;
  const std::vector<int8_t> trinary = {-1, 0, 0, 0, -1, -1, -1, -1, -1, -1, 100, 100, -1, 100};
  EXPECT_EQ(back.cells, trinary);
  // Extremes map_saver allows: --free 0 --occ 1, --free 99 --occ 100.
  o = {0, 1};
  ASSERT_TRUE(saveMap(path("e.yaml"), rowMap({-1, 0, 1, 100}), o, &error)) << error;
  EXPECT_EQ(raster(read("e.pgm"), 4), (std::vector<int>{205, 254, 0, 0}));
  o = {99, 100};
  ASSERT_TRUE(saveMap(path("e.yaml"), rowMap({-1, 99, 100}), o, &error)) << error;
  EXPECT_EQ(raster(read("e.pgm"), 3), (std::vector<int>{205, 254, 0}));
}

TEST_F(MapIo, BadThresholdsNameTheFlagAndWriteNothing) {
  struct Case {
    MapSaveOptions o;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{25, 0}, "--occ (occupied_min_percent) = 0 must be in 1..100"},
      {{25, 101}, "--occ (occupied_min_percent) = 101"},
      {{-1, 65}, "--free (free_max_percent) = -1 must be in 0..100"},
      {{101, 65}, "--free (free_max_percent) = 101"},
      {{65, 65}, "must be below --occ"},
      {{70, 65}, "must be below --occ"},
  };
  for (const Case& c : cases) {
    EXPECT_NE(checkMapSaveOptions(c.o).find(c.expect), std::string::npos)
        << checkMapSaveOptions(c.o);
    std::string error;
    EXPECT_FALSE(saveMap(path("bad.yaml"), rowMap({0}), c.o, &error));
    EXPECT_NE(error.find(c.expect), std::string::npos) << error;
    EXPECT_NE(error.find("bad.yaml"), std::string::npos) << error;
  }
  EXPECT_EQ(checkMapSaveOptions(MapSaveOptions{}), "");
  EXPECT_FALSE(fs::exists(path("bad.yaml")));
  EXPECT_FALSE(fs::exists(path("bad.pgm")));
}

TEST_F(MapIo, OriginAsBlockList) {
  write("m.pgm", std::string("P5\n2 1\n255\n\x00\xff", 13));
  write("m.yaml",
        "image: m.pgm\nresolution: 0.05\norigin:\n  - -1.5\n  - 2.0\n  - 0.25\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("m.yaml"), &map, &error)) << error;
  EXPECT_DOUBLE_EQ(map.origin_x_m, -1.5);
  EXPECT_DOUBLE_EQ(map.origin_y_m, 2.0);
  EXPECT_DOUBLE_EQ(map.origin_yaw_rad, 0.25);
  EXPECT_EQ(map.cells, (std::vector<int8_t>{100, 0}));

  // Too few items, an item after a key with a value, an item with two values.
  write("m.yaml",
        "image: m.pgm\nresolution: 0.05\norigin:\n- 1\n- 2\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n");
  EXPECT_NE(loadError("m.yaml").find("key `origin`: must have exactly 3 numbers"),
            std::string::npos);
  write("m.yaml", yaml("m.pgm", "- 3\n"));
  EXPECT_NE(loadError("m.yaml").find("m.yaml:7: unexpected list item `- 3`"), std::string::npos);
  write("m.yaml",
        "image: m.pgm\nresolution: 0.05\norigin:\n- 1, 2\n- 3\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(loadError("m.yaml").find("m.yaml:4: unexpected list item"), std::string::npos);
  // An empty origin is still an error naming the key.
  write("m.yaml", yaml("m.pgm").replace(yaml("m.pgm").find("[-1.5, 2.25, 0.0]"), 17, ""));
  EXPECT_NE(loadError("m.yaml").find("key `origin`"), std::string::npos);
}

TEST_F(MapIo, ScaleModeWithEqualThresholdsIsDefined) {
  // occupied_thresh = free_thresh = 0.6: v = 102 has p = 0.6 exactly, neither above nor below;
  // scale gives it 1 instead of map_server's 0/0.
  write("m.pgm", std::string("P5\n3 1\n255\n\x00\x66\xff", 14));
  write("m.yaml",
        "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\n"
        "free_thresh: 0.6\nmode: scale\n");
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(path("m.yaml"), &map, &error)) << error;
  EXPECT_EQ(map.cells, (std::vector<int8_t>{100, 1, 0}));
}

TEST_F(MapIo, UntrustedFilesAreRefused) {
  // A folder where a file should be, for the YAML and for the image.
  fs::create_directory(path("dir.yaml"));
  EXPECT_NE(loadError("dir.yaml").find("dir.yaml: not a regular file"), std::string::npos);
  fs::create_directory(path("img_dir"));
  write("m.yaml", yaml("img_dir"));
  EXPECT_NE(loadError("m.yaml").find("img_dir: not a regular file"), std::string::npos);
  // A YAML far larger than any map description.
  write("big.yaml", yaml("m.pgm") + "# " + std::string(2 << 20, 'x') + "\n");
  EXPECT_NE(loadError("big.yaml").find("big.yaml: too large"), std::string::npos);
  // Thresholds are checked as numbers in [0, 1].
  write("m.pgm", std::string("P5\n1 1\n255\n\x00", 12));
  write("m.yaml",
        yaml("m.pgm").replace(yaml("m.pgm").find("free_thresh: 0.2"), 16, "free_thresh: -0.1"));
  EXPECT_NE(loadError("m.yaml").find("key `free_thresh`: must be a number in [0, 1]"),
            std::string::npos);
}

// The datasets folder: $MBOT_DATASETS, else ../shared/datasets beside the repository
// (this file is <repo>/src/mbot_core/test/map_io_test.cpp).
std::string datasetsDir() {
  if (const char* env = std::getenv("MBOT_DATASETS")) return env;
  std::error_code ec;
  fs::path file = fs::weakly_canonical(fs::path(__FILE__), ec);  // follows a symlinked package
  if (ec) file = fs::path(__FILE__);
  return (file.parent_path() / "../../../../shared/datasets").lexically_normal().string();
}

TEST(MapIoDataset, WillowGarage) {
  const std::string yaml = datasetsDir() + "/willow_garage_map/willow-2010-02-18-0.10.yaml";
  if (!fs::exists(yaml)) GTEST_SKIP() << "dataset absent: " << yaml << " (set MBOT_DATASETS)";
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(loadMap(yaml, &map, &error)) << error;
  EXPECT_EQ(map.width, 566);
  EXPECT_EQ(map.height, 608);
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.1);
  // Counts from an independent reading of the PGM (a few lines of Python, map_server's rule).
  int occupied = 0;
  int free = 0;
  int unknown = 0;
  for (int8_t c : map.cells) {
    occupied += c == kOccupiedCell;
    free += c == kFreeCell;
    unknown += c == kUnknownCell;
  }
  EXPECT_EQ(occupied, 544);
  EXPECT_EQ(free, 109207);
  EXPECT_EQ(unknown, 234377);
  // The image's first dark pixel (value 99, p = 0.61: unknown) is at image row 36, col 182.
  EXPECT_EQ(map.at(182, 608 - 1 - 36), kUnknownCell);
  EXPECT_EQ(map.at(0, 607), kUnknownCell);  // top-left corner is 205 grey
}

}  // namespace
}  // namespace mbot::common
