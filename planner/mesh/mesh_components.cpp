#include "planner/mesh/mesh_components.h"

#include <limits>

#include "planner/mesh/disjoint_sets.h"

namespace flexcast {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The union-find of the mesh's vertices, joined along every face.
DisjointSets joined_vertices(const IndexedMesh& mesh) {
  DisjointSets sets(mesh.positions.size());
  for (const Triangle& t : mesh.triangles) {
    sets.unite(t[0], t[1]);
    sets.unite(t[1], t[2]);
  }
  return sets;
}

// Component id of each root, in the order of the first face of each component.
std::vector<std::uint32_t> ids_of_roots(const IndexedMesh& mesh, DisjointSets& sets,
                                        std::size_t* count) {
  std::vector<std::uint32_t> id_of_root(mesh.positions.size(), kNone);
  std::uint32_t next = 0;
  for (const Triangle& t : mesh.triangles) {
    std::uint32_t& id = id_of_root[sets.find(t[0])];
    if (id == kNone) id = next++;
  }
  if (count) *count = next;
  return id_of_root;
}

}  // namespace

std::vector<std::uint32_t> face_components(const IndexedMesh& mesh, std::size_t* count) {
  DisjointSets sets = joined_vertices(mesh);
  const std::vector<std::uint32_t> id_of_root = ids_of_roots(mesh, sets, count);
  std::vector<std::uint32_t> component(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    component[f] = id_of_root[sets.find(mesh.triangles[f][0])];
  return component;
}

std::vector<std::uint32_t> vertex_components(const IndexedMesh& mesh, std::size_t* count) {
  DisjointSets sets = joined_vertices(mesh);
  const std::vector<std::uint32_t> id_of_root = ids_of_roots(mesh, sets, count);
  std::vector<std::uint32_t> component(mesh.positions.size());
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) component[v] = id_of_root[sets.find(v)];
  return component;
}

}  // namespace flexcast
