#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/scan_preparation.h"

namespace mbot::slam {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kRangeMin = 0.1;
constexpr double kRangeMax = 12.0;

// 5 x 5 cells of 1 m, origin (0, 0): cell (c, r) spans [c, c+1) x [r, r+1).
common::LogOddsGrid grid5x5() {
  common::LogOddsGridOptions o;
  o.width_cells = 5;
  o.height_cells = 5;
  o.resolution_m = 1.0;
  o.origin_x_m = 0.0;
  o.origin_y_m = 0.0;
  return common::LogOddsGrid(o);
}

MapperOptions mapperOptions() {
  MapperOptions o;  // l_occ 3.5, l_free -1
  o.max_range_m = 3.0;
  return o;
}

// expected[row][col] with row 0 (bottom, y in [0, 1)) FIRST, i.e. printed upside down.
void expectLogOdds(const common::LogOddsGrid& grid, const float (&expected)[5][5]) {
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      EXPECT_FLOAT_EQ(grid.at(col, row), expected[row][col]) << "col " << col << " row " << row;
    }
  }
}

TEST(MappingMapper, DefaultOptionsMatchSeedAndValidate) {
  const MapperOptions o;
  EXPECT_FLOAT_EQ(o.l_occ, 3.5f);
  EXPECT_FLOAT_EQ(o.l_free, -1.0f);
  EXPECT_EQ(o.validate(), "");
  MapperOptions bad;
  bad.l_free = 1.0f;
  EXPECT_EQ(bad.validate("m."), "m.l_free must be finite and < 0");
  bad = MapperOptions{};
  bad.min_range_m = bad.max_range_m;
  EXPECT_NE(bad.validate().find("min_range_m"), std::string::npos);
  EXPECT_THROW(Mapper{bad}, std::invalid_argument);
}

// One ray from the centre of cell (0, 0) to the centre of cell (3, 2): Bresenham cells
// (0,0) (1,1) (2,1) (3,2) (y = 2x/3 rounds to 0, 1, 1, 2). The laser is yawed so that the
// pose's theta and angle_min both enter the bearing.
TEST(MappingMapper, OneHitRayMatchesLiteralTable) {
  common::LogOddsGrid grid = grid5x5();
  const double bearing = std::atan2(2.0, 3.0);
  const geometry::Pose2D laser{0.5, 0.5, 0.3};
  const std::vector<float> ranges = {static_cast<float>(std::sqrt(13.0))};
  // max_range_m 3 would turn this 3.6 m return into a no-return ray; allow it.
  MapperOptions o = mapperOptions();
  o.max_range_m = 5.0;
  Mapper mapper(o);
  const ScanIntegrationStats stats =
      mapper.integrateScan(laser, ranges, bearing - 0.3, 0.1, kRangeMin, kRangeMax, &grid);
  EXPECT_EQ(stats.rays_used, 1);
  EXPECT_EQ(stats.rays_hit, 1);
  EXPECT_EQ(stats.rays_skipped, 0);
  const float expected[5][5] = {
      {-1, 0, 0, 0, 0},   // row 0
      {0, -1, -1, 0, 0},  // row 1
      {0, 0, 0, 3.5, 0},  // row 2
      {0, 0, 0, 0, 0},    // row 3
      {0, 0, 0, 0, 0},    // row 4
  };
  expectLogOdds(grid, expected);

  const int8_t U = common::kUnknownCell, F = common::kFreeCell, O = common::kOccupiedCell;
  const std::vector<int8_t> occupancy = {F, U, U, U, U,  //
                                         U, F, F, U, U,  //
                                         U, U, U, O, U,  //
                                         U, U, U, U, U,  //
                                         U, U, U, U, U};
  EXPECT_EQ(grid.toOccupancyMap().cells, occupancy);
}

TEST(MappingMapper, MaxRangeAndInfRaysClearButMarkNothing) {
  common::LogOddsGrid grid = grid5x5();
  Mapper mapper(mapperOptions());  // max_range_m 3
  // Ray 0 along +x: +inf. Ray 1 along +y: exactly range_max. Ray 2 along -x (mostly off the
  // map): a 4.5 m return, beyond max_range_m, so a no-return ray too.
  const std::vector<float> ranges = {kInf, static_cast<float>(kRangeMax), 4.5f};
  const double kHalfPi = std::acos(0.0);
  const ScanIntegrationStats stats =
      mapper.integrateScan({0.5, 0.5, 0.0}, ranges, 0.0, kHalfPi, kRangeMin, kRangeMax, &grid);
  EXPECT_EQ(stats.rays_used, 3);
  EXPECT_EQ(stats.rays_hit, 0);
  EXPECT_EQ(stats.rays_skipped, 0);
  // Each ray reaches 3 m: x or y = 3.5, so cells 0..3 along each axis, end cell included. The
  // laser cell (0, 0) is passed by rays 0 and 1; ray 2 points at -x and only touches (0, 0).
  const float expected[5][5] = {
      {-3, -1, -1, -1, 0},  // row 0
      {-1, 0, 0, 0, 0},     // row 1
      {-1, 0, 0, 0, 0},     // row 2
      {-1, 0, 0, 0, 0},     // row 3
      {0, 0, 0, 0, 0},      // row 4
  };
  expectLogOdds(grid, expected);
  for (int8_t cell : grid.toOccupancyMap().cells) EXPECT_NE(cell, common::kOccupiedCell);
}

TEST(MappingMapper, NaNAndTooShortRaysAreSkipped) {
  common::LogOddsGrid grid = grid5x5();
  MapperOptions o = mapperOptions();
  o.min_range_m = 0.5;  // stricter than the scan's 0.1
  Mapper mapper(o);
  const std::vector<float> ranges = {kNaN, 0.05f, 0.3f, -kInf, 2.0f};
  const ScanIntegrationStats stats =
      mapper.integrateScan({0.5, 0.5, 0.0}, ranges, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
  EXPECT_EQ(stats.rays_skipped, 4);
  EXPECT_EQ(stats.rays_used, 1);
  EXPECT_EQ(stats.rays_hit, 1);
  // Only the 2 m ray along +x: (0,0) (1,0) free, (2,0) hit.
  const float expected[5][5] = {
      {-1, -1, 3.5, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0},
  };
  expectLogOdds(grid, expected);
}

TEST(MappingMapper, RaysLeavingOrStartingOffTheMapAreClipped) {
  common::LogOddsGrid grid = grid5x5();
  MapperOptions o = mapperOptions();
  o.max_range_m = 20.0;
  Mapper mapper(o);
  // From the centre of (2, 2) along +x for 10 m: hit cell (12, 2) is off the map.
  ScanIntegrationStats stats =
      mapper.integrateScan({2.5, 2.5, 0.0}, {10.0f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
  EXPECT_EQ(stats.rays_used, 1);
  // From (-2.5, 4.5), off the map, along +x for 4 m: hit cell (1, 4); only (0, 4) is free.
  stats = mapper.integrateScan({-2.5, 4.5, 0.0}, {4.0f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
  EXPECT_EQ(stats.rays_used, 1);
  const float expected[5][5] = {
      {0, 0, 0, 0, 0},     // row 0
      {0, 0, 0, 0, 0},     // row 1
      {0, 0, -1, -1, -1},  // row 2
      {0, 0, 0, 0, 0},     // row 3
      {-1, 3.5, 0, 0, 0},  // row 4
  };
  expectLogOdds(grid, expected);
  // A laser far away and rays pointing anywhere touch nothing and do not hang.
  stats =
      mapper.integrateScan({1e12, -1e12, 0.0}, {5.0f, kInf}, 0.0, 1.0, kRangeMin, kRangeMax, &grid);
  EXPECT_EQ(stats.rays_used, 2);
  expectLogOdds(grid, expected);
}

TEST(MappingMapper, RejectsBadScansWhole) {
  common::LogOddsGrid grid = grid5x5();
  Mapper mapper(mapperOptions());
  const std::vector<float> ranges = {1.0f, 2.0f};
  EXPECT_EQ(mapper.integrateScan({NAN, 0.5, 0.0}, ranges, 0.0, 0.1, kRangeMin, kRangeMax, &grid)
                .rays_skipped,
            2);
  EXPECT_EQ(mapper.integrateScan({0.5, 0.5, 0.0}, ranges, 0.0, NAN, kRangeMin, kRangeMax, &grid)
                .rays_skipped,
            2);
  EXPECT_EQ(mapper.integrateScan({0.5, 0.5, 0.0}, ranges, 0.0, 0.1, kRangeMin, kRangeMax, nullptr)
                .rays_skipped,
            2);
  for (int8_t cell : grid.toOccupancyMap().cells) EXPECT_EQ(cell, common::kUnknownCell);
}

TEST(MappingMapper, RepeatedScansClampAtTheGridLimits) {
  common::LogOddsGrid grid = grid5x5();  // clamp [-10, 10]
  Mapper mapper(mapperOptions());
  for (int i = 0; i < 50; ++i) {
    mapper.integrateScan({0.5, 0.5, 0.0}, {2.0f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
  }
  EXPECT_FLOAT_EQ(grid.at(0, 0), -10.0f);
  EXPECT_FLOAT_EQ(grid.at(1, 0), -10.0f);
  EXPECT_FLOAT_EQ(grid.at(2, 0), 10.0f);
  EXPECT_EQ(grid.toOccupancyMap().at(2, 0), common::kOccupiedCell);
  EXPECT_EQ(grid.toOccupancyMap().at(1, 0), common::kFreeCell);
}

// ------------------------------------------------------------------ prepared rays (LaserRays)

common::LaserRays raysOf(std::vector<common::LaserRay> rays, int skipped = 0) {
  common::LaserRays r;
  r.rays = std::move(rays);
  r.rays_skipped = skipped;
  return r;
}

// The ray of OneHitRayMatchesLiteralTable, now given in a body frame: the body is at (1, 0.5)
// facing +y (body x = world y, body y = -world x) and the ray starts off-centre at body
// (0, 0.5) = world (0.5, 0.5), ending at body (2, -2.5) = world (3.5, 2.5).
TEST(MappingMapper, IntegrateRaysMatchesLiteralTable) {
  common::LogOddsGrid grid = grid5x5();
  MapperOptions o = mapperOptions();
  o.max_range_m = 5.0;
  Mapper mapper(o);
  const ScanIntegrationStats stats = mapper.integrateRays(
      {1.0, 0.5, std::acos(0.0)}, raysOf({{0.0f, 0.5f, 2.0f, -2.5f, true}}, 2), &grid);
  EXPECT_EQ(stats.rays_used, 1);
  EXPECT_EQ(stats.rays_hit, 1);
  EXPECT_EQ(stats.rays_skipped, 2);  // carried over from the preparation
  const float expected[5][5] = {
      {-1, 0, 0, 0, 0},   // row 0
      {0, -1, -1, 0, 0},  // row 1
      {0, 0, 0, 3.5, 0},  // row 2
      {0, 0, 0, 0, 0},    // row 3
      {0, 0, 0, 0, 0},    // row 4
  };
  expectLogOdds(grid, expected);
}

TEST(MappingMapper, IntegrateRaysNoReturnRangeLimitsAndRejection) {
  common::LogOddsGrid grid = grid5x5();
  MapperOptions o = mapperOptions();  // max_range_m 3
  o.min_range_m = 0.5;
  Mapper mapper(o);
  const float nan = kNaN;
  const ScanIntegrationStats stats =
      mapper.integrateRays({0.5, 0.5, 0.0},
                           raysOf({
                               {0.0f, 0.0f, 3.0f, 0.0f, false},  // no return: clears 4 cells
                               {0.0f, 0.0f, 0.0f, 4.5f, true},   // beyond 3 m: no return at 3 m
                               {0.0f, 0.0f, 0.3f, 0.0f, true},   // shorter than 0.5 m: skipped
                               {nan, 0.0f, 1.0f, 1.0f, true},    // non-finite: skipped
                           }),
                           &grid);
  EXPECT_EQ(stats.rays_used, 2);
  EXPECT_EQ(stats.rays_hit, 0);
  EXPECT_EQ(stats.rays_skipped, 2);
  const float expected[5][5] = {
      {-2, -1, -1, -1, 0},  // row 0
      {-1, 0, 0, 0, 0},     // row 1
      {-1, 0, 0, 0, 0},     // row 2
      {-1, 0, 0, 0, 0},     // row 3
      {0, 0, 0, 0, 0},      // row 4
  };
  expectLogOdds(grid, expected);
  const common::LaserRays two = raysOf({{0, 0, 1, 0, true}, {0, 0, 2, 0, true}}, 1);
  EXPECT_EQ(mapper.integrateRays({NAN, 0.0, 0.0}, two, &grid).rays_skipped, 3);
  EXPECT_EQ(mapper.integrateRays({0.5, 0.5, 0.0}, two, nullptr).rays_skipped, 3);
  expectLogOdds(grid, expected);
}

// integrateScan and ScanPreparer + integrateRays give the same map for a random scan.
TEST(MappingMapper, IntegrateRaysAgreesWithIntegrateScan) {
  common::LogOddsGridOptions go;  // 10 m x 10 m at 0.05 m around the origin
  common::LogOddsGrid by_scan(go);
  common::LogOddsGrid by_rays(go);
  MapperOptions mo;
  mo.min_range_m = 0.2;
  Mapper mapper(mo);
  slam::ScanPreparationOptions po;
  po.min_range_m = mo.min_range_m;
  po.max_range_m = mo.max_range_m;
  const slam::ScanPreparer prep(po);

  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> range(0.0f, 8.0f);
  slam::LaserScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2.0 * M_PI / 360;
  scan.range_min = 0.15;
  scan.range_max = 7.0;
  for (int i = 0; i < 360; ++i) scan.ranges.push_back(i % 17 == 0 ? kInf : range(rng));
  const geometry::Pose2D laser{0.37, -1.21, 2.5};
  const ScanIntegrationStats a =
      mapper.integrateScan(laser, scan.ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                           scan.range_max, &by_scan);
  common::LaserRays rays;
  prep.prepare(scan, {}, 0.0, nullptr, &rays);
  const ScanIntegrationStats b = mapper.integrateRays(laser, rays, &by_rays);
  EXPECT_EQ(a.rays_used, b.rays_used);
  EXPECT_EQ(a.rays_hit, b.rays_hit);
  EXPECT_EQ(a.rays_skipped, b.rays_skipped);
  int differing = 0;
  for (int row = 0; row < go.height_cells; ++row) {
    for (int col = 0; col < go.width_cells; ++col) {
      if (by_scan.at(col, row) != by_rays.at(col, row)) ++differing;
    }
  }
  EXPECT_EQ(differing, 0);
}

}  // namespace
}  // namespace mbot::slam

namespace mbot::slam {
namespace {

// A laser at the centre of cell (0, 2) looking along +x; a wall cell at (2, 2) seen once.
TEST(MappingMapper, NoReturnRayStopsBeforeAKnownWall) {
  common::LogOddsGrid grid = grid5x5();
  Mapper mapper(mapperOptions());
  const geometry::Pose2D laser{0.5, 2.5, 0.0};
  mapper.integrateScan(laser, {2.0f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);  // hit in (2, 2)
  ASSERT_FLOAT_EQ(grid.at(2, 2), 3.5f);
  // Dropouts (+inf) along the same bearing: they clear up to the wall, never the wall itself or
  // the unknown cell behind it (max_range 3 m would reach cell (3, 2)).
  for (int i = 0; i < 10; ++i) {
    mapper.integrateScan(laser, {kInf}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
  }
  EXPECT_FLOAT_EQ(grid.at(2, 2), 3.5f);
  EXPECT_FALSE(grid.observed(3, 2));
  EXPECT_FLOAT_EQ(grid.at(1, 2), -10.0f);  // -1 from the hit, -10 more, clamped at -10
  EXPECT_FLOAT_EQ(grid.at(0, 2), -10.0f);
  // Without the wall the same rays clear through to the end cell.
  common::LogOddsGrid open = grid5x5();
  mapper.integrateScan(laser, {kInf}, 0.0, 0.0, kRangeMin, kRangeMax, &open);
  EXPECT_FLOAT_EQ(open.at(3, 2), -1.0f);
}

TEST(MappingMapper, ProtectedWallCellsSurviveGrazingHitRays) {
  MapperOptions o = mapperOptions();
  o.max_range_m = 5.0;
  o.protect_log_odds = 5.0f;
  MapperOptions off = o;
  off.protect_log_odds = 0.0f;
  MapperOptions bad = o;
  bad.protect_log_odds = -1.0f;
  EXPECT_NE(bad.validate().find("protect_log_odds"), std::string::npos);
  for (const bool protect : {true, false}) {
    common::LogOddsGrid grid = grid5x5();
    Mapper mapper(protect ? o : off);
    const geometry::Pose2D laser{0.5, 2.5, 0.0};
    // Two hits make (2, 2) a confirmed wall (7 > 5).
    for (int i = 0; i < 2; ++i) {
      mapper.integrateScan(laser, {2.0f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
    }
    // Rays that pass through (2, 2) and end beyond it (a wall thinner than a cell, seen at a
    // grazing angle from the next pose) would erode it by l_free each.
    for (int i = 0; i < 5; ++i) {
      mapper.integrateScan(laser, {3.0f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
    }
    EXPECT_FLOAT_EQ(grid.at(2, 2), protect ? 7.0f : 2.0f) << protect;
    EXPECT_FLOAT_EQ(grid.at(1, 2), -7.0f);  // free cells are cleared either way
  }
}

// A face first seen from afar, one cell off (cell (3, 2)), then from nearer through that cell to
// the true face behind it (cell (4, 2)): with l_occ_range_m the two far hits add
// 3.5 * 1.5 / 3.2 each, stay below protect_log_odds and the nearer rays clear the cell; without
// it they protect it for good.
TEST(MappingMapper, FarHitsAddLessSoNearerRaysClearThem) {
  MapperOptions o = mapperOptions();
  o.max_range_m = 5.0;
  o.protect_log_odds = 5.0f;
  o.l_occ_range_m = 1.5;
  MapperOptions bad = o;
  bad.l_occ_range_m = -1.0;
  EXPECT_NE(bad.validate().find("l_occ_range_m"), std::string::npos);
  bad.l_occ_range_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(bad.validate().find("l_occ_range_m"), std::string::npos);
  MapperOptions off = o;
  off.l_occ_range_m = 0.0;
  const float far = 3.5f * 1.5f / 3.2f;
  const geometry::Pose2D laser{0.5, 2.5, 0.0};
  for (const bool scaled : {true, false}) {
    common::LogOddsGrid grid = grid5x5();
    Mapper mapper(scaled ? o : off);
    for (int i = 0; i < 2; ++i) {
      mapper.integrateScan(laser, {3.2f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
    }
    EXPECT_FLOAT_EQ(grid.at(3, 2), scaled ? 2 * far : 7.0f) << scaled;
    for (int i = 0; i < 4; ++i) {
      mapper.integrateScan(laser, {4.2f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
    }
    EXPECT_FLOAT_EQ(grid.at(3, 2), scaled ? 2 * far - 4.0f : 7.0f) << scaled;
    if (scaled) {
      EXPECT_LT(grid.at(3, 2), 0.0f) << "the off cell is free again";
    }
    EXPECT_FLOAT_EQ(grid.at(4, 2), scaled ? 4 * (3.5f * 1.5f / 4.2f) : 10.0f) << scaled;  // clamped
  }
  // A hit within l_occ_range_m adds l_occ; integrateRays scales by the segment's length.
  common::LogOddsGrid grid = grid5x5();
  Mapper mapper(o);
  mapper.integrateScan(laser, {1.2f}, 0.0, 0.0, kRangeMin, kRangeMax, &grid);
  EXPECT_FLOAT_EQ(grid.at(1, 2), 3.5f);
  common::LogOddsGrid by_rays = grid5x5();
  mapper.integrateRays(laser, raysOf({{0.0f, 0.0f, 3.2f, 0.0f, true}}), &by_rays);
  EXPECT_FLOAT_EQ(by_rays.at(3, 2), far);
}

}  // namespace
}  // namespace mbot::slam
