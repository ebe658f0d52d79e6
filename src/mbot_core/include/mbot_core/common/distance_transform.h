// Distance transforms of grids, shared by the likelihood fields of the SLAM and the scan
// matcher (slam/) and the planner's obstacle distance grid (planning/).
#pragma once

#include <vector>

namespace mbot::common {

// Exact squared Euclidean distance transform (Felzenszwalb-Huttenlocher, separable, O(cells)):
// for every cell of a width x height row-major grid, the squared distance in cells between its
// centre and the nearest cell with occupied[i] != 0, capped at cap_cells^2 (also when the grid
// has no occupied cell). Results are exact integers stored as float.
std::vector<float> squaredDistanceTransform(const std::vector<unsigned char>& occupied, int width,
                                            int height, int cap_cells);

}  // namespace mbot::common
