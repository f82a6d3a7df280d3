#pragma once
// Pictures for the planner's report: an Embree ray caster that draws a mesh with one colour per
// face (a patch layout, a stretch heat map) from one or more orthographic views side by side,
// with simple two-sided Lambert shading, and writes PNG.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// An 8-bit RGB colour.
using Rgb = std::array<std::uint8_t, 3>;

/// Camera and image options.
struct RenderOptions {
  int view_width_px = 640;   ///< width of one view
  int view_height_px = 640;  ///< height of one view
  std::vector<Eigen::Vector3d> view_directions{{-1, -0.6, -0.5},
                                               {1, 0.6, -0.5}};  ///< looking along these
  Eigen::Vector3d up{0, 0, 1};    ///< image "up" (projected orthogonal to each view)
  double margin = 1.08;           ///< frame size as a multiple of the bounding sphere
  Rgb background{255, 255, 255};  ///< colour where no face is hit
  bool use_frame_box = false;     ///< frame `frame_box` instead of the mesh's bounding box
  BoundingBox frame_box;          ///< what to frame when use_frame_box (frames of a sequence), mm
};

/// An RGB image, rows from the top.
struct RgbImage {
  int width_px = 0;               ///< width in pixels
  int height_px = 0;              ///< height in pixels
  std::vector<std::uint8_t> rgb;  ///< 3 bytes per pixel, row-major
};

/// One orthographic view as the renderer framed it: maps points to pixels of the whole image.
struct ViewCamera {
  Eigen::Vector3d centre{0, 0, 0};  ///< centre of the frame, mm
  Eigen::Vector3d right{1, 0, 0};   ///< image x direction (unit)
  Eigen::Vector3d up{0, 1, 0};      ///< image y direction, upwards (unit)
  Eigen::Vector3d dir{0, 0, -1};    ///< viewing direction (unit)
  double half_height_mm = 1;        ///< half the frame height
  double aspect = 1;                ///< frame width / height
  double eye_distance_mm = 1;       ///< rays start this far behind the centre
  int width_px = 1;                 ///< view width
  int height_px = 1;                ///< view height
  int x_offset_px = 0;              ///< left edge of this view in the image
  /// Pixel position (x right, y down, in the whole image) and depth along the ray (mm) of `p`.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const;
};

/// Pictures with what is needed to draw on them: the cameras and the depth of every pixel.
struct RenderedViews {
  RgbImage image;                   ///< the views side by side
  std::vector<ViewCamera> cameras;  ///< one per view, in order
  std::vector<float> depth_mm;      ///< per pixel, distance from the ray origin; +inf where no face
  /// True when `p` (on or near the surface) is not hidden by a face nearer the viewer in view
  /// `view`: its depth is within `tolerance_mm` of the nearest surface around its pixel.
  bool visible(std::size_t view, const Eigen::Vector3d& p, double tolerance_mm) const;
};

/// Ray-casts `mesh` with `face_colour[f]` per face; UsageError if the sizes differ.
RgbImage render_face_colours(const IndexedMesh& mesh, const std::vector<Rgb>& face_colour,
                             const RenderOptions& options = {});

/// As render_face_colours, keeping the cameras and the depth buffer for overlays.
RenderedViews render_views(const IndexedMesh& mesh, const std::vector<Rgb>& face_colour,
                           const RenderOptions& options = {});

/// Writes an 8-bit RGB PNG (libpng), atomically; IoError on failure.
void write_png(const RgbImage& image, const std::filesystem::path& path);

/// Heat-map colour of a stretch against the feasibility limit: blue at 1, through green and
/// yellow to red at `limit`, magenta above it.
Rgb stretch_colour(double stretch, double limit);

/// Per-face colours of a heat map of `face_stretch` against `limit`.
std::vector<Rgb> stretch_face_colours(const std::vector<double>& face_stretch, double limit);

}  // namespace flexcast
