#pragma once
// SupportGen (seed 3.4, Figure 21): a rigid cradle, printed in PLA, that holds the mold in its
// casting orientation (+z up). Its top is a height field over the mold's footprint: above every
// point it stops `clearance_mm` under the mold's lower envelope (a min-filter over the clearance
// radius) and never rises above the cradle height, so nothing holds the mold from above and it
// lifts straight out. Under that top the cradle is a shell (issue 18): a skin `wall_mm` thick
// (measured across the slope), a rim of `wall_mm` around the footprint standing on the bed (the
// base: the cradle's whole outline, so it does not tip), straight ribs every `rib_spacing_mm`
// from the bed to the skin, and under skin flatter than 45° the least fill that prints without
// support material (printable_fill.h). The hollow is open to the bed. Columns near the pour hole
// and vents stay `opening_clearance_mm` below them, and a label tab in front carries the
// embossed name and an up-arrow. The shell is opt-in (`shell`, --shell): sliced with the shipped
// profile it is not yet faster than the solid block (see docs/planner.md, SupportGen shell).

#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/moldgen/mold_generator.h"

namespace flexcast {

/// Options of run_supportgen; lengths in millimetres.
struct SupportOptions {
  double clearance_mm = 0.6;             ///< gap between mold and cradle
  double base_thickness_mm = 2.0;        ///< solid under the mold's lowest point
  double rim_mm = 3.0;                   ///< rim around the mold's footprint (solid cradle)
  bool shell = false;                    ///< true: a shell (--shell); false: solid from the bed up
  double wall_mm = 1.6;                  ///< shell: skin, rim and ribs (--wall-mm)
  double rib_spacing_mm = 20.0;          ///< shell: ribs on x and y lines this far apart
  double cradle_height_fraction = 0.35;  ///< cradle top, as a share of the mold's height
  double voxel_mm = 0.5;                 ///< sampling of the height field and its contour
  double opening_clearance_mm = 2.0;     ///< free space around pour hole and vent sockets
  std::vector<MoldOpening> openings;     ///< from flexmold.json (may be empty)
  std::string label = "FLEXMOLD";        ///< embossed name
  double label_pixel_mm = 1.2;           ///< font pixel (letters are 7 pixels high)
  double label_emboss_mm = 0.8;          ///< letter height above the tab
  double tab_thickness_mm = 3.0;         ///< label tab, from the bottom of the base
};

/// What run_supportgen made.
struct SupportResult {
  IndexedMesh support_mm;        ///< the cradle, in the mold's frame, outward, closed
  double base_z_mm = 0;          ///< bottom of the base (the print bed)
  double cradle_top_z_mm = 0;    ///< highest the cradle reaches around the mold
  double volume_ml = 0;          ///< printed volume
  std::size_t label_pixels = 0;  ///< raised pixels of the label
  std::size_t fill_voxels = 0;   ///< voxels added under flat skin so it prints without support
};

/// Builds the cradle for a closed mold mesh in casting orientation; InvalidMesh if empty.
SupportResult run_supportgen(const IndexedMesh& mold_mm, const SupportOptions& options = {});

}  // namespace flexcast
