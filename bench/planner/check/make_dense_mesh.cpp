// Makes a large closed mesh for the check benchmark: Loop-subdivides an input mesh (OpenMesh's
// subdivider) until it has at least the requested number of faces, and writes it. With
// FLAT_SPLITS > 0, the last FLAT_SPLITS rounds split every triangle into four at its edge
// midpoints without moving anything (a "flat" mesh: every face has coplanar neighbours, as in a
// scan cut flat at its base or a CAD export).
// With IN = "box", it makes instead a 100 mm cube whose sides are fine grids of triangles (exactly
// coplanar and axis-aligned, like a CAD export or a support's base).
//   make_dense_mesh IN OUT MIN_FACES [FLAT_SPLITS]
//   make_dense_mesh box OUT MIN_FACES

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"

using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;

namespace {

/// Splits every triangle into four at its edge midpoints; the midpoint of each edge is made once.
flexcast::IndexedMesh split_flat(const flexcast::IndexedMesh& in) {
  flexcast::IndexedMesh out;
  out.positions = in.positions;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
  auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto [it, inserted] = midpoint.emplace(key, static_cast<std::uint32_t>(out.positions.size()));
    if (inserted) out.positions.push_back(0.5 * (in.positions[a] + in.positions[b]));
    return it->second;
  };
  for (const flexcast::Triangle& t : in.triangles) {
    const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

/// A 100 mm cube, each side an n x n grid of squares split into two triangles, outward.
flexcast::IndexedMesh grid_box(std::size_t min_faces) {
  std::uint32_t n = 1;
  while (12ull * n * n < min_faces) ++n;
  flexcast::IndexedMesh out;
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> index;  // grid point -> vertex
  auto vertex = [&](std::array<std::uint32_t, 3> g) {
    auto [it, inserted] = index.emplace(g, static_cast<std::uint32_t>(out.positions.size()));
    if (inserted) out.positions.emplace_back(100.0 * g[0] / n, 100.0 * g[1] / n, 100.0 * g[2] / n);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (std::uint32_t side : {0u, n}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = 0; j < n; ++j) {
          std::array<std::uint32_t, 3> g[4];
          for (int c = 0; c < 4; ++c) {
            g[c][axis] = side;
            g[c][u] = i + (c == 1 || c == 2);
            g[c][v] = j + (c >= 2);
          }
          const std::uint32_t q[4] = {vertex(g[0]), vertex(g[1]), vertex(g[2]), vertex(g[3])};
          if (side) {  // normal along +axis: u, v counter-clockwise
            out.triangles.push_back({q[0], q[1], q[2]});
            out.triangles.push_back({q[0], q[2], q[3]});
          } else {
            out.triangles.push_back({q[0], q[2], q[1]});
            out.triangles.push_back({q[0], q[3], q[2]});
          }
        }
    }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: make_dense_mesh IN OUT MIN_FACES [FLAT_SPLITS]\n");
    return 1;
  }
  if (std::string(argv[1]) == "box") {
    const flexcast::IndexedMesh box = grid_box(std::strtoull(argv[3], nullptr, 10));
    flexcast::write_mesh(box, argv[2]);
    std::printf("%s: %zu vertices, %zu faces\n", argv[2], box.positions.size(),
                box.triangles.size());
    return 0;
  }
  const flexcast::ReadMeshResult in = flexcast::read_mesh(argv[1]);
  Mesh mesh;
  for (const auto& p : in.mesh.positions) mesh.add_vertex(Mesh::Point(p.x(), p.y(), p.z()));
  for (const auto& t : in.mesh.triangles)
    mesh.add_face(mesh.vertex_handle(t[0]), mesh.vertex_handle(t[1]), mesh.vertex_handle(t[2]));
  const int flat_splits = argc == 5 ? std::atoi(argv[4]) : 0;
  std::size_t min_faces = std::strtoull(argv[3], nullptr, 10);
  for (int s = 0; s < flat_splits; ++s) min_faces = (min_faces + 3) / 4;
  OpenMesh::Subdivider::Uniform::LoopT<Mesh> loop;
  loop.attach(mesh);
  while (mesh.n_faces() < min_faces) loop(1);
  loop.detach();
  flexcast::IndexedMesh out;
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.positions.emplace_back(p[0], p[1], p[2]);
  }
  for (auto f : mesh.faces()) {
    flexcast::Triangle t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) t[k++] = v.idx();
    out.triangles.push_back(t);
  }
  for (int s = 0; s < flat_splits; ++s) out = split_flat(out);
  flexcast::write_mesh(out, argv[2]);
  std::printf("%s: %zu vertices, %zu faces\n", argv[2], out.positions.size(), out.triangles.size());
  return 0;
}
