#include "mbot_core/slam/pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {
namespace {

using geometry::between;
using geometry::compose;
using geometry::Pose2D;

TEST(PoseGraphResidual, ZeroForAnExactMeasurementAndTranslationInTheFromFrame) {
  const Pose2D a{1.0, 2.0, M_PI / 2};
  const Pose2D b{1.0, 3.0, M_PI / 2};  // 1 m ahead of a (a looks along +y)
  EXPECT_NEAR(relativePoseError(a, b, {1.0, 0.0, 0.0}).norm(), 0.0, 1e-12);
  // Measured 0.9 m ahead: the error is +0.1 m along a's x axis, not along the world's.
  const Eigen::Vector3d e = relativePoseError(a, b, {0.9, 0.0, 0.0});
  EXPECT_NEAR(e(0), 0.1, 1e-12);
  EXPECT_NEAR(e(1), 0.0, 1e-12);
  EXPECT_NEAR(e(2), 0.0, 1e-12);
}

TEST(PoseGraphResidual, AngleErrorIsWrappedAcrossPi) {
  const Pose2D a{0.0, 0.0, 3.1};
  const Pose2D b{0.0, 0.0, -3.1};  // 2 pi - 6.2 = 0.0832 rad counter-clockwise of a
  const Eigen::Vector3d e = relativePoseError(a, b, {0.0, 0.0, 0.0});
  EXPECT_NEAR(e(2), 2 * M_PI - 6.2, 1e-9);
  // Measuring exactly that rotation (written the long way round) leaves no error.
  EXPECT_NEAR(relativePoseError(a, b, {0.0, 0.0, 2 * M_PI - 6.2 - 2 * M_PI})(2), 0.0, 1e-9);
}

TEST(PoseGraph, RejectsBadEdges) {
  PoseGraph g;
  g.addNode({});
  g.addNode({1, 0, 0});
  PoseGraphEdge e;
  e.from = 0;
  e.to = 2;
  EXPECT_FALSE(g.addEdge(e));  // unknown node
  e.to = 0;
  EXPECT_FALSE(g.addEdge(e));  // self edge
  e.to = 1;
  e.information(0, 0) = -1.0;
  EXPECT_FALSE(g.addEdge(e));  // not positive definite
  e.information = Eigen::Matrix3d::Identity();
  e.measurement.x = NAN;
  EXPECT_FALSE(g.addEdge(e));
  e.measurement.x = 1.0;
  EXPECT_TRUE(g.addEdge(e));
  EXPECT_EQ(g.edges().size(), 1u);
}

// A square loop of 4 x 10 steps of 0.5 m with a 90 deg turn after each side; the odometry
// has a heading bias, so the integrated poses drift. A loop closure from the last node to the
// first (the robot is back at the start) must bring every node back near the truth.
struct SquareLoop {
  std::vector<Pose2D> truth;
  std::vector<Pose2D> odom_steps;  // measured increments (drifting)
};

SquareLoop makeSquareLoop(double heading_bias_rad, uint64_t seed) {
  SquareLoop s;
  std::mt19937_64 rng(seed);
  Pose2D p;
  s.truth.push_back(p);
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < 10; ++k) {
      const bool turn = (k == 9);
      const Pose2D step{0.5, 0.0, turn ? M_PI / 2 : 0.0};
      p = compose(p, step);
      s.truth.push_back(p);
      s.odom_steps.push_back({step.x + 0.01 * common::gaussian(rng), 0.01 * common::gaussian(rng),
                              step.theta + heading_bias_rad + 0.002 * common::gaussian(rng)});
    }
  }
  return s;
}

double maxError(const PoseGraph& g, const std::vector<Pose2D>& truth) {
  double worst = 0.0;
  for (int i = 0; i < g.numNodes(); ++i) {
    worst = std::max(worst, std::hypot(g.pose(i).x - truth[i].x, g.pose(i).y - truth[i].y));
  }
  return worst;
}

PoseGraphEdge edge(int from, int to, const Pose2D& z, double sigma_xy, double sigma_theta,
                   bool robust) {
  PoseGraphEdge e;
  e.from = from;
  e.to = to;
  e.measurement = z;
  e.information = Eigen::Vector3d(1 / (sigma_xy * sigma_xy), 1 / (sigma_xy * sigma_xy),
                                  1 / (sigma_theta * sigma_theta))
                      .asDiagonal();
  e.robust = robust;
  return e;
}

PoseGraph buildOdometryGraph(const SquareLoop& s) {
  PoseGraph g;
  Pose2D p;
  g.addNode(p, true);
  for (size_t i = 0; i < s.odom_steps.size(); ++i) {
    p = compose(p, s.odom_steps[i]);
    g.addNode(p);
    EXPECT_TRUE(g.addEdge(
        edge(static_cast<int>(i), static_cast<int>(i) + 1, s.odom_steps[i], 0.02, 0.01, false)));
  }
  return g;
}

TEST(PoseGraph, LoopClosureCorrectsDrift) {
  const SquareLoop s = makeSquareLoop(0.01, 1);
  PoseGraph g = buildOdometryGraph(s);
  const double drift = maxError(g, s.truth);
  ASSERT_GT(drift, 0.5) << "the odometry should drift";
  const int last = g.numNodes() - 1;
  // The closure: the last pose seen from the first, as a scan matcher would measure it.
  ASSERT_TRUE(g.addEdge(edge(0, last, between(s.truth[0], s.truth[last]), 0.02, 0.01, true)));
  const PoseGraphSummary summary = g.optimize({});
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_LT(maxError(g, s.truth), 0.15) << "drift before: " << drift;
  EXPECT_EQ(g.pose(0).x, 0.0);  // the fixed node did not move
  EXPECT_EQ(g.pose(0).y, 0.0);
  // The closure is satisfied to well under its 2 sigma.
  EXPECT_LT(g.edgeError(static_cast<int>(g.edges().size()) - 1), 2.0);
}

TEST(PoseGraph, OneFalseClosureDoesNotFoldTheMap) {
  const SquareLoop s = makeSquareLoop(0.01, 2);
  PoseGraph g = buildOdometryGraph(s);
  const int last = g.numNodes() - 1;
  // Two true closures (end -> start, and after 3/4 of the loop to the first corner's
  // neighbourhood), and one false one claiming node 20 (the far corner) sits on node 5.
  ASSERT_TRUE(g.addEdge(edge(0, last, between(s.truth[0], s.truth[last]), 0.02, 0.01, true)));
  ASSERT_TRUE(
      g.addEdge(edge(1, last - 1, between(s.truth[1], s.truth[last - 1]), 0.02, 0.01, true)));
  ASSERT_TRUE(g.addEdge(edge(5, 20, {0.3, 0.1, 0.2}, 0.02, 0.01, true)));
  const int false_edge = static_cast<int>(g.edges().size()) - 1;
  const PoseGraphSummary summary = g.optimize({});
  ASSERT_TRUE(summary.converged) << summary.message;
  EXPECT_LT(maxError(g, s.truth), 0.25);
  // The false closure stays violated (by metres), which is how the back end finds it.
  EXPECT_GT(g.edgeError(false_edge), 50.0);

  // Without the robust loss the same false closure drags node 20 by metres.
  PoseGraph plain = buildOdometryGraph(s);
  plain.addEdge(edge(0, last, between(s.truth[0], s.truth[last]), 0.02, 0.01, true));
  plain.addEdge(edge(1, last - 1, between(s.truth[1], s.truth[last - 1]), 0.02, 0.01, true));
  plain.addEdge(edge(5, 20, {0.3, 0.1, 0.2}, 0.02, 0.01, true));
  PoseGraphOptimizerOptions no_loss;
  no_loss.loss = RobustLoss::kNone;
  ASSERT_TRUE(plain.optimize(no_loss).converged);
  EXPECT_GT(maxError(plain, s.truth), 1.0);
}

TEST(PoseGraph, InvalidOptionsAreReported) {
  PoseGraph g;
  g.addNode({});
  g.addNode({1, 0, 0});
  g.addEdge(edge(0, 1, {1, 0, 0}, 0.1, 0.1, false));
  PoseGraphOptimizerOptions o;
  o.loss_scale = 0.0;
  const PoseGraphSummary s = g.optimize(o);
  EXPECT_FALSE(s.converged);
  EXPECT_NE(s.message.find("loss_scale"), std::string::npos);
}

}  // namespace
}  // namespace mbot::slam
