#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "mbot_core/eval/trajectory_io.h"
#include "mbot_core/eval/trajectory_metrics.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::eval {
namespace {

using geometry::Pose2D;

TEST(EvalThreeCorneredHat, RecoversEachMeasurementsOwnNoise) {
  // Three independent noisy measurements of the same motions: 1, 2 and 4 cm per axis.
  std::mt19937 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> move(-1.0, 1.0);
  const double sigma[3] = {0.01, 0.02, 0.04};
  std::vector<Pose2D> m[3];
  for (int i = 0; i < 20000; ++i) {
    const Pose2D truth{move(rng), move(rng), 0.5 * move(rng)};
    for (int k = 0; k < 3; ++k) {
      m[k].push_back(geometry::compose(truth, {sigma[k] * unit(rng), sigma[k] * unit(rng), 0.0}));
    }
  }
  const ThreeCorneredHat h = threeCorneredHat(m[0], m[1], m[2]);
  EXPECT_EQ(h.pairs, 20000);
  // Variance of a 2D error with std s per axis: 2 s^2.
  EXPECT_NEAR(h.var_a_m2, 2 * 0.01 * 0.01, 0.3 * 2 * 0.01 * 0.01);
  EXPECT_NEAR(h.var_b_m2, 2 * 0.02 * 0.02, 0.1 * 2 * 0.02 * 0.02);
  EXPECT_NEAR(h.var_c_m2, 2 * 0.04 * 0.04, 0.05 * 2 * 0.04 * 0.04);
  EXPECT_GT(h.mean_bc_m, h.mean_ac_m);
  EXPECT_GT(h.mean_ac_m, h.mean_ab_m);

  // Identical a and b: all the difference to c is c's.
  const ThreeCorneredHat same = threeCorneredHat(m[0], m[0], m[2]);
  EXPECT_NEAR(same.var_a_m2, 0.0, 1e-12);
  EXPECT_NEAR(same.mean_ab_m, 0.0, 1e-12);
  // Non-finite triples are skipped; unequal lengths use the common prefix.
  std::vector<Pose2D> short_a(m[0].begin(), m[0].begin() + 10);
  short_a[3].x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(threeCorneredHat(short_a, m[1], m[2]).pairs, 9);
  EXPECT_EQ(threeCorneredHat({}, m[1], m[2]).pairs, 0);
}

TEST(EvalAlign, RecoversARigidMotion) {
  const std::vector<Pose2D> est = {{0, 0, 0}, {1, 0, 0.1}, {1, 2, 0.2}, {-1, 3, 0.3}};
  const Pose2D t = {1.0, 2.0, M_PI / 2};
  std::vector<Pose2D> ref;
  for (const Pose2D& p : est) ref.push_back(geometry::compose(t, p));
  const Pose2D a = alignSE2(est, ref);
  EXPECT_NEAR(a.x, 1.0, 1e-12);
  EXPECT_NEAR(a.y, 2.0, 1e-12);
  EXPECT_NEAR(a.theta, M_PI / 2, 1e-12);
  const AteResult aligned = absoluteTrajectoryError(est, ref, true);
  EXPECT_EQ(aligned.samples, 4);
  EXPECT_NEAR(aligned.rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(aligned.heading_rmse_rad, 0.0, 1e-12);
  const AteResult raw = absoluteTrajectoryError(est, ref, false);
  EXPECT_GT(raw.rmse_m, 1.0);
}

TEST(EvalAte, HandComputedTwoPointCase) {
  // Estimate (0,0), (2,0); reference (0,1), (2,-1). Centroids both (1,0); the best rotation is
  // -45 deg (atan2(cross -2, dot 2)); each end point is then off by sqrt(2) - 1.
  const std::vector<Pose2D> est = {{0, 0, 0}, {2, 0, 0}};
  const std::vector<Pose2D> ref = {{0, 1, 0}, {2, -1, 0}};
  const AteResult a = absoluteTrajectoryError(est, ref, true);
  EXPECT_NEAR(a.alignment.theta, -M_PI / 4, 1e-12);
  EXPECT_NEAR(a.rmse_m, std::sqrt(2.0) - 1.0, 1e-12);
  EXPECT_NEAR(a.max_m, std::sqrt(2.0) - 1.0, 1e-12);
  EXPECT_NEAR(a.heading_rmse_rad, M_PI / 4, 1e-12);
  const AteResult b = absoluteTrajectoryError(est, ref, false);
  EXPECT_NEAR(b.rmse_m, 1.0, 1e-12);
  EXPECT_NEAR(b.mean_m, 1.0, 1e-12);
  EXPECT_NEAR(b.median_m, 1.0, 1e-12);
}

TEST(EvalAte, EmptyAndDegenerateInput) {
  EXPECT_EQ(absoluteTrajectoryError({}, {}, true).samples, 0);
  // One pair: translation only.
  const AteResult one = absoluteTrajectoryError({{1, 1, 0}}, {{3, 4, 0}}, true);
  EXPECT_NEAR(one.rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(one.alignment.theta, 0.0, 1e-12);
}

TEST(EvalRelative, HandComputedConsecutivePairs) {
  const Trajectory ref = {{0.0, {0, 0, 0}}, {1.0, {1, 0, 0}}, {2.0, {2, 0, 0}}};
  const Trajectory est = {{0.0, {0, 0, 0}}, {1.0, {1.1, 0, 0}}, {2.0, {2.1, 0, 0.1}}};
  const std::vector<Relation> rel = consecutiveRelations(ref);
  ASSERT_EQ(rel.size(), 2u);
  EXPECT_NEAR(rel[1].delta.x, 1.0, 1e-12);
  const RelativeErrorResult r = relativePoseError(est, rel, 0.01);
  EXPECT_EQ(r.relations, 2);
  EXPECT_EQ(r.unmatched, 0);
  // first relation: 0.1 m too far, no rotation; second: right length, 0.1 rad rotation
  EXPECT_NEAR(r.trans_mean_m, 0.05, 1e-12);
  EXPECT_NEAR(r.trans_std_m, 0.05, 1e-12);
  EXPECT_NEAR(r.trans_max_m, 0.1, 1e-12);
  EXPECT_NEAR(r.rot_mean_rad, 0.05, 1e-12);
  EXPECT_NEAR(r.rot_max_rad, 0.1, 1e-12);
  EXPECT_NEAR(r.trans_sq_mean_m2, 0.005, 1e-12);
  EXPECT_NEAR(r.rot_sq_mean_rad2, 0.005, 1e-12);

  // Independent of the estimate's frame: no alignment needed.
  Trajectory moved = est;
  for (StampedPose& s : moved) s.pose = geometry::compose({5.0, -3.0, 2.0}, s.pose);
  const RelativeErrorResult m = relativePoseError(moved, rel, 0.01);
  EXPECT_NEAR(m.trans_mean_m, r.trans_mean_m, 1e-12);
  EXPECT_NEAR(m.rot_mean_rad, r.rot_mean_rad, 1e-12);
}

TEST(EvalRelative, RelationInTheFirstPosesFrame) {
  // The reference moves 1 m along +y while facing +y: in its own frame that is 1 m ahead.
  const Trajectory est = {{10.0, {0, 0, M_PI / 2}}, {11.0, {0, 1.2, M_PI / 2}}};
  const std::vector<Relation> rel = {{10.0, 11.0, {1.0, 0.0, 0.0}}};
  RelativeErrorResult r = relativePoseError(est, rel, 0.05);
  EXPECT_EQ(r.relations, 1);
  EXPECT_NEAR(r.trans_mean_m, 0.2, 1e-12);
  EXPECT_NEAR(r.rot_mean_rad, 0.0, 1e-12);
  // A relation time with no estimate pose within max_dt is counted, not scored.
  r = relativePoseError(est, {{10.0, 12.0, {1, 0, 0}}, {10.02, 11.0, {1, 0, 0}}}, 0.05);
  EXPECT_EQ(r.relations, 1);
  EXPECT_EQ(r.unmatched, 1);
}

TEST(EvalAssociate, NearestWithinToleranceOneToOne) {
  const Trajectory est = {{0.0, {}}, {1.0, {}}, {2.0, {}}, {2.004, {}}};
  const Trajectory ref = {{0.005, {}}, {1.5, {}}, {2.003, {}}};
  const std::vector<PosePair> p = associate(est, ref, 0.02);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].estimate, 0u);
  EXPECT_EQ(p[0].reference, 0u);
  EXPECT_EQ(p[1].estimate, 3u);  // 2.004 is nearer to 2.003 than 2.0 is
  EXPECT_EQ(p[1].reference, 2u);
  EXPECT_EQ(nearestSample(ref, 1.49, 0.02), 1);
  EXPECT_EQ(nearestSample(ref, 1.4, 0.02), -1);
  EXPECT_EQ(nearestSample({}, 1.0, 1.0), -1);
  // NaN poses are skipped
  const Trajectory bad = {{0.0, {NAN, 0, 0}}, {1.0, {}}};
  EXPECT_EQ(associate(bad, ref, 0.02).size(), 0u);
}

TEST(EvalIo, ReadsTumAndReportsTheLine) {
  std::istringstream in(
      "# comment\n1.0 2 3 0 0 0 0.7071067811865476 0.7071067811865476\n\n"
      "2.0 4 5 0 0 0 0 1\n");
  Trajectory t;
  std::string error;
  ASSERT_TRUE(readTum(in, "a.tum", &t, &error)) << error;
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t[0].pose.theta, M_PI / 2, 1e-9);
  EXPECT_NEAR(t[1].pose.x, 4.0, 1e-12);
  std::istringstream bad("1.0 2 3 0 0 0 0 1\n2.0 x 3 0 0 0 0 1\n");
  EXPECT_FALSE(readTum(bad, "b.tum", &t, &error));
  EXPECT_NE(error.find("b.tum:2:"), std::string::npos) << error;
  std::istringstream back("2.0 2 3 0 0 0 0 1\n1.0 2 3 0 0 0 0 1\n");
  EXPECT_FALSE(readTum(back, "c.tum", &t, &error));
  EXPECT_NE(error.find("c.tum:2:"), std::string::npos) << error;
}

TEST(EvalIo, ReadsRelationsWithAndWithoutTag) {
  std::istringstream in("FLASER 100.5 101.25 0.5 -0.1 0 0 0 0.25\n100.5 102 1 2 0 0 0 -0.5\n");
  std::vector<Relation> r;
  std::string error;
  ASSERT_TRUE(readRelations(in, "x.relations", &r, &error)) << error;
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].t1, 100.5);
  EXPECT_EQ(r[0].t2, 101.25);
  EXPECT_EQ(r[0].delta.x, 0.5);
  EXPECT_EQ(r[0].delta.y, -0.1);
  EXPECT_EQ(r[0].delta.theta, 0.25);
  EXPECT_EQ(r[1].delta.theta, -0.5);
  std::istringstream bad("FLASER 1 2 3\n");
  EXPECT_FALSE(readRelations(bad, "y.relations", &r, &error));
  EXPECT_NE(error.find("y.relations:1:"), std::string::npos) << error;
}

TEST(EvalIo, ReadsCarmenScansAndMatchesThemByRanges) {
  std::istringstream in(
      "# header\nODOM 0 0 0 0 0 0 1 h 1\n"
      "FLASER 3 1.00 81.91 2.50 1 2 0.5 1 2 0.5 1.13486e+09 host 1.13486e+09\n"
      "FLASER 3 1.00 81.91 2.50 1 2.1 0.5 1 2 0.5 1.13486e+09 host 1.13486e+09\n"
      "FLASER 3 1.01 3.00 2.50 1.5 2 0.5 1 2 0.5 1.13486e+09 host 1.13486e+09\n");
  std::vector<CarmenScan> s;
  std::string error;
  ASSERT_TRUE(readCarmenScans(in, "c.log", &s, &error)) << error;
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].line, 3);
  EXPECT_NEAR(s[1].pose.y, 2.1, 1e-12);
  EXPECT_NEAR(s[2].ranges[0], 1.01, 1e-6);

  const float inf = std::numeric_limits<float>::infinity();
  // The bag: a different scan first, then the log's two identical scans (a standing robot),
  // with the no-return written as +inf, then the third.
  const std::vector<std::vector<int32_t>> bag = {
      scanKey({5.f, 5.f, 5.f}, 50.0), scanKey({1.f, inf, 2.5f}, 50.0),
      scanKey({1.f, inf, 2.5f}, 50.0), scanKey({1.01f, 3.f, 2.5f}, 50.0)};
  std::vector<std::vector<int32_t>> log;
  for (const CarmenScan& c : s) log.push_back(scanKey(c.ranges, 50.0));
  const std::vector<long> m = matchScans(bag, log);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0], 1);
  EXPECT_EQ(m[1], 2);  // in sequence, not the first match again
  EXPECT_EQ(m[2], 3);
  // a scan not in the bag (or only before the previous match) is -1
  EXPECT_EQ(matchScans(bag, {scanKey({9.f, 9.f, 9.f}, 50.0), scanKey({5.f, 5.f, 5.f}, 50.0)}),
            (std::vector<long>{-1, 0}));
  EXPECT_EQ(matchScans(bag, {bag[3], bag[0]}), (std::vector<long>{3, -1}));

  std::istringstream bad("FLASER 3 1.0 2.0\n");
  EXPECT_FALSE(readCarmenScans(bad, "d.log", &s, &error));
  EXPECT_NE(error.find("d.log:1:"), std::string::npos) << error;
}

}  // namespace
}  // namespace mbot::eval
