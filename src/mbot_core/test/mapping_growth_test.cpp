// A map that grows (LogOddsGrid::growToInclude, SlamSystem with max_map_size_m) and no-return
// rays bounded by no_return_clear_m.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/scan_preparation.h"
#include "mbot_core/slam/slam_state.h"
#include "mbot_core/slam/slam_system.h"

namespace mbot {
namespace {

using common::CellBox;
using common::GridGrowth;
using common::GridGrowthOptions;
using common::LogOddsGrid;
using common::LogOddsGridOptions;

LogOddsGridOptions smallGrid() {
  LogOddsGridOptions o;
  o.width_cells = 10;
  o.height_cells = 8;
  o.resolution_m = 0.1;
  o.origin_x_m = -0.5;
  o.origin_y_m = -0.4;
  return o;
}

TEST(CellBox, AddDilateClip) {
  CellBox b;
  EXPECT_TRUE(b.empty());
  EXPECT_TRUE(b.dilated(3).empty());
  b.add(2, 3);
  b.add(-1, 5);
  EXPECT_EQ(b.min_col, -1);
  EXPECT_EQ(b.max_col, 2);
  EXPECT_EQ(b.min_row, 3);
  EXPECT_EQ(b.max_row, 5);
  const CellBox d = b.dilated(2);
  EXPECT_EQ(d.min_col, -3);
  EXPECT_EQ(d.max_row, 7);
  const CellBox c = d.clipped(4, 6);
  EXPECT_EQ(c.min_col, 0);
  EXPECT_EQ(c.max_col, 3);
  EXPECT_EQ(c.min_row, 1);
  EXPECT_EQ(c.max_row, 5);
  EXPECT_TRUE((CellBox{10, 10, 12, 12}).clipped(4, 6).empty());
}

TEST(LogOddsGridGrowth, UpdatesAreTrackedAsOneChangedBox) {
  LogOddsGrid g(smallGrid());
  EXPECT_TRUE(g.changedCells().empty());
  g.update(2, 3, 1.0f);
  g.update(7, 1, -1.0f);
  EXPECT_FALSE(g.update(20, 1, 1.0f));  // outside: not a change
  EXPECT_EQ(g.changedCells().min_col, 2);
  EXPECT_EQ(g.changedCells().max_col, 7);
  EXPECT_EQ(g.changedCells().min_row, 1);
  EXPECT_EQ(g.changedCells().max_row, 3);
  g.clearChangedCells();
  EXPECT_TRUE(g.changedCells().empty());
}

TEST(LogOddsGridGrowth, GrowingKeepsEveryCellAtItsWorldPosition) {
  LogOddsGrid g(smallGrid());
  // A pattern of states, remembered by world position.
  struct Mark {
    double x, y;
    float l;
  };
  std::vector<Mark> marks;
  for (int row = 0; row < g.height(); ++row) {
    for (int col = 0; col < g.width(); ++col) {
      if ((col * 3 + row) % 4 != 0) continue;
      const float l = 0.25f * (col - row);
      g.update(col, row, l);
      double x = 0, y = 0;
      g.cellToWorld(col, row, &x, &y);
      marks.push_back({x, y, g.at(col, row)});
    }
  }
  GridGrowthOptions growth;
  growth.max_width_cells = 100;
  growth.max_height_cells = 100;
  growth.margin_cells = 3;
  // A point 1 m left and 0.5 m below the grid.
  int col = 0, row = 0;
  EXPECT_FALSE(g.worldToCell(-1.55, -0.95, &col, &row));
  CellBox box;
  box.add(col, row);
  const GridGrowth r = g.growToInclude(box, growth);
  ASSERT_TRUE(r.grew);
  EXPECT_FALSE(r.limited);
  // The left side needs 11 cells, plus max(3, 10 / 4) margin; the bottom 6 plus max(3, 8 / 4).
  EXPECT_EQ(r.shift_cols, 14);
  EXPECT_EQ(r.shift_rows, 9);
  EXPECT_EQ(g.width(), 24);
  EXPECT_EQ(g.height(), 17);
  EXPECT_NEAR(g.originXM(), -0.5 - 1.4, 1e-12);
  EXPECT_NEAR(g.originYM(), -0.4 - 0.9, 1e-12);
  EXPECT_TRUE(g.worldToCell(-1.55, -0.95, &col, &row));
  for (const Mark& m : marks) {
    ASSERT_TRUE(g.worldToCell(m.x, m.y, &col, &row));
    EXPECT_EQ(g.at(col, row), m.l);
    EXPECT_TRUE(g.observed(col, row));
  }
  // New cells are unknown; the changed box moved with its cells.
  EXPECT_FALSE(g.observed(0, 0));
  EXPECT_EQ(g.changedCells().min_col, 14);
  EXPECT_EQ(g.changedCells().min_row, 9);
  // Already inside: nothing happens.
  EXPECT_FALSE(g.growToInclude(CellBox{1, 1, 2, 2}, growth).grew);
}

TEST(LogOddsGridGrowth, TheMaximumSizeLimitsGrowthAndSaysSo) {
  LogOddsGrid g(smallGrid());
  GridGrowthOptions growth;
  growth.max_width_cells = 16;
  growth.max_height_cells = 8;  // no room upwards at all
  growth.margin_cells = 5;
  const GridGrowth r = g.growToInclude(CellBox{-30, 2, 3, 20}, growth);
  EXPECT_TRUE(r.grew);
  EXPECT_TRUE(r.limited);
  EXPECT_EQ(g.width(), 16);  // as far as allowed towards the box
  EXPECT_EQ(r.shift_cols, 6);
  EXPECT_EQ(g.height(), 8);
  // A request that fits without its margin still fits (margin dropped, not the cells).
  LogOddsGrid h(smallGrid());
  const GridGrowth f = h.growToInclude(CellBox{0, 0, 13, 3}, growth);
  EXPECT_FALSE(f.limited);
  EXPECT_EQ(h.width(), 16);
  EXPECT_EQ(f.shift_cols, 0);
  // The default options (no maximum) never grow.
  LogOddsGrid k(smallGrid());
  EXPECT_FALSE(k.growToInclude(CellBox{-3, 0, 3, 3}, GridGrowthOptions{}).grew);
}

// A room-free world: one ray straight ahead to a wall `range` m away, from a robot at x.
common::LaserRays oneRay(double range, bool hit) {
  common::LaserRays rays;
  common::LaserRay r;
  r.end_x = static_cast<float>(range);
  r.hit = hit;
  rays.rays.push_back(r);
  return rays;
}

slam::SlamSystemOptions mappingOptions(double max_map_size_m) {
  slam::SlamSystemOptions o;
  o.mode = slam::SlamMode::kMapping;
  o.grid = smallGrid();  // 1 x 0.8 m around the start
  o.mapper.max_range_m = 5.0;
  o.max_map_size_m = max_map_size_m;
  o.map_grow_margin_m = 0.2;
  return o;
}

TEST(SlamSystemGrowth, RaysBeyondTheEdgeAreMappedAfterGrowth) {
  slam::SlamSystem slam(mappingOptions(20.0), 1);
  const slam::SlamUpdate u = slam.update({0, 0, 0}, oneRay(3.0, true));
  EXPECT_TRUE(u.map_grew);
  EXPECT_FALSE(u.map_limit_reached);
  const LogOddsGrid& g = *slam.grid();
  int col = 0, row = 0;
  ASSERT_TRUE(g.worldToCell(3.0, 0.0, &col, &row));  // the wall, 2.5 m beyond the first grid
  EXPECT_GT(g.at(col, row), 0.0f);
  ASSERT_TRUE(g.worldToCell(1.5, 0.0, &col, &row));
  EXPECT_LT(g.at(col, row), 0.0f);
  // The origin moved by whole cells only.
  const double shift = (-0.5 - g.originXM()) / 0.1;
  EXPECT_NEAR(shift, std::round(shift), 1e-9);
  // The published map follows.
  EXPECT_EQ(slam.map().width, g.width());
  // The robot drives off the initial grid (no ray needed for that to count).
  common::LaserRays behind = oneRay(0.5, true);
  const slam::SlamUpdate v = slam.update({-4.0, 0, 0}, behind);
  EXPECT_TRUE(v.map_grew);
  EXPECT_TRUE(slam.grid()->worldToCell(-4.0, 0.0, &col, &row));
}

TEST(SlamSystemGrowth, TheMaximumSizeIsReportedAndAFixedGridToo) {
  slam::SlamSystem slam(mappingOptions(2.0), 1);
  const slam::SlamUpdate u = slam.update({0, 0, 0}, oneRay(4.0, true));
  EXPECT_TRUE(u.map_limit_reached);
  EXPECT_LE(slam.grid()->width() * 0.1, 2.0 + 1e-9);
  EXPECT_LE(slam.grid()->height() * 0.1, 2.0 + 1e-9);
  // A fixed grid (0) never grows but says when a scan leaves it.
  slam::SlamSystem fixed(mappingOptions(0.0), 1);
  const slam::SlamUpdate f = fixed.update({0, 0, 0}, oneRay(4.0, true));
  EXPECT_FALSE(f.map_grew);
  EXPECT_TRUE(f.map_limit_reached);
  EXPECT_EQ(fixed.grid()->width(), 10);
  const slam::SlamUpdate in = fixed.update({0, 0, 0}, oneRay(0.3, true));
  EXPECT_FALSE(in.map_limit_reached);
}

TEST(SlamSystemGrowth, OptionsNameTheBadKey) {
  slam::SlamSystemOptions o = mappingOptions(0.5);  // below the 1 m initial width
  EXPECT_NE(o.validate().find("max_map_size_m"), std::string::npos) << o.validate();
  o.max_map_size_m = 5000.0;  // 100000 cells a side at 0.1 m... too many
  o.grid.resolution_m = 0.01;
  EXPECT_NE(o.validate().find("max_map_size_m"), std::string::npos) << o.validate();
  o = mappingOptions(20.0);
  o.map_grow_margin_m = -1.0;
  EXPECT_NE(o.validate().find("map_grow_margin_m"), std::string::npos) << o.validate();
}

TEST(SlamSystemGrowth, AGrownMapIsRestoredAsItWas) {
  slam::SlamSystem slam(mappingOptions(20.0), 1);
  slam.update({0, 0, 0}, oneRay(3.0, true));
  slam::SlamSnapshot s = slam.snapshot();
  // Through the checksummed encoding, as the node's respawn does.
  slam::SlamSnapshot decoded;
  std::string error;
  ASSERT_TRUE(slam::decodeSlamSnapshot(slam::encodeSlamSnapshot(s), &decoded, &error)) << error;
  slam::SlamSystem fresh(mappingOptions(20.0), 2);
  ASSERT_TRUE(fresh.restore(decoded, 0.0, 0.0, &error)) << error;
  EXPECT_EQ(fresh.grid()->width(), slam.grid()->width());
  EXPECT_EQ(fresh.grid()->originXM(), slam.grid()->originXM());
  EXPECT_EQ(fresh.grid()->logOdds(), slam.grid()->logOdds());
  // A fixed-size or a smaller maximum refuses it, naming the fit.
  slam::SlamSystem fixed(mappingOptions(0.0), 2);
  EXPECT_FALSE(fixed.restore(decoded, 0.0, 0.0, &error));
  EXPECT_NE(error.find("is not the configured one"), std::string::npos) << error;
  slam::SlamSystem small(mappingOptions(2.0), 2);
  EXPECT_FALSE(small.restore(decoded, 0.0, 0.0, &error));
}

TEST(SlamSystemGrowth, LocalizationReportsLeavingTheKnownMap) {
  slam::SlamSystemOptions o;
  o.mode = slam::SlamMode::kLocalization;
  o.filter.num_particles = 50;
  slam::SlamSystem slam(o, 1);
  common::OccupancyMap map;
  map.width = 20;
  map.height = 20;
  map.resolution_m = 0.1;
  map.origin_x_m = -1.0;
  map.origin_y_m = -1.0;
  map.cells.assign(400, common::kFreeCell);
  std::string error;
  ASSERT_TRUE(slam.setKnownMap(map, &error)) << error;
  slam.update({0, 0, 0}, oneRay(0.5, true));
  slam::SlamUpdate u = slam.update({0.01, 0, 0}, oneRay(0.5, true));
  EXPECT_FALSE(u.pose_off_map);
  EXPECT_EQ(u.rays_checked, 1);
  EXPECT_EQ(u.rays_off_map, 0);
  u = slam.update({0.02, 0, 0}, oneRay(3.0, true));
  EXPECT_EQ(u.rays_off_map, 1);
  slam.setPose({5.0, 0.0, 0.0}, 0.0, 0.0);
  u = slam.update({0.03, 0, 0}, oneRay(0.5, true));
  EXPECT_TRUE(u.pose_off_map);
}

// ---------------------------------------------------------------------------------------------
// No-return rays.

slam::LaserScan scanOf(std::vector<float> ranges) {
  slam::LaserScan s;
  s.angle_min = 0.0;
  s.angle_increment = 0.1;
  s.range_min = 0.1;
  s.range_max = 12.0;
  s.ranges = std::move(ranges);
  return s;
}

double rayLength(const common::LaserRay& r) {
  return std::hypot(r.end_x - r.origin_x, r.end_y - r.origin_y);
}

TEST(NoReturnRays, ClearOnlyUpToTheBound) {
  const float inf = std::numeric_limits<float>::infinity();
  // +inf, at range_max, a return beyond max_range_m (8 m), a hit.
  const slam::LaserScan scan = scanOf({inf, 12.0f, 8.0f, 2.0f});
  slam::ScanPreparationOptions o;
  o.max_range_m = 5.0;
  o.deskew = false;
  common::LaserRays rays;

  // Default: as before, every non-hit ray out to max_range_m.
  slam::ScanPreparationStats st = slam::prepareScan(scan, {}, 0.0, nullptr, o, &rays);
  ASSERT_EQ(rays.rays.size(), 4u);
  EXPECT_NEAR(rayLength(rays.rays[0]), 5.0, 1e-5);
  EXPECT_NEAR(rayLength(rays.rays[1]), 5.0, 1e-5);

  o.no_return_clear_m = 1.5;
  st = slam::prepareScan(scan, {}, 0.0, nullptr, o, &rays);
  ASSERT_EQ(rays.rays.size(), 4u);
  EXPECT_NEAR(rayLength(rays.rays[0]), 1.5, 1e-5);
  EXPECT_FALSE(rays.rays[0].hit);
  EXPECT_NEAR(rayLength(rays.rays[1]), 1.5, 1e-5);
  EXPECT_NEAR(rayLength(rays.rays[2]), 5.0, 1e-5);  // it did return: free to max_range_m
  EXPECT_FALSE(rays.rays[2].hit);
  EXPECT_TRUE(rays.rays[3].hit);

  o.no_return_clear_m = 0.0;
  st = slam::prepareScan(scan, {}, 0.0, nullptr, o, &rays);
  ASSERT_EQ(rays.rays.size(), 2u);
  EXPECT_EQ(st.rays_no_return_dropped, 2);
  EXPECT_EQ(rays.rays_skipped, 0);
  EXPECT_NEAR(rayLength(rays.rays[0]), 5.0, 1e-5);

  o.no_return_clear_m = -1.0;
  EXPECT_NE(o.validate().find("no_return_clear_m"), std::string::npos);
}

TEST(NoReturnRays, TheMapperBoundsThemToo) {
  const float inf = std::numeric_limits<float>::infinity();
  LogOddsGridOptions go;
  go.width_cells = 200;
  go.height_cells = 20;
  go.resolution_m = 0.05;
  go.origin_x_m = -0.5;
  go.origin_y_m = -0.5;
  auto freeCellsAlongX = [&](double bound) {
    slam::MapperOptions mo;
    mo.max_range_m = 5.0;
    mo.no_return_clear_m = bound;
    slam::Mapper mapper(mo);
    LogOddsGrid grid(go);
    mapper.integrateScan({0, 0, 0}, {inf}, 0.0, 0.1, 0.1, 12.0, &grid);
    int n = 0;
    for (int col = 0; col < grid.width(); ++col) n += grid.observed(col, 10) ? 1 : 0;
    return n;
  };
  EXPECT_EQ(freeCellsAlongX(std::numeric_limits<double>::infinity()), 101);  // to 5 m
  EXPECT_EQ(freeCellsAlongX(1.0), 21);                                       // to 1 m
  EXPECT_EQ(freeCellsAlongX(0.0), 0);
}

}  // namespace
}  // namespace mbot
