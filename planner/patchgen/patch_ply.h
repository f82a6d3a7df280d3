#pragma once
// `patches.ply`: the mesh (mm) with a per-face `patch` id and per-face red/green/blue colour that
// MeshLab shows, plus an `edge` element holding the boundary polylines (candidate cuts χ_ij) with
// the two patches each edge separates. ASCII, written atomically.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/patchgen/patch_boundaries.h"

namespace flexcast {

/// Distinct, deterministic colour of a patch (golden-ratio hues).
std::array<std::uint8_t, 3> patch_colour(std::int32_t patch);

/// Writes `patches.ply`; IoError if the file cannot be written.
void write_patch_ply(const IndexedMesh& mesh_mm, const std::vector<std::int32_t>& patch_of_face,
                     const std::vector<PatchBoundary>& boundaries,
                     const std::filesystem::path& path);

/// A patch layout read back from `patches.ply`.
struct PatchPly {
  IndexedMesh mesh;                         ///< the mesh, mm
  std::vector<std::int32_t> patch_of_face;  ///< per-face patch id
};

/// Reads a file written by write_patch_ply; IoError if unreadable, InvalidMesh if malformed.
PatchPly read_patch_ply(const std::filesystem::path& path);

}  // namespace flexcast
