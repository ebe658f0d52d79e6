// The incremental likelihood field (updateMap over the changed cells) equals a full rebuild.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/slam/sensor_model.h"

namespace mbot::slam {
namespace {

common::LogOddsGridOptions gridOptions() {
  common::LogOddsGridOptions o;
  o.width_cells = 90;
  o.height_cells = 70;
  o.resolution_m = 0.05;
  o.origin_x_m = -2.0;
  o.origin_y_m = -1.5;
  return o;
}

// A burst of updates like one scan's: a few short walls (l_occ) and free cells (l_free) in a
// random box of at most 25 x 25 cells, sometimes erasing a wall.
void randomScan(std::mt19937_64* rng, common::LogOddsGrid* grid) {
  std::uniform_int_distribution<int> cx(0, grid->width() - 1), cy(0, grid->height() - 1);
  std::uniform_int_distribution<int> d(-12, 12);
  const int x0 = cx(*rng), y0 = cy(*rng);
  for (int k = 0; k < 40; ++k) {
    const int x = x0 + d(*rng), y = y0 + d(*rng);
    const float delta = ((*rng)() % 3 == 0) ? 3.5f : -1.0f;
    grid->update(x, y, delta);  // off-grid ones are ignored
  }
}

template <typename Field>
void expectSameTable(const Field& incremental, const Field& full, int step) {
  ASSERT_EQ(incremental.width(), full.width());
  ASSERT_EQ(incremental.height(), full.height());
  for (int row = -1; row <= full.height(); ++row) {
    for (int col = -1; col <= full.width(); ++col) {
      ASSERT_EQ(incremental.cellLogLikelihood(col, row), full.cellLogLikelihood(col, row))
          << "step " << step << " cell " << col << ", " << row;
    }
  }
}

TEST(LikelihoodIncremental, SimplifiedEqualsAFullRebuildOnRandomUpdates) {
  std::mt19937_64 rng(11);
  common::LogOddsGrid grid(gridOptions());
  SimplifiedLikelihoodFieldOptions o;
  SimplifiedLikelihoodField incremental(o);
  for (int step = 0; step < 60; ++step) {
    randomScan(&rng, &grid);
    incremental.updateMap(grid, grid.changedCells());
    grid.clearChangedCells();
    SimplifiedLikelihoodField full(o);
    full.setMap(grid);
    expectSameTable(incremental, full, step);
  }
}

void gaussianCase(bool to_edge, double max_dist_m, uint64_t seed) {
  std::mt19937_64 rng(seed);
  common::LogOddsGrid grid(gridOptions());
  GaussianLikelihoodFieldOptions o;
  o.max_dist_m = max_dist_m;
  o.distance_to_cell_edge = to_edge;
  GaussianLikelihoodField incremental(o);
  for (int step = 0; step < 60; ++step) {
    randomScan(&rng, &grid);
    incremental.updateMap(grid, grid.changedCells());
    grid.clearChangedCells();
    GaussianLikelihoodField full(o);
    full.setMap(grid);
    expectSameTable(incremental, full, step);
    for (int row = 0; row < grid.height(); row += 3) {
      for (int col = 0; col < grid.width(); col += 3) {
        ASSERT_EQ(incremental.distanceM(col, row), full.distanceM(col, row));
      }
    }
  }
}

TEST(LikelihoodIncremental, GaussianEqualsAFullRebuildOnRandomUpdates) {
  gaussianCase(false, 1.0, 3);
}
TEST(LikelihoodIncremental, GaussianToCellEdgeWithAShortCapEqualsAFullRebuild) {
  gaussianCase(true, 0.3, 4);
}

TEST(LikelihoodIncremental, AGrownGridOrAKnownMapIsRebuiltWhole) {
  common::LogOddsGrid grid(gridOptions());
  grid.update(10, 10, 3.5f);
  GaussianLikelihoodField field{GaussianLikelihoodFieldOptions{}};
  field.updateMap(grid, grid.changedCells());  // first map: whole
  grid.clearChangedCells();
  common::GridGrowthOptions growth;
  growth.max_width_cells = 200;
  growth.max_height_cells = 200;
  ASSERT_TRUE(grid.growToInclude(common::CellBox{-5, -5, 0, 0}, growth).grew);
  grid.update(0, 0, 3.5f);
  field.updateMap(grid, grid.changedCells());
  GaussianLikelihoodField full{GaussianLikelihoodFieldOptions{}};
  full.setMap(grid);
  EXPECT_EQ(field.width(), grid.width());
  EXPECT_EQ(field.origin().x, grid.originXM());
  expectSameTable(field, full, 0);
  // An empty change leaves the table as it is.
  field.updateMap(grid, common::CellBox{});
  expectSameTable(field, full, 1);
}

}  // namespace
}  // namespace mbot::slam
