#include "tests/planner/helpers/test_meshes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace flexcast::testing {

IndexedMesh make_cube(double size, Eigen::Vector3d origin) {
  IndexedMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back(origin + size * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  // Outward counter-clockwise faces: -z, +z, -y, +y, -x, +x.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

IndexedMesh make_torus(double major, double minor, int ring, int tube) {
  IndexedMesh m;
  for (int i = 0; i < ring; ++i) {
    const double u = 2 * std::numbers::pi * i / ring;
    for (int j = 0; j < tube; ++j) {
      const double v = 2 * std::numbers::pi * j / tube;
      m.positions.emplace_back((major + minor * std::cos(v)) * std::cos(u),
                               (major + minor * std::cos(v)) * std::sin(u), minor * std::sin(v));
    }
  }
  auto at = [&](int i, int j) {
    return static_cast<std::uint32_t>((i % ring) * tube + (j % tube));
  };
  for (int i = 0; i < ring; ++i)
    for (int j = 0; j < tube; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

IndexedMesh make_icosphere(double radius, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  IndexedMesh m;
  m.positions = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      const auto index = static_cast<std::uint32_t>(m.positions.size() - 1);
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Triangle> next;
    for (const Triangle& f : m.triangles) {
      const std::uint32_t ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  for (Eigen::Vector3d& p : m.positions) p = radius * p.normalized();
  return m;
}

IndexedMesh make_open_box() {
  IndexedMesh m = make_cube();
  m.triangles.erase(m.triangles.begin() + 2, m.triangles.begin() + 4);  // drop +z
  return m;
}

IndexedMesh make_hemisphere(double radius, int levels) {
  const IndexedMesh sphere = make_icosphere(radius, levels);
  IndexedMesh cap;
  std::vector<std::int64_t> remap(sphere.positions.size(), -1);
  for (const Triangle& t : sphere.triangles) {
    const double zmin = std::min(
        {sphere.positions[t[0]].z(), sphere.positions[t[1]].z(), sphere.positions[t[2]].z()});
    if (zmin < -1e-9 * radius) continue;
    Triangle n;
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] < 0) {
        remap[t[k]] = static_cast<std::int64_t>(cap.positions.size());
        cap.positions.push_back(sphere.positions[t[k]]);
      }
      n[k] = static_cast<std::uint32_t>(remap[t[k]]);
    }
    cap.triangles.push_back(n);
  }
  return cap;
}

IndexedMesh make_non_manifold_edge() {
  IndexedMesh m = make_cube();
  m.positions.emplace_back(0.5, -1.0, -1.0);
  m.triangles.push_back({0, 1, 8});  // a fin on edge (0, 1)
  return m;
}

IndexedMesh make_cubes_sharing_vertex() {
  IndexedMesh a = make_cube();
  IndexedMesh b = make_cube(1.0, Eigen::Vector3d(1, 1, 1));
  IndexedMesh m = concatenate({a, b});
  // Vertex 7 of a is (1,1,1), vertex 0 of b (index 8) is too: merge them.
  for (Triangle& t : m.triangles)
    for (std::uint32_t& v : t)
      if (v == 8) v = 7;
  return m;
}

IndexedMesh make_flipped_face() {
  IndexedMesh m = make_cube();
  std::swap(m.triangles[0][1], m.triangles[0][2]);
  return m;
}

IndexedMesh make_overlapping_cubes() {
  return concatenate({make_cube(), make_cube(1.0, Eigen::Vector3d(0.5, 0.25, 0.25))});
}

IndexedMesh make_two_components() {
  return concatenate({make_cube(), make_cube(1.0, Eigen::Vector3d(3, 0, 0))});
}

IndexedMesh concatenate(const std::vector<IndexedMesh>& parts) {
  IndexedMesh m;
  for (const IndexedMesh& p : parts) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), p.positions.begin(), p.positions.end());
    for (Triangle t : p.triangles) {
      for (std::uint32_t& v : t) v += base;
      m.triangles.push_back(t);
    }
  }
  return m;
}

std::filesystem::path sample_path(const std::string& name) {
  return std::filesystem::path(FLEXCAST_SOURCE_DIR) / "data" / "samples" / name;
}

std::optional<std::filesystem::path> shared_meshes_dir() {
  const std::filesystem::path dir =
      std::filesystem::path(FLEXCAST_SOURCE_DIR) / ".." / "shared" / "meshes";
  if (std::filesystem::is_directory(dir)) return std::filesystem::canonical(dir);
  return std::nullopt;
}

std::vector<std::filesystem::path> shared_meshes() {
  std::vector<std::filesystem::path> files;
  if (auto dir = shared_meshes_dir())
    for (const auto& entry : std::filesystem::directory_iterator(*dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext == ".obj" || ext == ".off" || ext == ".stl" || ext == ".ply")
        files.push_back(entry.path());
    }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace flexcast::testing
