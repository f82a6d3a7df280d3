#pragma once
// A print job as the host streams it: the commands of a G-code file without comments and blank
// lines, plus what the slicer said about the print time (PrusaSlicer's
// `; estimated printing time (normal mode) = 1h 2m 3s` and `M73 P<percent> R<minutes>`).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flexcast::drivers {

/// Commands to stream, with the slicer's time estimate.
struct GcodeJob {
  std::string name;                        ///< file name or "commands", for messages
  std::vector<std::string> commands;       ///< comment-free commands, in order
  std::vector<long> source_lines;          ///< 1-based line of each command in the file
  std::optional<double> estimated_time_s;  ///< slicer's total estimate, s (nullopt if absent)
  /// Bytes of the commands (without framing), for progress by bytes.
  std::size_t command_bytes() const;
};

/// Outcome of load_gcode_file().
struct GcodeLoadResult {
  GcodeJob job;       ///< valid when error is empty
  std::string error;  ///< why the file could not be read
};

/// Reads a G-code file: strips comments (firmware_protocols' strip_comment), keeps the slicer
/// estimate; lines longer than Marlin accepts are an error naming the line.
GcodeLoadResult load_gcode_file(const std::string& path);
/// A job from commands given directly (comments stripped, blanks dropped).
GcodeJob make_gcode_job(const std::vector<std::string>& commands, std::string name = "commands");
/// Parses "1d 2h 3m 4s" (any subset, in that order) to seconds; nullopt when malformed.
std::optional<double> parse_slicer_duration(std::string_view text);
/// Minutes remaining of an `M73 ... R<minutes>` command, nullopt for anything else.
std::optional<double> m73_remaining_min(std::string_view command);

/// The modal settings a job has set so far that parking the head changes (the park moves use
/// G91/G90 and their own feedrates): what resume must put back before the job's next line.
struct JobModes {
  std::string positioning = "G90";  ///< the job's last G90 or G91 (Marlin starts absolute)
  std::string extrusion;            ///< the job's last M82 or M83 ("" = none yet)
  std::string feedrate;             ///< the F word of the job's last G0-G3 that has one, "F1800"
  /// Notes one job command as it is sent.
  void note(std::string_view command);
  /// Commands that restore the modes: positioning, then extrusion (G90/G91 also set E's mode),
  /// then `G1 F..` (a feedrate without a move).
  std::vector<std::string> restore_commands() const;
};

}  // namespace flexcast::drivers
