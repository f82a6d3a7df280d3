#pragma once
// The final extraction as a sequence of pictures (the seed's Figure 20 idea, for the technician):
// the worst piece of the layout is pulled off the cast once more with its recorded pull, and a
// few frames of the motion are drawn over the grey cast, every triangle coloured by the stretch
// the layout records for it (cut_layout.json face_max_stretch), so the pictures agree with the
// heat map and the numbers above. The re-run is for the motion only: its own stretch depends
// on the discretisation (the Unfolder simulates a decimated copy) and is not shown as a verdict.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of write_extraction_frames.
struct ExtractionFrameOptions {
  int frames = 8;             ///< pictures in the sequence (at least 2)
  int view_px = 300;          ///< width and height of one picture
  double target_edge_mm = 0;  ///< remesh edge of the simulated piece, mm (0: the mesh as it is)
  int max_steps = 600;        ///< step limit of the simulation
  int iterations_per_step =
      10;  ///< projective-dynamics iterations per step (a picture, not a verdict)
};

/// The written sequence.
struct ExtractionFrames {
  int piece = -1;                      ///< the piece shown (0-based), -1: none simulated
  std::string status;                  ///< "extracted", "infeasible", "aborted"
  double max_stretch = 1;              ///< worst stretch of this run
  std::vector<std::string> png_files;  ///< file names in the folder, in order
  std::vector<int> steps;              ///< simulation step of every picture
  std::vector<double>
      frame_max_stretch;  ///< worst recorded stretch of the piece (the same in every picture)
};

/// Simulates the worst piece of `layout` (cut_layout.json) on `mesh_mm` and writes
/// DIR/extraction_NN.png; InvalidMesh or SolverFailed from the simulation.
ExtractionFrames write_extraction_frames(const std::filesystem::path& dir,
                                         const IndexedMesh& mesh_mm, const nlohmann::json& layout,
                                         const ExtractionFrameOptions& options = {});

/// The frames with step captions and one colour bar, as an SVG document.
std::string svg_extraction_frames(const ExtractionFrames& frames, int view_px, double limit);

}  // namespace flexcast
