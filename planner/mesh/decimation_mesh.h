#pragma once
// The OpenMesh mesh type of the planner's edge-collapse decimations (labelled_decimation for the
// simulation's copies, mold/lean_mesh for lean molds): double positions, status on vertices,
// edges and faces (collapses mark them deleted), face normals (normal-flipping checks).
// Included by .cpp files only: OpenMesh stays out of the planner's public headers.

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace flexcast {

/// OpenMesh traits of DecimationMesh.
struct DecimationTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};

/// A triangle mesh a DecimaterT can collapse.
using DecimationMesh = OpenMesh::TriMesh_ArrayKernelT<DecimationTraits>;

}  // namespace flexcast
