#pragma once
// Mesh output in millimetres for slicers and print services: STL (binary or ASCII), OBJ, OFF,
// PLY and 3MF. Files are written to a temporary name and renamed, so a failed write never leaves
// a partial file that looks complete.

#include <filesystem>
#include <string>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Output encodings for formats that have more than one.
enum class MeshEncoding { kBinary, kAscii };

/// What a 3MF says about its one part besides the geometry (the unit is always millimetres).
struct MeshPart {
  std::string name;      ///< object name and Title; empty: the file's stem
  std::string material;  ///< base material of the object, e.g. "TPU 92A"; empty: none
};

/// Writes `mesh` in the format given by the extension (.stl .obj .off .ply .3mf); IoError on
/// failure. `part` names the object and its material in a 3MF; other formats ignore it.
void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path,
                MeshEncoding encoding = MeshEncoding::kBinary, const MeshPart& part = {});

}  // namespace flexcast
