#pragma once
// Loose components: pieces whose volume is a small fraction of the largest piece's (scan
// debris, a fin, a crumb) are dropped. A piece's volume is measured from its own centre, so an
// open fragment counts with the cone it spans and a flat sheet with none.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// What drop_debris_in_place found and removed.
struct DebrisReport {
  std::size_t components = 0;     ///< pieces before
  std::size_t dropped = 0;        ///< pieces removed
  std::size_t dropped_faces = 0;  ///< their faces
  double dropped_volume_ml = 0;   ///< their volume
  double largest_volume_ml = 0;   ///< volume of the largest piece
  double second_volume_ml = 0;    ///< volume of the largest piece kept after it (0 if none)
};

/// Removes every piece with less than `fraction` of the largest piece's volume; `flags` (one per
/// face, may be null) follows the faces.
DebrisReport drop_debris_in_place(IndexedMesh& mesh, double fraction,
                                  std::vector<std::uint8_t>* flags);

/// Signed volume of each piece (index = id from face_components), millilitres, measured from its
/// centre (negative for an inward piece).
std::vector<double> component_signed_volumes_ml(const IndexedMesh& mesh,
                                                const std::vector<std::uint32_t>& component,
                                                std::size_t count);

}  // namespace flexcast::repair
