#pragma once
// Meshes for the report's 3D view: a mold or support of hundreds of thousands of triangles is
// too heavy for a browser page, so it is coarsened by vertex clustering (Rossignac & Borrel
// 1993): vertices in one cell of a uniform grid become one (their mean), triangles that
// collapse are dropped. Robust to any input (open, non-manifold, many parts); a picture, not a
// geometry to print.

#include <cstddef>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// The mesh with at most `max_triangles` triangles: unchanged when it already has no more, else
/// clustered on a grid whose cell grows by 1.25× from an estimate until it is under the budget.
IndexedMesh decimate_for_viewer(const IndexedMesh& mesh, std::size_t max_triangles);

}  // namespace flexcast
