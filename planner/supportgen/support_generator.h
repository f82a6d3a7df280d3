#pragma once
// SupportGen (seed 3.4, Figure 21): a rigid cradle, printed in PLA, that holds the mold in its
// casting orientation (+z up). Its top is a height field over the mold's footprint: above every
// point it stops `clearance_mm` under the mold's lower envelope (a min-filter over the clearance
// radius) and never rises above the cradle height, so nothing holds the mold from above and it
// lifts straight out. Columns near the pour hole and vents stay `opening_clearance_mm` below
// them, and a label tab in front carries the embossed name and an up-arrow.
//
// With `shell` (--shell, issue 18) the cradle is a shell made for the slicer: a skin `wall_mm`
// thick under that top (measured along the surface's normal: the top eroded by a ball), cut off
// at the cradle height; the contour interpolates the height field, so the slicer sees smooth
// slopes, not a voxel staircase. Skin steeper than `overhang_deg` from vertical grows from what
// is under it layer by layer; skin flatter than that (and not a lip of at most its thickness on
// steeper skin below) is a bridge: thin ribs (`rib_mm`, one extrusion) on x and y lines every
// `rib_spacing_mm` stand on the bed under it, so it spans at most that far between them, and a
// patch of it that no rib line crosses gets a pillar. The ribs and the skin resting on the bed
// are the base. The hollow is open to the bed. The default is still the solid block (the capped
// top from the bed up, with a rim_mm rim): the shell misses issue 18's 2.5 h print-time target
// (docs/planner.md, SupportGen shell).

#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/moldgen/mold_generator.h"

namespace flexcast {

/// Options of run_supportgen; lengths in millimetres.
struct SupportOptions {
  double clearance_mm = 0.6;       ///< gap between mold and cradle
  double base_thickness_mm = 2.0;  ///< solid under the mold's lowest point
  double rim_mm = 3.0;             ///< rim around the mold's footprint (solid cradle)
  bool shell = false;              ///< true: the shell (--shell); false: solid from the bed up
  double wall_mm = 1.6;            ///< shell: the skin, across (--wall-mm)
  double rib_mm = 0.45;            ///< shell: rib thickness, one extrusion (--rib-mm)
  double rib_spacing_mm = 20.0;    ///< shell: ribs on x and y lines this far apart
  double overhang_deg = 45;        ///< shell: steepest overhang (from vertical) that prints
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
  std::size_t pillars = 0;       ///< shell: pillars under islands of skin no rib crosses
  std::size_t anchor_walls =
      0;  ///< shell: cells stood on the bed to end bridges the ribs leave open
};

/// Builds the cradle for a closed mold mesh in casting orientation; InvalidMesh if empty.
SupportResult run_supportgen(const IndexedMesh& mold_mm, const SupportOptions& options = {});

}  // namespace flexcast
