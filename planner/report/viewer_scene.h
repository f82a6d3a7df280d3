#pragma once
// The report's interactive 3D view, written into the job folder so it works offline:
//
//   DIR/viewer/three.min.js, OrbitControls.js, three-LICENSE.txt   copied from Debian's libjs-three
//   DIR/viewer/viewer.js                                           our page code (built into
//   flexmold) DIR/viewer/scene.js                                            the layers, decimated,
//   in the casting pose
//
// Plain <script> files (no modules, no fetch), because browsers refuse both from file:// pages.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// One mesh layer of the view.
struct ViewerLayer {
  std::string name;     ///< id, e.g. "mold"
  std::string label;    ///< checkbox text, e.g. "Mold (TPU)"
  std::string colour;   ///< CSS colour, e.g. "#e8c878"
  double opacity = 1;   ///< 1 = opaque
  IndexedMesh mesh_mm;  ///< in the casting pose (+z up), full resolution
};

/// A marked point: the pour hole or a vent.
struct ViewerMarker {
  std::string label;                  ///< "pour hole", "vent 1"
  std::string kind;                   ///< "pour" or "vent"
  Eigen::Vector3d point_mm{0, 0, 0};  ///< where it opens into the cavity, casting pose
  double top_z_mm = 0;                ///< top of its socket (the funnel or straw starts there)
  double diameter_mm = 0;             ///< hole diameter
};

/// Options of write_viewer.
struct ViewerOptions {
  std::size_t max_triangles_per_layer = 60000;  ///< layers above this are decimated for the browser
  std::filesystem::path three_dir = "/usr/share/javascript/three";  ///< Debian libjs-three
  std::filesystem::path three_licence = "/usr/share/doc/libjs-three/copyright";  ///< its licence
};

/// What was written.
struct ViewerResult {
  bool available = false;                    ///< three.js was found and copied
  std::string note;                          ///< why not, for the page
  std::vector<std::size_t> layer_triangles;  ///< triangles shown per layer (after decimation)
};

/// Writes DIR/viewer/ with `layers`, the numbered `cuts` (polylines, casting pose) and `markers`.
/// Without three.js only scene.js and viewer.js are written and `note` says how to get it.
/// IoError if a file cannot be written.
ViewerResult write_viewer(const std::filesystem::path& dir, const std::vector<ViewerLayer>& layers,
                          const std::vector<std::vector<Eigen::Vector3d>>& cuts,
                          const std::vector<ViewerMarker>& markers,
                          const ViewerOptions& options = {});

/// The HTML of the view (a canvas host, layer toggles, the script tags).
std::string viewer_html(const ViewerResult& viewer);

}  // namespace flexcast
