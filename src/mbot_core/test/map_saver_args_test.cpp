// The command line of mbot_slam's map_saver (mapping/map_saver_args): map_saver 1.14's flags,
// defaults and ranges; every bad argument named.
#include "mbot_core/common/map_saver_args.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace mbot::common {
namespace {

TEST(MapSaverArgs, DefaultsAreMapSavers) {
  const MapSaverArgsResult r = parseMapSaverArgs({});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.args.basename, "map");
  EXPECT_EQ(r.args.save.occupied_min_percent, 65);
  EXPECT_EQ(r.args.save.free_max_percent, 25);
  EXPECT_EQ(r.args.timeout_s, 60.0);
  EXPECT_FALSE(r.args.help);
  EXPECT_EQ(mapSaverYamlPath(r.args), "map.yaml");
}

TEST(MapSaverArgs, AllFlags) {
  const MapSaverArgsResult r =
      parseMapSaverArgs({"--occ", "70", "-f", "/tmp/maps/lab", "--free", "10", "--timeout", "2.5"});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.args.basename, "/tmp/maps/lab");
  EXPECT_EQ(r.args.save.occupied_min_percent, 70);
  EXPECT_EQ(r.args.save.free_max_percent, 10);
  EXPECT_EQ(r.args.timeout_s, 2.5);
  EXPECT_EQ(mapSaverYamlPath(r.args), "/tmp/maps/lab.yaml");
  // As map_saver: the suffix is appended whatever the name.
  EXPECT_EQ(mapSaverYamlPath(parseMapSaverArgs({"-f", "m.yaml"}).args), "m.yaml.yaml");
  EXPECT_TRUE(parseMapSaverArgs({"-h"}).args.help);
  EXPECT_TRUE(parseMapSaverArgs({"--help"}).ok);
  EXPECT_EQ(parseMapSaverArgs({"--timeout", "0"}).args.timeout_s, 0.0);
  EXPECT_NE(std::string(mapSaverUsage()).find("--occ PERCENT"), std::string::npos);
}

TEST(MapSaverArgs, BadArgumentsAreNamed) {
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"-f"}, "-f: a value must follow"},
      {{"--occ"}, "--occ: a value must follow"},
      {{"--occ", "abc"}, "--occ: `abc` is not a whole number"},
      {{"--occ", "65%"}, "--occ: `65%`"},
      {{"--free", "2.5"}, "--free: `2.5` is not a whole number"},
      {{"--occ", "0"}, "--occ (occupied_min_percent) = 0 must be in 1..100"},
      {{"--occ", "101"}, "--occ (occupied_min_percent) = 101"},
      {{"--free", "-1"}, "--free (free_max_percent) = -1"},
      {{"--free", "70"}, "must be below --occ (occupied_min_percent) = 65"},
      {{"--free", "30", "--occ", "30"}, "must be below --occ"},
      {{"--timeout", "-1"}, "--timeout: `-1` must be a number of seconds >= 0"},
      {{"--timeout", "inf"}, "--timeout: `inf`"},
      {{"-f", ""}, "-f: `` is not a file base name"},
      {{"-f", "maps/"}, "-f: `maps/` is not a file base name"},
      {{"map.yaml"}, "unknown argument `map.yaml`"},
      {{"--occ", "99999999999999"}, "--occ: `99999999999999` is not a whole number"},
  };
  for (const Case& c : cases) {
    const MapSaverArgsResult r = parseMapSaverArgs(c.args);
    EXPECT_FALSE(r.ok) << c.expect;
    EXPECT_NE(r.error.find(c.expect), std::string::npos) << "error: " << r.error;
  }
}

}  // namespace
}  // namespace mbot::common
