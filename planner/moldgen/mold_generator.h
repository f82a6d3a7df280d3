#pragma once
// MoldGen (seed 2.3 and 3.3): from the object and its cut layout to a printable FlexMold. The
// object's signed distance field is offset outward by the shell thickness and the object is
// subtracted; a V-shaped slot around the ruled sheet of every cut (the gap at the inner surface,
// widening outward; see cut_sheet.h) is subtracted; pegs for rubber bands or thread are added on
// both sides of every cut, clear of every slot; the casting orientation, pour hole and air vents
// come from plan_vents; the pour hole gets a funnel socket and every vent a socket for a drinking
// straw. Before returning, MoldGen checks its own mold (mold_check.h): every cut open along its
// whole length, and one mold component per layout piece with the piece's volume. The mold is
// returned in the casting frame (casting "up" = +z), in millimetres, as a closed manifold mesh.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/moldgen/mold_check.h"
#include "planner/moldgen/vent_planner.h"

namespace flexcast {

/// Options of run_moldgen; lengths in millimetres.
struct MoldOptions {
  double shell_thickness_mm = 2.5;     ///< wall thickness (seed: 2–3 mm)
  double voxel_mm = 0;                 ///< 0: min(cut gap / 1.8, thickness / 8) (see voxel_reason)
  double analysis_voxel_mm = 0;        ///< vent analysis grid; 0: max(voxel, largest size / 48)
  double cut_gap_mm = 0.3;             ///< cut gap at the inner surface (seed: SLS tolerance)
  double cut_angle_deg = 30.0;         ///< full opening angle of the V profile
  bool pegs = true;                    ///< add pegs along the cuts
  double peg_spacing_mm = 12.0;        ///< distance between pegs along a cut
  double peg_offset_mm = 2.6;          ///< peg axis to cut centre line, on each side
  double peg_radius_mm = 1.0;          ///< peg shaft radius
  double peg_head_radius_mm = 1.5;     ///< ball head that keeps a band or thread on the peg
  double peg_height_mm = 3.0;          ///< protrusion beyond the outer surface
  double pour_hole_diameter_mm = 8.0;  ///< hole through the shell under the funnel
  double funnel_socket_diameter_mm = 12.4;  ///< seat of the funnel spout (12 mm + clearance)
  double vent_hole_diameter_mm = 3.0;       ///< hole through the shell under a straw
  double straw_socket_diameter_mm = 6.3;    ///< seat of a 6 mm drinking straw (+ clearance)
  double straw_inner_diameter_mm = 5.4;     ///< bore of that straw (resin rises in it)
  double socket_wall_mm = 1.6;              ///< wall of the funnel and straw sockets
  double socket_height_mm = 8.0;            ///< socket length above the shell
  double socket_shoulder_mm = 1.0;          ///< solid shell the straw or funnel rests on
  bool check = true;                        ///< throw InvalidMold when the self-check fails
  bool widen_gap_to_voxel = true;  ///< a given voxel too coarse for the gap widens the gap (warned)
  double volume_tolerance = 0.05;  ///< self-check: piece volume vs expected, relative
  bool openings = true;            ///< false: closed shell only (no cuts, holes, pegs)
  VentPlanOptions vents;           ///< orientation search and shaking angle α
  double mesh_error_mm =
      0;  ///< lean mold mesh: error bound of the decimation, e.g. 0.04 (0: every voxel's triangles)
  double mesh_tolerance_mm = 0;  ///< lean mold mesh: adaptive contour within this of the
                                 ///< full-resolution one, e.g. 0.05 (0: every voxel's triangles)
};

/// A pour hole or an air vent, in the casting frame (mm, +z up).
struct MoldOpening {
  bool pour = false;                    ///< true for the pour hole, false for a vent
  Eigen::Vector3d cavity_point_mm;      ///< top of the cavity the hole starts from
  double hole_diameter_mm = 0;          ///< hole through the shell
  double socket_diameter_mm = 0;        ///< seat for the funnel or straw
  double socket_outer_diameter_mm = 0;  ///< outside of the socket tube
  double socket_top_z_mm = 0;           ///< height of the socket's rim
  std::size_t covered_vertices = 0;     ///< analysis vertices whose air it takes
};

/// One connected piece of the printed mold, matched to its layout piece.
struct PrintedPiece {
  std::int32_t piece = -1;        ///< layout piece (-1: lies on no piece's faces)
  double volume_ml = 0;           ///< TPU volume of the component
  double expected_volume_ml = 0;  ///< the layout piece's expected volume (mold_check.h)
  double area_cm2 = 0;            ///< cavity area of the layout piece
};

/// What run_moldgen made and measured.
struct MoldResult {
  IndexedMesh mold_mm;                                     ///< the FlexMold, casting frame, outward
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< mesh frame to casting frame
  Eigen::Vector3d up_mesh_frame{0, 0, 1};  ///< casting "up" in the input mesh's frame
  double voxel_mm = 0;                     ///< voxel size used
  double cut_gap_mm = 0;                   ///< cut gap carved (the option, or widened to the voxel)
  std::string voxel_reason;                ///< why that size (printed by the tool)
  double analysis_voxel_mm = 0;            ///< voxel of the vent analysis surface
  double cavity_volume_ml = 0;             ///< cavity measured on the distance field
  double mesh_volume_ml = 0;               ///< object volume by the divergence theorem
  double pour_channel_volume_ml = 0;       ///< pour hole plus funnel seat, filled with resin
  double vent_volume_ml = 0;               ///< vent holes plus straws up to the funnel seat's rim
  double cast_volume_ml = 0;               ///< cavity + pour channel + vents
  std::vector<MoldOpening> openings;       ///< pour hole first, then vents
  std::size_t maxima = 0;                  ///< air-trapping maxima in the chosen orientation
  std::size_t most_maxima = 0;             ///< worst sampled orientation
  std::size_t pegs = 0;                    ///< pegs added
  std::vector<double> piece_volumes_ml;    ///< material of each mold component, largest first
  std::vector<PrintedPiece> pieces;        ///< every mold component with its layout piece
  std::vector<CutOpening> cut_openings;    ///< open length of every cut (self-check)
  std::vector<std::string> check_failures;  ///< what the self-check found wrong (empty: passed)
  std::size_t welded_faces_removed = 0;     ///< faces gone when welding as single precision
  std::size_t band_voxels = 0;              ///< active voxels of the fine distance field
  IndexedMesh analysis_surface_mm;    ///< cavity surface the vents were planned on, mesh frame
  VentPlan vent_plan;                 ///< the plan on that surface (mesh frame)
  std::vector<std::string> warnings;  ///< worth telling the user
  double seconds = 0;                 ///< wall time
  std::size_t full_faces = 0;         ///< faces of the contoured mold before the lean mesh
  double lean_seconds = 0;            ///< wall time of the lean mesh
};

/// Builds the FlexMold of `mesh_mm` (closed, outward, mm) for `layout`; UsageError for bad
/// options or a layout made for another mesh, InvalidMesh if the mesh has no inside,
/// InvalidMold (naming the cut and the place) when options.check and the self-check fails.
MoldResult run_moldgen(const IndexedMesh& mesh_mm, const CutLayout& layout,
                       const MoldOptions& options = {});

}  // namespace flexcast
