#pragma once
// One parser per file format, internal to planner/io; mesh_reader.cpp dispatches to them.

#include <filesystem>
#include <string_view>
#include <vector>

#include "planner/io/mesh_reader.h"

namespace flexcast::io {

/// Binary or ASCII STL; the triangle soup is welded by exact corner position.
ReadMeshResult parse_stl(std::string_view bytes, std::string_view source);
/// Wavefront OBJ: `v` and `f` lines (polygons fan-triangulated, negative indices allowed).
ReadMeshResult parse_obj(std::string_view bytes, std::string_view source);
/// OFF (also COFF/NOFF headers): counts, vertices, polygon faces.
ReadMeshResult parse_off(std::string_view bytes, std::string_view source);
/// PLY, ASCII or binary (either endianness), vertex x/y/z and face vertex_indices.
ReadMeshResult parse_ply(std::string_view bytes, std::string_view source);
/// 3MF through lib3mf: every mesh object of the model, build transforms applied.
ReadMeshResult read_3mf(const std::filesystem::path& path);

/// An empty result of a text format: `format`, encoding "ascii".
inline ReadMeshResult ascii_result(MeshFormat format) {
  ReadMeshResult result;
  result.format = format;
  result.encoding = "ascii";
  return result;
}

/// Merges corners with bit-identical positions; corners come three per triangle.
IndexedMesh weld_triangle_soup(const std::vector<Eigen::Vector3d>& corners, std::size_t* merged);

}  // namespace flexcast::io
