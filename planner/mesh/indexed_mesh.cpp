#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

BoundingBox bounding_box(const IndexedMesh& mesh) {
  BoundingBox box;
  if (mesh.positions.empty()) return box;
  box.min = box.max = mesh.positions.front();
  for (const Eigen::Vector3d& p : mesh.positions) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

void scale_in_place(IndexedMesh& mesh, double factor) {
  for (Eigen::Vector3d& p : mesh.positions) p *= factor;
}

}  // namespace flexcast
