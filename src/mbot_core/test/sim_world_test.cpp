#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mbot_core/sim/world.h"

namespace mbot::sim {
namespace {

using common::OccupancyMap;

// A map drawn as text, TOP row first like an image: '#' occupied, '.' free, '?' unknown.
OccupancyMap drawMap(const std::vector<std::string>& rows, double resolution, double origin_x = 0.0,
                     double origin_y = 0.0, double yaw = 0.0) {
  OccupancyMap m;
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows[0].size());
  m.resolution_m = resolution;
  m.origin_x_m = origin_x;
  m.origin_y_m = origin_y;
  m.origin_yaw_rad = yaw;
  m.cells.resize(static_cast<size_t>(m.width) * m.height);
  for (int r = 0; r < m.height; ++r) {
    for (int c = 0; c < m.width; ++c) {
      const char ch = rows[m.height - 1 - r][c];
      m.cells[static_cast<size_t>(r) * m.width + c] =
          ch == '#' ? common::kOccupiedCell
                    : (ch == '?' ? common::kUnknownCell : common::kFreeCell);
    }
  }
  return m;
}

// 10 x 10 cells of 0.1 m; a wall in column 7 (x in [0.7, 0.8)); no walls elsewhere.
World wallWorld() {
  std::vector<std::string> rows(10, ".......#..");
  return World(drawMap(rows, 0.1));
}

TEST(SimWorld, CellConversions) {
  const World w(drawMap({"....", "...."}, 0.5, -1.0, -2.0));
  int col = 0;
  int row = 0;
  EXPECT_TRUE(w.worldToCell(-0.9, -1.4, &col, &row));
  EXPECT_EQ(col, 0);
  EXPECT_EQ(row, 1);
  EXPECT_TRUE(w.worldToCell(0.99, -2.0, &col, &row));  // lower edge belongs to the cell
  EXPECT_EQ(col, 3);
  EXPECT_EQ(row, 0);
  EXPECT_FALSE(w.worldToCell(1.0, -2.0, &col, &row));  // right edge of the map: outside
  EXPECT_FALSE(w.worldToCell(-1.01, -1.5, &col, &row));
  double x = 0.0;
  double y = 0.0;
  w.cellToWorld(0, 1, &x, &y);
  EXPECT_DOUBLE_EQ(x, -0.75);
  EXPECT_DOUBLE_EQ(y, -1.25);
}

TEST(SimWorld, RotatedOrigin) {
  // Grid rotated +90 deg about its origin (1, 0): grid x runs along world +y.
  const World w(drawMap({"#.", ".."}, 1.0, 1.0, 0.0, M_PI / 2.0));
  int col = 0;
  int row = 0;
  EXPECT_TRUE(w.worldToCell(0.5, 0.5, &col, &row));  // grid (0.5, 0.5)
  EXPECT_EQ(col, 0);
  EXPECT_EQ(row, 0);
  double x = 0.0;
  double y = 0.0;
  w.cellToWorld(0, 1, &x, &y);  // the '#' cell, grid centre (0.5, 1.5)
  EXPECT_NEAR(x, -0.5, 1e-12);
  EXPECT_NEAR(y, 0.5, 1e-12);
  EXPECT_TRUE(w.occupied(-0.5, 0.5));
  // A ray from grid (0.5, 0.5) along grid +y (world angle pi) meets the '#' cell at 0.5 m.
  EXPECT_NEAR(w.castRay(0.5, 0.5, M_PI, 10.0), 0.5, 1e-12);
}

TEST(SimWorld, UnknownAndOutsideAreSolid) {
  const World w(drawMap({".?#", "..."}, 1.0));
  EXPECT_FALSE(w.occupied(0.5, 0.5));
  EXPECT_TRUE(w.occupied(1.5, 1.5));  // unknown
  EXPECT_TRUE(w.occupied(2.5, 1.5));  // occupied
  EXPECT_TRUE(w.occupied(-0.1, 0.5));
  EXPECT_TRUE(w.occupied(0.5, 2.0));
  EXPECT_TRUE(w.occupied(NAN, 0.5));
}

TEST(SimWorld, InvalidMapIsRejected) {
  OccupancyMap m = drawMap({".."}, 1.0);
  m.cells.pop_back();
  EXPECT_NE(World::validateMap(m).find("does not match"), std::string::npos);
  EXPECT_THROW(World{m}, std::invalid_argument);
  m = drawMap({".."}, 0.0);
  EXPECT_NE(World::validateMap(m).find("resolution"), std::string::npos);
}

TEST(SimWorld, CastRayAxisAligned) {
  const World w = wallWorld();
  EXPECT_NEAR(w.castRay(0.25, 0.55, 0.0, 5.0), 0.45, 1e-12);          // to the wall at x = 0.7
  EXPECT_NEAR(w.castRay(0.25, 0.55, M_PI, 5.0), 0.25, 1e-12);         // to the map's left edge
  EXPECT_NEAR(w.castRay(0.25, 0.55, M_PI / 2.0, 5.0), 0.45, 1e-12);   // top edge at y = 1.0
  EXPECT_NEAR(w.castRay(0.25, 0.55, -M_PI / 2.0, 5.0), 0.55, 1e-12);  // bottom edge
  EXPECT_NEAR(w.castRay(0.9, 0.55, M_PI, 5.0), 0.1, 1e-12);           // right of the wall
}

TEST(SimWorld, CastRayDiagonalAndOblique) {
  const World w = wallWorld();
  // 45 deg from (0.25, 0.25): meets x = 0.7 at y = 0.7, after 0.45 * sqrt(2).
  EXPECT_NEAR(w.castRay(0.25, 0.25, M_PI / 4.0, 5.0), 0.45 * std::sqrt(2.0), 1e-12);
  // Direction (2, 1): meets x = 0.7 at y = 0.475, after 0.45 * sqrt(5) / 2.
  EXPECT_NEAR(w.castRay(0.25, 0.25, std::atan2(1.0, 2.0), 5.0), 0.45 * std::sqrt(5.0) / 2.0, 1e-12);
  // Steeply up: (0.25, 0.25) towards the top edge y = 1 before reaching the wall.
  const double a = std::atan2(3.0, 1.0);
  EXPECT_NEAR(w.castRay(0.25, 0.25, a, 5.0), 0.75 / std::sin(a), 1e-12);
}

TEST(SimWorld, CastRayFromCellEdges) {
  // Resolution 0.5 so the edges are exact in binary. Wall in column 2: x in [1.0, 1.5).
  const World w(drawMap({"..#.", "..#."}, 0.5));
  EXPECT_EQ(w.castRay(1.0, 0.25, 0.0, 5.0), 0.0);                  // on the wall's face, into it
  EXPECT_NEAR(w.castRay(1.0, 0.25, M_PI, 5.0), 1.0, 1e-12);        // same point, away from it
  EXPECT_NEAR(w.castRay(0.5, 0.25, 0.0, 5.0), 0.5, 1e-12);         // on an inner edge
  EXPECT_NEAR(w.castRay(1.5, 0.25, 0.0, 5.0), 0.5, 1e-12);         // on the wall's far face
  EXPECT_EQ(w.castRay(1.49, 0.25, 0.0, 5.0), 0.0);                 // inside the wall
  EXPECT_NEAR(w.castRay(0.25, 0.5, M_PI / 2.0, 5.0), 0.5, 1e-12);  // along x = 0.25, from y edge
}

TEST(SimWorld, CastRayThroughCorners) {
  // From the centre of cell (0, 0) at 45 deg the ray passes the corner (1, 1) (cos and sin of
  // pi/4 differ by an ulp: a ray that close to a corner counts as through it).
  auto cast = [](const std::vector<std::string>& rows) {
    return World(drawMap(rows, 1.0)).castRay(0.5, 0.5, M_PI / 4.0, 10.0);
  };
  // Only the diagonal cell solid: the ray reaches it at the corner.
  EXPECT_NEAR(cast({"...", ".#.", "..."}), std::sqrt(0.5), 1e-12);
  // A diagonal wall of cells touching at the corner: the ray cannot slip between them.
  EXPECT_NEAR(cast({"...", "#..", ".#."}), std::sqrt(0.5), 1e-12);
  // One side cell solid, on either side: the ray grazes its corner and stops there.
  EXPECT_NEAR(cast({"...", "...", ".#."}), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(cast({"...", "#..", "..."}), std::sqrt(0.5), 1e-12);
  // All free: it runs to the map's corner (3, 3).
  EXPECT_NEAR(cast({"...", "...", "..."}), 2.5 * std::sqrt(2.0), 1e-12);
}

TEST(SimWorld, CastRayMaxRangeAndDegenerateInput) {
  const World w = wallWorld();
  EXPECT_EQ(w.castRay(0.25, 0.55, 0.0, 0.3), 0.3);
  EXPECT_EQ(w.castRay(0.25, 0.55, 0.0, 0.45), 0.45);  // the wall exactly at max range
  EXPECT_EQ(w.castRay(0.75, 0.55, 0.0, 5.0), 0.0);    // starts in the wall
  EXPECT_EQ(w.castRay(-1.0, 0.55, 0.0, 5.0), 0.0);    // starts outside the map
  EXPECT_EQ(w.castRay(0.25, 0.55, 0.0, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(w.castRay(NAN, 0.55, 0.0, 5.0)));
  EXPECT_TRUE(std::isnan(w.castRay(0.25, 0.55, INFINITY, 5.0)));
}

// The exact traversal agrees with brute-force sampling along random rays in a random map.
TEST(SimWorld, CastRayMatchesBruteForce) {
  std::mt19937_64 rng(3);
  std::vector<std::string> rows(20, std::string(20, '.'));
  for (auto& r : rows) {
    for (char& c : r) c = (rng() % 100 < 15) ? '#' : '.';
  }
  const World w(drawMap(rows, 1.0, -3.0, 2.0));
  int checked = 0;
  int close = 0;
  for (int i = 0; i < 300; ++i) {
    const double x = -3.0 + 20.0 * (rng() % 10000) / 10000.0;
    const double y = 2.0 + 20.0 * (rng() % 10000) / 10000.0;
    const double a = 2.0 * M_PI * (rng() % 10000) / 10000.0;
    if (w.occupied(x, y)) continue;
    const double r = w.castRay(x, y, a, 8.0);
    const double step = 1e-3;
    double brute = 8.0;
    for (double t = 0.0; t < 8.0; t += step) {
      if (w.occupied(x + t * std::cos(a), y + t * std::sin(a))) {
        brute = t;
        break;
      }
    }
    // Never beyond a hit the sampling found; just past r lies a solid cell (or the map's
    // outside); and, but for corners clipped by less than a sampling step, r is within a step.
    EXPECT_LE(r, brute + 1e-9) << "ray " << i << " from (" << x << ", " << y << ") at " << a;
    if (r < 8.0) {
      EXPECT_TRUE(w.occupied(x + (r + 1e-7) * std::cos(a), y + (r + 1e-7) * std::sin(a)))
          << "ray " << i;
    }
    close += std::fabs(r - brute) <= step + 1e-9;
    ++checked;
  }
  EXPECT_GE(close, checked - 3);
  EXPECT_GT(checked, 200);
}

TEST(SimWorld, DiscCollision) {
  const World w = wallWorld();                   // wall face at x = 0.7, map edges at 0 and 1
  EXPECT_FALSE(w.discCollides(0.59, 0.5, 0.1));  // 0.11 from the wall
  EXPECT_TRUE(w.discCollides(0.61, 0.5, 0.1));   // 0.09 from the wall
  EXPECT_TRUE(w.discCollides(0.05, 0.5, 0.1));   // overlaps the map's left edge
  EXPECT_FALSE(w.discCollides(0.5, 0.5, 0.0));
  EXPECT_TRUE(w.discCollides(0.75, 0.5, 0.0));  // a point inside the wall
  // A lone solid cell [0.5, 0.6)^2: near its corner the distance is Euclidean.
  std::vector<std::string> rows(10, "..........");
  rows[10 - 1 - 5][5] = '#';
  const World c(drawMap(rows, 0.1));
  EXPECT_TRUE(c.discCollides(0.43, 0.43, 0.1));   // 0.099 from corner (0.5, 0.5)
  EXPECT_FALSE(c.discCollides(0.42, 0.42, 0.1));  // 0.113 from it
  EXPECT_TRUE(c.discCollides(geometry::Pose2D{0.55, 0.45, 1.0}, 0.1));  // 0.05 below the cell
}

}  // namespace
}  // namespace mbot::sim
