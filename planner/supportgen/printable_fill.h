#pragma once
// The least solid a shell needs to print without support material: on a voxel block whose
// layers are one voxel apart, every solid voxel must rest on a solid voxel directly below it or
// beside that one (its 4 neighbours), which is an overhang of at most 45°. The block is swept
// from the top layer down; where a layer does not carry the one above it, the shrunken (eroded)
// layer above is added under it, so a flat span gets a 45° inverted pyramid, not a full column.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace flexcast {

/// Voxel occupancy on cells (i, j, k), i in [0, nx), k = 0 the bottom layer (on the bed).
struct VoxelBlock {
  int nx = 0, ny = 0, nz = 0;
  std::vector<std::uint8_t> solid;  ///< 1 where solid, indexed by index(i, j, k)
  /// Allocates an empty block of nx × ny × nz voxels.
  VoxelBlock(int nx_, int ny_, int nz_);
  /// Flat index of (i, j, k); no bounds check.
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
  /// Occupancy of (i, j, k); false outside the block.
  bool at(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && solid[index(i, j, k)] != 0;
  }
};

/// Adds voxels (never removes any) so that every solid voxel above layer 0 rests on a solid voxel
/// at (i, j, k-1) or one of its 4 neighbours, and no 2 × 2 square with three or four solid voxels
/// lies over four empty ones; returns how many voxels were added.
std::size_t add_printable_fill_in_place(VoxelBlock& block);

}  // namespace flexcast
