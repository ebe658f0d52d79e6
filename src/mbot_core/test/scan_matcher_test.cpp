#include "mbot_core/slam/scan_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "scan_match_world.h"

namespace mbot::slam {
namespace {

using geometry::Pose2D;

TEST(ScanMatcher, OptionsAreValidated) {
  ScanMatcherOptions o;
  EXPECT_EQ(o.validate(), "");
  o.resolution_m = 0.0;
  EXPECT_NE(o.validate("m.").find("m.resolution_m"), std::string::npos);
  o = {};
  o.coarse_factor = 0;
  EXPECT_NE(o.validate().find("coarse_factor"), std::string::npos);
  EXPECT_THROW(ScanMatcher{o}, std::invalid_argument);
}

TEST(ScanMatcher, ScoreIsOneOnTheReferenceAndLowOffIt) {
  ScanMatcher m({});
  std::vector<Point2> wall;
  for (int i = 0; i < 40; ++i) wall.push_back({1.0, -1.0 + 0.05 * i});
  m.setReference(wall);
  // The kernel is sampled at cell centres (up to half a cell from a point) and interpolated.
  EXPECT_GT(m.score(wall, {}), 0.75);
  EXPECT_LT(m.score(wall, {0.3, 0.0, 0.0}), 0.01);  // 6 sigma away
  EXPECT_EQ(m.score({}, {}), 0.0);
}

TEST(ScanMatcher, NoReferenceOrNoPointsIsInvalid) {
  ScanMatcher m({});
  EXPECT_FALSE(m.match({{1, 1}}, {}, {}).valid);
  m.setReference({{1, 1}});
  EXPECT_FALSE(m.match({}, {}, {}).valid);
  EXPECT_FALSE(m.match({{NAN, 0}}, {}, {}).valid);
}

// Scans from two poses 0.4 m apart in the synthetic hall; the second is matched against the
// first with a guess that is off by (0.7 m, -0.5 m, 0.15 rad): the search must find the true
// relative pose to within a few centimetres and half a degree.
TEST(ScanMatcher, FindsAKnownOffsetFromAFarGuess) {
  const sim::World world = test_worlds::loopHall();
  std::mt19937_64 rng(3);
  const Pose2D a{3.0, 3.0, 0.1};
  const Pose2D b{3.4, 3.1, 0.25};
  const common::LaserRays ra = test_worlds::castScan(world, a, 12.0, 0.01, rng);
  const common::LaserRays rb = test_worlds::castScan(world, b, 12.0, 0.01, rng);
  ScanMatcher m({});
  m.setReference(test_worlds::hitPoints(ra));
  const Pose2D truth = geometry::between(a, b);
  const Pose2D guess{truth.x + 0.7, truth.y - 0.5, truth.theta + 0.15};
  const MatchResult r =
      m.match(thinPoints(test_worlds::hitPoints(rb), 0.1), guess, {1.0, 0.3}, 0.3);
  ASSERT_TRUE(r.valid);
  EXPECT_GT(r.score, 0.6);
  EXPECT_NEAR(r.pose.x, truth.x, 0.03);
  EXPECT_NEAR(r.pose.y, truth.y, 0.03);
  EXPECT_NEAR(geometry::angleDiff(r.pose.theta, truth.theta), 0.0, 0.01);
  // Branch and bound scored far fewer poses than the whole window holds
  // (41 x 41 translations x ~2 * 0.3 / 0.004 angles).
  EXPECT_LT(r.evaluated, 41L * 41 * 150 / 4);
}

TEST(ScanMatcher, SameResultAsAnExhaustiveSearchOnSmallWindows) {
  // coarse_factor 1 makes every bound exact: the same optimum must come out.
  const sim::World world = test_worlds::loopHall();
  std::mt19937_64 rng(4);
  const common::LaserRays ra = test_worlds::castScan(world, {16, 4, 1.0}, 10.0, 0.01, rng);
  const common::LaserRays rb = test_worlds::castScan(world, {16.2, 4.3, 1.1}, 10.0, 0.01, rng);
  const Pose2D truth = geometry::between({16, 4, 1.0}, {16.2, 4.3, 1.1});
  ScanMatcherOptions exhaustive;
  exhaustive.coarse_factor = 1;
  ScanMatcher m1(exhaustive), m8({});
  m1.setReference(test_worlds::hitPoints(ra));
  m8.setReference(test_worlds::hitPoints(ra));
  const auto q = thinPoints(test_worlds::hitPoints(rb), 0.1);
  const MatchResult r1 = m1.match(q, {truth.x + 0.1, truth.y, truth.theta}, {0.25, 0.05});
  const MatchResult r8 = m8.match(q, {truth.x + 0.1, truth.y, truth.theta}, {0.25, 0.05});
  EXPECT_NEAR(r1.pose.x, r8.pose.x, 1e-9);
  EXPECT_NEAR(r1.pose.y, r8.pose.y, 1e-9);
  EXPECT_NEAR(r1.pose.theta, r8.pose.theta, 1e-9);
  EXPECT_NEAR(r1.score, r8.score, 1e-9);
  EXPECT_GT(r8.evaluated, 0);
}

// Verification: a scan from another part of the building does not reach the score a true
// match reaches, so a threshold between the two rejects it.
TEST(ScanMatcher, AWrongPlaceScoresBelowTheAcceptanceThreshold) {
  const sim::World world = test_worlds::loopHall();
  std::mt19937_64 rng(5);
  const common::LaserRays here = test_worlds::castScan(world, {3, 3, 0}, 12.0, 0.01, rng);
  const common::LaserRays same = test_worlds::castScan(world, {3.2, 3.1, 0.05}, 12.0, 0.01, rng);
  // The opposite corner: corridors of the same width, different boxes.
  const common::LaserRays elsewhere = test_worlds::castScan(world, {17, 17, M_PI}, 12.0, 0.01, rng);
  ScanMatcher m({});
  m.setReference(test_worlds::hitPoints(here));
  const double threshold = 0.55;
  const MatchResult good =
      m.match(thinPoints(test_worlds::hitPoints(same), 0.1), {0, 0, 0}, {1.0, 0.4}, 0.0);
  const MatchResult bad =
      m.match(thinPoints(test_worlds::hitPoints(elsewhere), 0.1), {0, 0, 0}, {1.0, 0.4}, 0.0);
  EXPECT_GT(good.score, threshold);
  EXPECT_LT(bad.score, threshold);
  // With the threshold given, the search does not report the wrong place as a match.
  const MatchResult gated =
      m.match(thinPoints(test_worlds::hitPoints(elsewhere), 0.1), {0, 0, 0}, {1.0, 0.4}, threshold);
  EXPECT_LT(gated.score, threshold);
}

// The continuous fit recovers a sub-cell offset the 5 cm grid cannot: two scans 17 mm / 23 mm /
// 0.2 deg apart (less than a cell), reference thinned to 5 cm as the back end keeps it.
TEST(ScanMatcher, RefineRecoversASubCellOffset) {
  const sim::World world = test_worlds::loopHall();
  std::mt19937_64 rng(11);
  const Pose2D a{3.0, 3.0, 0.1};
  const Pose2D b{3.017, 2.977, 0.1035};
  const common::LaserRays ra = test_worlds::castScan(world, a, 10.0, 0.002, rng);
  const common::LaserRays rb = test_worlds::castScan(world, b, 10.0, 0.002, rng);
  ScanMatcher m({});
  m.setReference(thinPoints(test_worlds::hitPoints(ra), 0.05));
  const Pose2D truth = geometry::between(a, b);
  const std::vector<Point2> query = thinPoints(test_worlds::hitPoints(rb), 0.05);
  const MatchResult grid = m.match(query, {0, 0, 0}, {0.3, 0.1}, 0.0);
  ASSERT_TRUE(grid.valid);
  const RefineResult fit = m.refine(query, grid.pose);
  ASSERT_TRUE(fit.valid);
  EXPECT_GT(fit.inlier_fraction, 0.8);
  const double grid_err = std::hypot(grid.pose.x - truth.x, grid.pose.y - truth.y);
  const double fit_err = std::hypot(fit.pose.x - truth.x, fit.pose.y - truth.y);
  EXPECT_LT(fit_err, 0.004) << "grid's error " << grid_err;
  EXPECT_NEAR(geometry::angleDiff(fit.pose.theta, truth.theta), 0.0, 0.001);
  // From the zero guess (the sub-cell offset itself) too.
  const RefineResult from_zero = m.refine(query, {0, 0, 0});
  ASSERT_TRUE(from_zero.valid);
  EXPECT_NEAR(from_zero.pose.x, truth.x, 0.004);
  EXPECT_NEAR(from_zero.pose.y, truth.y, 0.004);
  EXPECT_LT(fit.rms_m, 0.01);
}

// A featureless corridor (two long parallel walls along x): the fit pins y and theta but not x,
// and its covariance says so.
TEST(ScanMatcher, RefineCovarianceIsLargeAlongACorridor) {
  std::vector<Point2> walls;
  for (int i = 0; i <= 200; ++i) {
    walls.push_back({-5.0 + 0.05 * i, -1.0});
    walls.push_back({-5.0 + 0.05 * i, 1.0});
  }
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Point2> query;
  for (int i = 0; i <= 120; ++i) {  // the middle 6 m, seen from (0.0, 0.02)
    query.push_back({-3.0 + 0.05 * i, -1.02 + noise(rng)});
    query.push_back({-3.0 + 0.05 * i, 0.98 + noise(rng)});
  }
  ScanMatcher m({});
  m.setReference(walls);
  const RefineResult fit = m.refine(query, {0.01, 0.0, 0.0});
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.pose.y, 0.02, 0.003);
  EXPECT_NEAR(fit.pose.theta, 0.0, 0.002);
  EXPECT_GT(fit.covariance(0, 0), 100.0 * fit.covariance(1, 1));
}

TEST(ScanMatcher, RefineWithoutReferenceOrPointsIsInvalid) {
  ScanMatcher m({});
  EXPECT_FALSE(m.refine({{1, 1}}, {}).valid);
  m.setReference({{1, 1}, {1, 1.05}, {1, 1.1}});
  EXPECT_FALSE(m.refine({}, {}).valid);
  EXPECT_FALSE(m.refine({{1, 1}}, {NAN, 0, 0}).valid);
  // Everything out of reach: no pairs.
  const RefineResult far = m.refine({{1, 1}, {1, 1.05}, {1, 1.1}}, {5, 5, 0});
  EXPECT_FALSE(far.valid);
  EXPECT_DOUBLE_EQ(far.pose.x, 5.0);
  RefineOptions bad;
  bad.huber_m = 0.0;
  EXPECT_NE(bad.validate("r.").find("r.huber_m"), std::string::npos);
}

TEST(ScanMatcher, ThinPointsKeepsOnePerCell) {
  const auto out = thinPoints({{0.01, 0.01}, {0.02, 0.03}, {0.2, 0.0}, {-0.01, 0.0}}, 0.1);
  EXPECT_EQ(out.size(), 3u);
}

}  // namespace
}  // namespace mbot::slam
