#pragma once
// A triangle mesh or (without triangles) a point cloud, as written to PLY.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "knobfusion/core/image.hpp"

namespace kf {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  // empty or one per vertex
  std::vector<Rgb8> colors;              // empty or one per vertex
  // Vertex indices, counter-clockwise seen from outside (free space).
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

}  // namespace kf
