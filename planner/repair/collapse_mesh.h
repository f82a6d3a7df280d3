#pragma once
// The OpenMesh mesh type of repair's edge collapses (needle_removal, budget_decimation): double
// positions, status on every element (collapses mark them deleted, garbage collection drops
// them), face normals (the decimater's normal-flipping check). Included by .cpp files only.

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace flexcast::repair {

/// OpenMesh traits of CollapseMesh.
struct CollapseTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
  VertexAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};

/// A triangle mesh whose edges repair collapses.
using CollapseMesh = OpenMesh::TriMesh_ArrayKernelT<CollapseTraits>;

}  // namespace flexcast::repair
