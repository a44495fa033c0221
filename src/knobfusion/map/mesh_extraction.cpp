#include "knobfusion/map/mesh_extraction.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <array>
#include <unordered_map>

#include "knobfusion/map/marching_cubes_table.hpp"
#include "knobfusion/shared/tsdf_update.h"

namespace kf {

namespace {

constexpr int kN = KF_BLOCK_SIZE + 1;  // a block's cells need one more voxel along each axis

struct Sample {
  float sdf = 1.f;
  int w = 0;
  Rgb8 color;
};

// A vertex on the global voxel edge from voxel v along `axis`, identified by that edge.
struct EdgeVertex {
  std::uint64_t key;
  Eigen::Vector3f p_W;
  Rgb8 color;
};

// 20 bits per voxel coordinate: block coordinates are shorts, so |voxel| < 2^18 < 2^19.
std::uint64_t edge_key(int vx, int vy, int vz, int axis) {
  auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 19)) & 0xfffff; };
  return u(vx) | (u(vy) << 20) | (u(vz) << 40) | (static_cast<std::uint64_t>(axis) << 60);
}

// The (kN)^3 samples a block's cells read: its own voxels and the first layer of its +x, +y,
// +z neighbours (missing neighbours read as unobserved).
void gather(const TsdfMap& map, const kf_hash_entry& e, std::array<Sample, kN * kN * kN>& s) {
  const bool color = map.colors() != nullptr;
  std::array<int, 8> ptrs;
  for (int n = 0; n < 8; ++n)
    ptrs[n] = n == 0 ? e.ptr
                     : map.find_block({e.x + (n & 1), e.y + ((n >> 1) & 1), e.z + ((n >> 2) & 1)});
  for (int z = 0; z < kN; ++z)
    for (int y = 0; y < kN; ++y)
      for (int x = 0; x < kN; ++x) {
        const int n = (x == KF_BLOCK_SIZE ? 1 : 0) | (y == KF_BLOCK_SIZE ? 2 : 0) |
                      (z == KF_BLOCK_SIZE ? 4 : 0);
        Sample& out = s[(z * kN + y) * kN + x];
        out = Sample{};
        if (ptrs[n] < 0) continue;
        const int local = kf_voxel_linear(x % KF_BLOCK_SIZE, y % KF_BLOCK_SIZE, z % KF_BLOCK_SIZE);
        const kf_voxel v = map.block(ptrs[n])[local];
        out.sdf = kf_sdf_to_float(v.sdf);
        out.w = v.w;
        if (color) {
          const kf_voxel_rgb c =
              map.colors()[static_cast<std::size_t>(ptrs[n]) * KF_BLOCK_VOXELS + local];
          out.color = Rgb8{c.r, c.g, c.b};
        }
      }
}

struct LocalMesh {
  std::vector<EdgeVertex> corners;  // three per triangle
};

void march_block(const TsdfMap& map, const kf_hash_entry& e, const MeshOptions& options,
                 LocalMesh& out) {
  const MarchingCubesTable& table = marching_cubes_table();
  std::array<Sample, kN * kN * kN> s;
  gather(map, e, s);
  const float voxel = map.config().voxel_size_m;
  const int vx0 = e.x * KF_BLOCK_SIZE, vy0 = e.y * KF_BLOCK_SIZE, vz0 = e.z * KF_BLOCK_SIZE;
  for (int z = 0; z < KF_BLOCK_SIZE; ++z)
    for (int y = 0; y < KF_BLOCK_SIZE; ++y)
      for (int x = 0; x < KF_BLOCK_SIZE; ++x) {
        std::array<const Sample*, 8> c;
        int pattern = 0;
        bool skip = false;
        for (int k = 0; k < 8 && !skip; ++k) {
          c[k] = &s[((z + ((k >> 2) & 1)) * kN + y + ((k >> 1) & 1)) * kN + x + (k & 1)];
          skip = c[k]->w < options.min_weight;
          if (c[k]->sdf < 0) pattern |= 1 << k;
        }
        if (skip || pattern == 0 || pattern == 255) continue;
        for (const auto& tri : table.triangles[pattern]) {
          for (int edge : tri) {
            const CubeEdge& ce = table.edges[edge];
            const Sample &a = *c[ce.a], &b = *c[ce.b];
            const float t = a.sdf / (a.sdf - b.sdf);  // the zero crossing on the edge
            const Eigen::Vector3f pa(x + (ce.a & 1), y + ((ce.a >> 1) & 1), z + ((ce.a >> 2) & 1));
            Eigen::Vector3f p = pa;
            p[ce.axis] += t;
            EdgeVertex v;
            v.key = edge_key(vx0 + static_cast<int>(pa.x()), vy0 + static_cast<int>(pa.y()),
                             vz0 + static_cast<int>(pa.z()), ce.axis);
            v.p_W = (p + Eigen::Vector3f(vx0, vy0, vz0)) * voxel;
            const Rgb8& near = t < 0.5f ? a.color : b.color;
            v.color = near;
            out.corners.push_back(v);
          }
        }
      }
}

}  // namespace

Mesh extract_mesh(const TsdfMap& map, const MeshOptions& options) {
  const std::vector<int> slots = map.allocated_slots();
  tbb::enumerable_thread_specific<LocalMesh> locals;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, slots.size(), 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      LocalMesh& local = locals.local();
                      for (std::size_t i = r.begin(); i < r.end(); ++i)
                        march_block(map, map.entries()[slots[i]], options, local);
                    });
  // Weld: one vertex per global edge.
  Mesh mesh;
  std::unordered_map<std::uint64_t, std::uint32_t> index_of;
  const bool color = map.colors() != nullptr;
  for (const LocalMesh& local : locals) {
    for (std::size_t i = 0; i + 2 < local.corners.size(); i += 3) {
      std::array<std::uint32_t, 3> tri;
      for (int k = 0; k < 3; ++k) {
        const EdgeVertex& v = local.corners[i + k];
        auto [it, inserted] =
            index_of.try_emplace(v.key, static_cast<std::uint32_t>(mesh.vertices.size()));
        if (inserted) {
          mesh.vertices.push_back(v.p_W);
          if (color) mesh.colors.push_back(v.color);
        }
        tri[k] = it->second;
      }
      // Cells whose crossing sits exactly on a corner give degenerate triangles: drop them.
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
      mesh.triangles.push_back(tri);
    }
  }
  mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                                  .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    for (int k = 0; k < 3; ++k) mesh.normals[t[k]] += n;  // area-weighted
  }
  for (Eigen::Vector3f& n : mesh.normals)
    if (n.squaredNorm() > 0) n.normalize();
  return mesh;
}

}  // namespace kf
