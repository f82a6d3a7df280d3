#include "planner/supportgen/printable_fill.h"

#include <stdexcept>

namespace flexcast {
namespace {

using Layer = std::vector<std::uint8_t>;

struct Plane {
  int nx, ny;
  bool get(const Layer& l, int i, int j) const {
    return i >= 0 && j >= 0 && i < nx && j < ny && l[static_cast<std::size_t>(j) * nx + i] != 0;
  }
  // True if (i, j) or one of its 4 neighbours is set in l.
  bool near(const Layer& l, int i, int j) const {
    return get(l, i, j) || get(l, i - 1, j) || get(l, i + 1, j) || get(l, i, j - 1) ||
           get(l, i, j + 1);
  }
  bool interior(const Layer& l, int i, int j) const {
    return get(l, i, j) && get(l, i - 1, j) && get(l, i + 1, j) && get(l, i, j - 1) &&
           get(l, i, j + 1);
  }
};

// Voxels of `above` that nothing in `below` carries (not on it nor beside it).
Layer uncarried(const Plane& p, const Layer& above, const Layer& below) {
  Layer u(above.size(), 0);
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i)
      if (p.get(above, i, j) && !p.near(below, i, j)) u[static_cast<std::size_t>(j) * p.nx + i] = 1;
  return u;
}

// Makes `below` carry `above`, adding as little as it can; returns the voxels added.
std::size_t carry(const Plane& p, const Layer& above, Layer& below) {
  std::size_t added = 0;
  const auto set = [&](int i, int j) {
    std::uint8_t& cell = below[static_cast<std::size_t>(j) * p.nx + i];
    added += cell == 0;
    cell = 1;
  };
  const Layer u = uncarried(p, above, below);
  // First the eroded layer above next to what is uncarried: spans shrink by a voxel per layer.
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i)
      if (p.interior(above, i, j) && p.near(u, i, j)) set(i, j);
  // Then straight columns under what is still uncarried (thin parts the erosion lost).
  const Layer rest = uncarried(p, above, below);
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i)
      if (p.get(rest, i, j)) set(i, j);
  // No 2 × 2 square with three or four solid voxels over four empty ones: the contour would
  // make a flat overhang under it. The corner solid above (and opposite the empty one) is added.
  for (int j = 0; j + 1 < p.ny; ++j)
    for (int i = 0; i + 1 < p.nx; ++i) {
      const int di[4] = {0, 1, 0, 1}, dj[4] = {0, 0, 1, 1};
      int solid = 0, empty_at = -1;
      bool carried = false;
      for (int q = 0; q < 4; ++q) {
        if (p.get(above, i + di[q], j + dj[q]))
          ++solid;
        else
          empty_at = q;
        carried = carried || p.get(below, i + di[q], j + dj[q]);
      }
      if (carried || solid < 3) continue;
      const int q = empty_at < 0 ? 0 : 3 - empty_at;
      set(i + di[q], j + dj[q]);
    }
  return added;
}

}  // namespace

VoxelBlock::VoxelBlock(int nx_, int ny_, int nz_) : nx(nx_), ny(ny_), nz(nz_) {
  if (nx <= 0 || ny <= 0 || nz <= 0) throw std::invalid_argument("VoxelBlock: empty block");
  solid.assign(static_cast<std::size_t>(nx) * ny * nz, 0);
}

std::size_t add_printable_fill_in_place(VoxelBlock& block) {
  const Plane p{block.nx, block.ny};
  const std::size_t layer = static_cast<std::size_t>(block.nx) * block.ny;
  std::size_t added = 0;
  for (int k = block.nz - 1; k > 0; --k) {
    const Layer above(block.solid.begin() + static_cast<std::ptrdiff_t>(layer * k),
                      block.solid.begin() + static_cast<std::ptrdiff_t>(layer * (k + 1)));
    Layer below(block.solid.begin() + static_cast<std::ptrdiff_t>(layer * (k - 1)),
                block.solid.begin() + static_cast<std::ptrdiff_t>(layer * k));
    added += carry(p, above, below);
    std::copy(below.begin(), below.end(),
              block.solid.begin() + static_cast<std::ptrdiff_t>(layer * (k - 1)));
  }
  return added;
}

}  // namespace flexcast
