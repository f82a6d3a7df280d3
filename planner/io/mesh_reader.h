#pragma once
// Mesh intake: STL (binary and ASCII), OBJ, PLY (ASCII and binary), OFF and 3MF into an
// IndexedMesh. STL triangle soups are welded into an indexed mesh. Every reader rejects what it
// cannot use with InvalidMesh naming the byte offset or line, and validates indices and
// coordinates (how many are wrong, and the first example).

#include <filesystem>
#include <string>
#include <string_view>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// File formats the planner reads.
enum class MeshFormat { kStl, kObj, kPly, kOff, k3mf };

/// What was read, plus facts about the file worth reporting.
struct ReadMeshResult {
  IndexedMesh mesh;                      ///< the mesh in file units
  MeshFormat format = MeshFormat::kStl;  ///< format the file was parsed as
  std::string encoding;                  ///< "ascii", "binary_little_endian", "binary", "zip"
  std::size_t welded_vertices = 0;       ///< duplicate STL corners merged into shared vertices
  std::string declared_units;            ///< unit the file itself declares (3MF), else empty
};

/// Format chosen from the file name's extension (case-insensitive); UsageError if unknown.
MeshFormat format_from_extension(const std::filesystem::path& path);

/// Lower-case name of a format ("stl", "obj", ...).
std::string_view format_name(MeshFormat format);

/// Reads a mesh file; IoError if it cannot be read, InvalidMesh if its contents are not a mesh.
ReadMeshResult read_mesh(const std::filesystem::path& path);

/// Parses an in-memory file (any format but 3MF); `source` names it in error messages.
ReadMeshResult parse_mesh(std::string_view bytes, MeshFormat format, std::string_view source);

/// Checks indices are in range and coordinates finite; InvalidMesh naming count and example.
void validate_mesh_data(const IndexedMesh& mesh, std::string_view source);

}  // namespace flexcast
