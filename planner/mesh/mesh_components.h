#pragma once
// The connected components of a triangle mesh: faces joined through shared vertices.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Component id of every face (0-based, numbered in the order of each component's first face);
/// `count`, when given, receives how many there are.
std::vector<std::uint32_t> face_components(const IndexedMesh& mesh, std::size_t* count = nullptr);

/// The same per vertex, ids as face_components gives; a vertex no face uses gets UINT32_MAX.
std::vector<std::uint32_t> vertex_components(const IndexedMesh& mesh, std::size_t* count = nullptr);

}  // namespace flexcast
