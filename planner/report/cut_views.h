#pragma once
// Pictures of the artefact with its cuts numbered, from four sides and from above, in the
// casting pose: the ray-cast picture of each view (PNG) with the visible parts of every cut
// drawn over it and its number at its visible middle (SVG).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// One cut to draw: its number and polyline (mm, in the mesh's frame).
struct NumberedCut {
  std::uint32_t number = 0;                ///< label on the pictures
  std::vector<Eigen::Vector3d> points_mm;  ///< polyline
};

/// Options of write_cut_views.
struct CutViewOptions {
  int view_px = 520;                                       ///< width and height of one view
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< mesh frame to casting pose (+z up)
};

/// One written view.
struct CutView {
  std::string name;          ///< "front", "right", "back", "left", "top"
  std::string png_file;      ///< file name in the folder, e.g. "cuts_front.png"
  std::string svg;           ///< the SVG document: picture plus cuts and numbers
  std::size_t labelled = 0;  ///< cuts numbered in this view
};

/// Renders the five views of `mesh_mm` with `face_colour` to DIR/cuts_<name>.png and returns
/// them with their overlays; IoError if a picture cannot be written.
std::vector<CutView> write_cut_views(const std::filesystem::path& dir, const IndexedMesh& mesh_mm,
                                     const std::vector<std::array<std::uint8_t, 3>>& face_colour,
                                     const std::vector<NumberedCut>& cuts,
                                     const CutViewOptions& options = {});

}  // namespace flexcast
