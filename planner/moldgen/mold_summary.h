#pragma once
// `flexmold.json`, written next to `flexmold.stl` by MoldGen: what SupportGen and the recipe need
// to know about the mold without re-deriving it (orientation, openings, volumes). Positions are
// in the mold file's frame (the casting frame, +z up), millimetres.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/moldgen/mold_generator.h"

namespace flexcast {

/// The facts about a generated mold that later stages read.
struct MoldSummary {
  std::string mold_file;                                   ///< the STL it describes, as written
  double shell_thickness_mm = 0;                           ///< requested wall
  double voxel_mm = 0;                                     ///< voxel used
  double shaking_angle_deg = 0;                            ///< α the vents were planned for
  double cavity_volume_ml = 0;                             ///< cavity (the cast object)
  double mesh_volume_ml = 0;                               ///< input mesh volume
  double pour_channel_volume_ml = 0;                       ///< pour hole and funnel seat
  double vent_volume_ml = 0;                               ///< vent holes and straws
  double cast_volume_ml = 0;                               ///< sum of the three above
  Eigen::Vector3d orientation_up{0, 0, 1};                 ///< casting up in the input mesh's frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< mesh frame to mold frame
  std::vector<MoldOpening> openings;                       ///< pour hole first, then vents
  std::size_t maxima = 0;            ///< air-trapping maxima before the shaking reduction
  std::size_t pegs = 0;              ///< pegs on the mold
  std::vector<PrintedPiece> pieces;  ///< every mold component with its layout piece and volume
  std::vector<CutOpening> cuts;      ///< every cut with its open length (MoldGen's check)
};

/// The summary of a MoldGen run whose mold was written to `mold_file`.
MoldSummary summarize_mold(const MoldResult& result, const MoldOptions& options,
                           const std::string& mold_file);

/// `flexmold.stl` -> `flexmold.json` (same folder and stem).
std::filesystem::path mold_summary_path(const std::filesystem::path& mold_file);

/// Writes the summary atomically; IoError on failure.
void write_mold_summary(const MoldSummary& summary, const std::filesystem::path& path);

/// Reads a summary; IoError if unreadable, InvalidMesh naming the key if malformed.
MoldSummary read_mold_summary(const std::filesystem::path& path);

}  // namespace flexcast
