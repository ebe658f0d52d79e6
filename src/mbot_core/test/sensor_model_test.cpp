#include "mbot_core/slam/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "mbot_core/common/distance_transform.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/likelihood_field.h"
#include "mcl_test_worlds.h"

namespace mbot::slam {
namespace {

using geometry::Pose2D;

common::LaserRays raysTo(const std::vector<std::pair<float, float>>& ends, bool hit = true) {
  common::LaserRays rays;
  for (const auto& [x, y] : ends) {
    common::LaserRay r;
    r.end_x = x;
    r.end_y = y;
    r.hit = hit;
    rays.rays.push_back(r);
  }
  return rays;
}

PreparedScan prepared(const common::LaserRays& rays, const RaySelectionOptions& o = {}) {
  PreparedScan scan;
  prepareScan(rays, o, &scan);
  return scan;
}

common::LogOddsGrid tinyGrid() {
  common::LogOddsGridOptions o;
  o.width_cells = 5;
  o.height_cells = 5;
  o.resolution_m = 1.0;
  o.origin_x_m = 0.0;
  o.origin_y_m = 0.0;
  common::LogOddsGrid grid(o);
  grid.update(2, 2, 3.5f);   // occupied
  grid.update(4, 4, 2.0f);   // occupied, weaker
  grid.update(0, 0, -1.0f);  // free
  return grid;
}

// ----------------------------------------------------------------------------------------------
// Ray selection

TEST(SensorModelRays, PrepareScanKeepsHitRaysWithStrideAndMaxBeams) {
  common::LaserRays rays;
  for (int i = 0; i < 10; ++i) {
    common::LaserRay r;
    r.end_x = static_cast<float>(i);
    r.hit = i != 3;  // 9 hit rays: 0 1 2 4 5 6 7 8 9
    rays.rays.push_back(r);
  }
  rays.rays[5].end_y = NAN;  // non-finite end points are dropped: 0 1 2 4 6 7 8 9
  EXPECT_EQ(prepared(rays).end_x, (std::vector<float>{0, 1, 2, 4, 6, 7, 8, 9}));
  RaySelectionOptions o;
  o.ray_stride = 3;
  EXPECT_EQ(prepared(rays, o).end_x, (std::vector<float>{0, 4, 8}));
  o.ray_stride = 1;
  o.max_beams = 4;  // evenly spaced over the 8: indices 0 2 4 6
  EXPECT_EQ(prepared(rays, o).end_x, (std::vector<float>{0, 2, 6, 8}));
  o.ray_stride = 0;
  EXPECT_EQ(o.validate("r."), "r.ray_stride must be >= 1");
}

// ----------------------------------------------------------------------------------------------
// Simplified likelihood field (seed Algorithm 2)

TEST(SensorModelSimplified, HandComputedScoreOnTinyGrid) {
  SimplifiedLikelihoodFieldOptions o;
  o.temperature = 2.0;
  SimplifiedLikelihoodField model(o);
  model.setMap(tinyGrid());
  // Per-cell table, q / temperature.
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(2, 2), 3.5f / 2);         // H > 0
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(1, 1), 0.5f * 3.5f / 2);  // (+1, +1) neighbour
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(3, 3), 0.5f * 2.0f / 2);  // (+1, +1) before (-1, -1)
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(3, 2), 0.0f);             // diagonal only, not (+1,0)
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(0, 0), 0.0f);             // free
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(4, 3), 0.0f);             // unknown, no neighbour
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(-1, 0), 0.0f);            // off the map
  EXPECT_FLOAT_EQ(model.offMapLogLikelihood(), 0.0f);

  // A 3-ray scan (plus a no-return ray, ignored) from the body at the origin.
  common::LaserRays rays = raysTo({{2.5f, 2.5f}, {1.5f, 1.5f}, {3.5f, 3.5f}});
  rays.rays.push_back(common::LaserRay{0, 0, 2.5f, 2.5f, false});
  const PreparedScan scan = prepared(rays);
  ASSERT_EQ(scan.size(), 3u);
  const double q = 3.5 + 0.5 * 3.5 + 0.5 * 2.0;
  EXPECT_NEAR(model.score(scan, {0, 0, 0}), q, 1e-5);
  EXPECT_NEAR(model.logLikelihood(scan, {0, 0, 0}), q / 2.0, 1e-6);
  // The same end points seen from a translated, rotated body at (1, 3) heading -90 degrees:
  // body (bx, by) -> world (1 + by, 3 - bx).
  const common::LaserRays rotated = raysTo({{0.5f, 1.5f}, {1.5f, 0.5f}, {-0.5f, 2.5f}});
  EXPECT_NEAR(model.score(prepared(rotated), {1, 3, -M_PI / 2}), q, 1e-4);
  // Translated only, heading 0: (2.5, 2.5) -> 3.5; (1.5, 3.5) and (3.5, 1.5) score 0.
  const common::LaserRays shifted = raysTo({{1.5f, -0.5f}, {0.5f, 0.5f}, {2.5f, -1.5f}});
  EXPECT_NEAR(model.score(prepared(shifted), {1, 3, 0}), 3.5, 1e-5);
  // Off the map scores 0.
  EXPECT_EQ(model.score(scan, {100, 0, 0}), 0.0);
  EXPECT_EQ(model.logLikelihood(PreparedScan{}, {0, 0, 0}), 0.0);
}

TEST(SensorModelSimplified, KnownOccupancyMapUsesConfiguredLogOdds) {
  SimplifiedLikelihoodFieldOptions o;
  o.temperature = 1.0;
  o.known_map_occupied_log_odds = 4.0;
  SimplifiedLikelihoodField model(o);
  common::OccupancyMap m;
  m.width = 3;
  m.height = 3;
  m.resolution_m = 0.5;
  m.origin_x_m = -1.0;
  m.origin_y_m = 2.0;
  m.cells = {0, 0, 0, 0, 100, -1, 0, 0, 0};
  model.setMap(m);
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(1, 1), 4.0f);
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(0, 0), 2.0f);
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(2, 2), 2.0f);
  EXPECT_FLOAT_EQ(model.cellLogLikelihood(2, 1), 0.0f);  // unknown
  EXPECT_FLOAT_EQ(model.pointLogLikelihood(-0.25, 2.75), 4.0f);
}

TEST(SensorModelSimplified, ValidateNamesTheBadField) {
  SimplifiedLikelihoodFieldOptions o;
  o.zeta = 1.5;
  EXPECT_EQ(o.validate("s."), "s.zeta must be in [0, 1]");
  o = SimplifiedLikelihoodFieldOptions{};
  o.rays.max_beams = -1;
  EXPECT_NE(o.validate("s.").find("s.rays.max_beams"), std::string::npos);
  EXPECT_THROW(SimplifiedLikelihoodField{o}, std::invalid_argument);
}

// ----------------------------------------------------------------------------------------------
// Distance transform and Gaussian likelihood field

TEST(SensorModelDistanceTransform, HandCheckedSmallGrid) {
  // 5 x 4, occupied (1, 1) and (4, 3).
  const int w = 5, h = 4;
  std::vector<unsigned char> occ(w * h, 0);
  occ[1 * w + 1] = 1;
  occ[3 * w + 4] = 1;
  const std::vector<float> d2 = common::squaredDistanceTransform(occ, w, h, 100);
  const std::vector<float> expected = {2, 1, 2, 5, 9,   // row 0: (4,0) -> (4,3) is 9, (1,1) is 10
                                       1, 0, 1, 4, 4,   // row 1
                                       2, 1, 2, 2, 1,   // row 2: (3,2) -> (4,3) is 2
                                       5, 4, 4, 1, 0};  // row 3
  EXPECT_EQ(d2, expected);
  // Capped at cap^2.
  const std::vector<float> capped = common::squaredDistanceTransform(occ, w, h, 2);
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(capped[i], std::min(expected[i], 4.0f));
  // Nothing occupied: everything at the cap.
  const std::vector<float> empty =
      common::squaredDistanceTransform(std::vector<unsigned char>(6, 0), 3, 2, 7);
  EXPECT_EQ(empty, std::vector<float>(6, 49.0f));
}

TEST(SensorModelDistanceTransform, MatchesBruteForceOnRandomGrid) {
  const int w = 37, h = 23;
  std::mt19937_64 rng(5);
  std::vector<unsigned char> occ(w * h);
  for (auto& c : occ) c = (rng() % 29 == 0) ? 1 : 0;
  const int cap = 9;
  const std::vector<float> d2 = common::squaredDistanceTransform(occ, w, h, cap);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      int best = cap * cap;
      for (int r2 = 0; r2 < h; ++r2) {
        for (int c2 = 0; c2 < w; ++c2) {
          if (occ[r2 * w + c2]) best = std::min(best, (r - r2) * (r - r2) + (c - c2) * (c - c2));
        }
      }
      ASSERT_EQ(d2[r * w + c], static_cast<float>(best)) << c << "," << r;
    }
  }
}

TEST(SensorModelGaussian, HandComputedTableAndOffMap) {
  GaussianLikelihoodFieldOptions o;
  o.sigma_hit_m = 0.2;
  o.z_hit = 0.8;
  o.z_rand = 0.2;
  o.range_max_m = 10.0;
  o.max_dist_m = 0.5;
  GaussianLikelihoodField model(o);
  common::OccupancyMap m;
  m.width = 10;
  m.height = 10;
  m.resolution_m = 0.1;
  m.origin_x_m = 1.0;
  m.origin_y_m = -1.0;
  m.cells.assign(100, common::kFreeCell);
  m.cells[5 * 10 + 5] = common::kOccupiedCell;
  m.cells[0] = common::kUnknownCell;  // unknown: scored like free
  m.cells[9] = 49;                    // below occupied_min_value: free
  model.setMap(m);
  auto expected = [&](double d) { return std::log(0.8 * std::exp(-d * d / 0.08) + 0.02); };
  EXPECT_NEAR(model.distanceM(5, 5), 0.0, 1e-12);
  EXPECT_NEAR(model.distanceM(8, 5), 0.3, 1e-9);
  EXPECT_NEAR(model.distanceM(7, 6), std::sqrt(0.05), 1e-9);
  EXPECT_NEAR(model.distanceM(0, 0), 0.5, 1e-12);  // sqrt(0.5) capped at max_dist_m
  EXPECT_NEAR(model.cellLogLikelihood(5, 5), expected(0.0), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(8, 5), expected(0.3), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(7, 6), expected(std::sqrt(0.05)), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(0, 0), expected(0.5), 1e-6);
  EXPECT_NEAR(model.offMapLogLikelihood(), std::log(0.02), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(10, 0), std::log(0.02), 1e-6);

  // A 3-ray scan: cell (5,5) centre, cell (8,5), off the map. Body at (1.2, -0.6), heading 90
  // degrees: body (bx, by) -> world (1.2 - by, -0.6 + bx).
  const common::LaserRays rays = raysTo({{0.15f, -0.35f}, {0.15f, -0.65f}, {0.0f, 5.0f}});
  const double ll = model.logLikelihood(prepared(rays), {1.2, -0.6, M_PI / 2});
  EXPECT_NEAR(ll, expected(0.0) + expected(0.3) + std::log(0.02), 1e-5);
}

TEST(SensorModelGaussian, DistanceToCellEdgeSubtractsHalfACell) {
  GaussianLikelihoodFieldOptions o;
  o.sigma_hit_m = 0.2;
  o.z_hit = 0.8;
  o.z_rand = 0.2;
  o.range_max_m = 10.0;
  o.max_dist_m = 0.5;
  o.distance_to_cell_edge = true;
  GaussianLikelihoodField model(o);
  common::OccupancyMap m;
  m.width = 10;
  m.height = 10;
  m.resolution_m = 0.1;
  m.cells.assign(100, common::kFreeCell);
  m.cells[5 * 10 + 5] = common::kOccupiedCell;
  model.setMap(m);
  auto expected = [&](double d) { return std::log(0.8 * std::exp(-d * d / 0.08) + 0.02); };
  // distanceM() stays the centre distance; the table uses max(0, d - 0.05).
  EXPECT_NEAR(model.distanceM(6, 5), 0.1, 1e-9);
  EXPECT_NEAR(model.cellLogLikelihood(5, 5), expected(0.0), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(6, 5), expected(0.05), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(8, 5), expected(0.25), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(7, 6), expected(std::sqrt(0.05) - 0.05), 1e-6);
  EXPECT_NEAR(model.cellLogLikelihood(0, 0), expected(0.5), 1e-6);  // capped
}

TEST(SensorModelGaussian, LogOddsGridThresholdedLikeToOccupancyMap) {
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  common::LogOddsGrid grid = tinyGrid();  // occupied (2,2), (4,4)
  model.setMap(grid);
  EXPECT_EQ(model.distanceM(2, 2), 0.0);
  EXPECT_EQ(model.distanceM(4, 4), 0.0);
  EXPECT_NEAR(model.distanceM(0, 0), std::min(std::sqrt(8.0), 1.0), 1e-9);  // capped at 1 m
  EXPECT_NEAR(model.distanceM(3, 4), 1.0, 1e-9);
}

TEST(SensorModelGaussian, RotatedMapOrigin) {
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  common::OccupancyMap m;
  m.width = 4;
  m.height = 2;
  m.resolution_m = 1.0;
  m.origin_x_m = 10.0;
  m.origin_y_m = 0.0;
  m.origin_yaw_rad = M_PI / 2;  // grid x along world y
  m.cells.assign(8, common::kFreeCell);
  m.cells[3] = common::kOccupiedCell;  // (3, 0): grid point (3.5, 0.5) = world (9.5, 3.5)
  model.setMap(m);
  EXPECT_FLOAT_EQ(model.pointLogLikelihood(9.5, 3.5), model.cellLogLikelihood(3, 0));
  EXPECT_FLOAT_EQ(model.pointLogLikelihood(10.5, 3.5), model.offMapLogLikelihood());
  const common::LaserRays rays = raysTo({{1.0f, 0.0f}});
  // Body at (9.5, 2.5) heading +y: its ray ends at (9.5, 3.5).
  EXPECT_NEAR(model.logLikelihood(prepared(rays), {9.5, 2.5, M_PI / 2}),
              model.cellLogLikelihood(3, 0), 1e-6);
}

TEST(SensorModelGaussian, ValidateNamesTheBadField) {
  GaussianLikelihoodFieldOptions o;
  o.sigma_hit_m = 0.0;
  EXPECT_EQ(o.validate("g."), "g.sigma_hit_m must be finite and > 0");
  o = GaussianLikelihoodFieldOptions{};
  o.z_rand = 0.0;
  EXPECT_NE(o.validate().find("z_rand"), std::string::npos);
  try {
    GaussianLikelihoodField model(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("GaussianLikelihoodFieldOptions.z_rand"),
              std::string::npos);
  }
}

// ----------------------------------------------------------------------------------------------
// Both models on a room: the true pose scores higher than shifted or rotated ones.

TEST(SensorModelLikelihood, AlignedPoseScoresHigherThanShiftedOrRotated) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  const Pose2D truth{1.3, 1.1, 0.4};
  std::mt19937_64 rng(9);
  const PreparedScan scan = prepared(mcl_test::simulateScan(world, truth, &rng, 0.01));
  ASSERT_GT(scan.size(), 300u);

  SimplifiedLikelihoodField simplified{SimplifiedLikelihoodFieldOptions{}};
  simplified.setMap(mcl_test::toLogOdds(map));
  GaussianLikelihoodField gaussian{GaussianLikelihoodFieldOptions{}};
  gaussian.setMap(map);
  const std::vector<Pose2D> wrong = {{1.4, 1.1, 0.4},  {1.3, 1.0, 0.4}, {1.35, 1.15, 0.4},
                                     {1.3, 1.1, 0.5},  {1.3, 1.1, 0.3}, {2.5, 2.0, 0.4},
                                     {1.3, 1.1, -2.74}};
  for (const LikelihoodField* model : {static_cast<const LikelihoodField*>(&simplified),
                                       static_cast<const LikelihoodField*>(&gaussian)}) {
    const double at_truth = model->logLikelihood(scan, truth);
    for (const Pose2D& p : wrong) {
      EXPECT_GT(at_truth, model->logLikelihood(scan, p) + 1.0)
          << (model == &gaussian ? "gaussian" : "simplified") << " at " << p.x << " " << p.y << " "
          << p.theta;
    }
    // Batch scoring equals single-pose scoring.
    ParticleVector particles;
    for (const Pose2D& p : wrong) particles.push_back({p, 1.0});
    std::vector<double> lls;
    model->logLikelihoods(scan, particles, &lls);
    ASSERT_EQ(lls.size(), wrong.size());
    for (size_t i = 0; i < wrong.size(); ++i) {
      EXPECT_EQ(lls[i], model->logLikelihood(scan, wrong[i]));
    }
  }
  // The simplified model's table matches Algorithm 2 evaluated directly on the grid, for every
  // ray at the true pose.
  const common::LogOddsGrid grid = mcl_test::toLogOdds(map);
  double q = 0.0;
  for (size_t i = 0; i < scan.size(); ++i) {
    const double c = std::cos(truth.theta), s = std::sin(truth.theta);
    const double x = truth.x + c * scan.end_x[i] - s * scan.end_y[i];
    const double y = truth.y + s * scan.end_x[i] + c * scan.end_y[i];
    int col, row;
    grid.worldToCell(x, y, &col, &row);
    if (grid.at(col, row) > 0) {
      q += grid.at(col, row);
    } else if (grid.at(col + 1, row + 1) > 0) {
      q += 0.5 * grid.at(col + 1, row + 1);
    } else if (grid.at(col - 1, row - 1) > 0) {
      q += 0.5 * grid.at(col - 1, row - 1);
    }
  }
  EXPECT_NEAR(simplified.score(scan, truth), q, 1e-3);
}

TEST(SensorModelLikelihood, NoMapOrNonFinitePoseIsOffMap) {
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  const PreparedScan scan = prepared(raysTo({{1, 0}, {0, 1}}));
  EXPECT_FALSE(model.hasMap());
  EXPECT_EQ(model.logLikelihood(scan, {0, 0, 0}), 2.0 * model.offMapLogLikelihood());
  model.setMap(mcl_test::asymmetricRoom());
  EXPECT_TRUE(model.hasMap());
  EXPECT_NEAR(model.logLikelihood(scan, {NAN, 0, 0}), 2.0 * model.offMapLogLikelihood(), 1e-6);
  EXPECT_NEAR(model.logLikelihood(scan, {1e12, -1e12, 0}), 2.0 * model.offMapLogLikelihood(), 1e-6);
}

}  // namespace
}  // namespace mbot::slam

namespace {

// A 3 x 1 known map whose middle cell is occupied, scored with and without interpolation.
TEST(SlamLikelihoodInterpolation, BilinearBetweenCellCentresAndCellValueWithout) {
  mbot::common::OccupancyMap map;
  map.width = 3;
  map.height = 1;
  map.resolution_m = 1.0;
  map.cells = {0, 100, 0};
  mbot::slam::SimplifiedLikelihoodFieldOptions o;
  o.temperature = 1.0;
  o.known_map_occupied_log_odds = 4.0;
  mbot::slam::SimplifiedLikelihoodField nearest(o);
  nearest.setMap(map);
  o.rays.interpolate = true;
  mbot::slam::SimplifiedLikelihoodField smooth(o);
  smooth.setMap(map);

  auto score = [](const mbot::slam::LikelihoodField& f, double x, double y) {
    mbot::slam::PreparedScan scan;
    for (int k = 0; k < 5; ++k) {  // five copies: the SIMD path (4) and the scalar tail (1)
      scan.end_x.push_back(static_cast<float>(x));
      scan.end_y.push_back(static_cast<float>(y));
    }
    return f.logLikelihood(scan, {0.0, 0.0, 0.0}) / 5.0;
  };
  // At the occupied cell's centre both give its value.
  EXPECT_NEAR(score(nearest, 1.5, 0.5), 4.0, 1e-5);
  EXPECT_NEAR(score(smooth, 1.5, 0.5), 4.0, 1e-5);
  // A quarter cell left of the centre: nearest still 4, bilinear 3/4 of the way to the free
  // neighbour's 0 -> 3.
  EXPECT_NEAR(score(nearest, 1.25, 0.5), 4.0, 1e-5);
  EXPECT_NEAR(score(smooth, 1.25, 0.5), 3.0, 1e-5);
  // Just either side of the cell boundary at x = 1: nearest jumps 0 -> 4, bilinear is
  // continuous (both 2).
  EXPECT_NEAR(score(nearest, 0.999, 0.5), 0.0, 1e-5);
  EXPECT_NEAR(score(nearest, 1.001, 0.5), 4.0, 1e-5);
  EXPECT_NEAR(score(smooth, 0.999, 0.5), 2.0, 0.01);
  EXPECT_NEAR(score(smooth, 1.001, 0.5), 2.0, 0.01);
  // Vertically off the 1-row map by half a cell: blends with the off-map value (0 here).
  EXPECT_NEAR(score(smooth, 1.5, 1.0), 2.0, 1e-5);
  // Far off the map: the off-map value.
  EXPECT_NEAR(score(smooth, 50.0, -30.0), 0.0, 1e-6);
}

}  // namespace
