#pragma once
// Every block a line segment passes through, by the grid traversal of Amanatides & Woo (1987),
// so that no block a segment clips is missed (stepping in half-blocks, as InfiniTAM does, can
// skip a corner).
#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace kf {

// Calls visit(Eigen::Vector3i block) for each block (unit cells of the block grid) that the
// segment a -> b (in block units) passes through, in order.
template <class Visit>
void for_each_block_on_segment(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  Eigen::Vector3i cell(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y())),
                       static_cast<int>(std::floor(a.z())));
  const Eigen::Vector3i last(static_cast<int>(std::floor(b.x())),
                             static_cast<int>(std::floor(b.y())),
                             static_cast<int>(std::floor(b.z())));
  if (cell == last) {  // the common case in allocation (a 2 mu band in 8 cm blocks): no setup
    visit(cell);
    return;
  }
  const Eigen::Vector3f d = b - a;
  Eigen::Vector3i step;
  Eigen::Vector3f t_max, t_delta;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0) {
      step[i] = 1;
      t_max[i] = (static_cast<float>(cell[i] + 1) - a[i]) / d[i];
      t_delta[i] = 1.0f / d[i];
    } else if (d[i] < 0) {
      step[i] = -1;
      t_max[i] = (static_cast<float>(cell[i]) - a[i]) / d[i];
      t_delta[i] = -1.0f / d[i];
    } else {
      step[i] = 0;
      t_max[i] = kInf;
      t_delta[i] = kInf;
    }
  }
  visit(cell);
  // The cell count is bounded by the Manhattan distance between the end cells.
  const int max_cells = (last - cell).cwiseAbs().sum();
  for (int n = 0; n < max_cells; ++n) {
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (t_max[axis] > 1.0f) break;
    cell[axis] += step[axis];
    t_max[axis] += t_delta[axis];
    visit(cell);
  }
}

}  // namespace kf
