#pragma once
// Local, exact fixes of a mesh's connectivity: nothing here moves a vertex. Exact duplicate
// vertices are welded, faces with a repeated corner or a second copy dropped, vertices (and so
// edges) whose faces form several fans split into one copy per fan, and faces turned to agree
// with their component and to point outward. Each pass edits in place and keeps `flags` (one
// byte per face, may be null) aligned with the faces.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Merges vertices at exactly the same position; returns how many were merged away.
std::size_t weld_exact_duplicates_in_place(IndexedMesh& mesh);

/// What remove_bad_faces_in_place dropped.
struct BadFaces {
  std::size_t repeated_corner = 0;  ///< faces using one vertex twice
  std::size_t duplicates = 0;       ///< faces on the same three vertices as an earlier face
};

/// Drops faces with a repeated corner and repeated faces (either orientation).
BadFaces remove_bad_faces_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>* flags);

/// Gives every fan of faces around a vertex its own vertex (fans join only across edges with
/// exactly two faces), which also separates the faces of a non-manifold edge. Returns how many
/// vertices were split.
std::size_t split_non_manifold_vertices_in_place(IndexedMesh& mesh);

/// What orient_consistently_in_place did.
struct Orientation {
  std::size_t flipped_faces = 0;  ///< faces turned to agree with the majority of their component
  bool orientable = true;  ///< false: some component has no consistent orientation (untouched)
};

/// Turns the minority of each component's faces to agree with the rest.
Orientation orient_consistently_in_place(IndexedMesh& mesh);

/// Inverts every component whose signed volume is negative; returns how many were inverted.
std::size_t turn_outward_in_place(IndexedMesh& mesh);

}  // namespace flexcast::repair
