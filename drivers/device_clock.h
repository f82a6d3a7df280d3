#pragma once
// The one clock of a cell's drivers. Device time is steady time, or steady time scaled by
// cellsim's time_scale (device seconds per wall second) so that a simulated cell runs in device
// time: deadlines of pumping, motion and printing, status and event times, job durations.
// Host-facing timing (poll periods, reply timeouts, the dispenser's watchdog) stays in wall time,
// as cellsim keeps it (sim/README.md "Time").
//
//   device_now = origin + (steady_now − origin) × time_scale

#include <chrono>
#include <string>

namespace flexcast::drivers {

/// Steady time scaled by a time scale; time_scale 1 is the steady clock itself.
class DeviceClock {
 public:
  /// A clock running `time_scale` device seconds per wall second (> 0; 1 = steady time).
  explicit DeviceClock(double time_scale = 1.0);
  /// Device time now (on steady_clock's time line, equal to it at construction).
  std::chrono::steady_clock::time_point now() const;
  /// Device seconds per wall second.
  double time_scale() const { return time_scale_; }
  /// Device seconds between two device time points.
  static double seconds_between(std::chrono::steady_clock::time_point from,
                                std::chrono::steady_clock::time_point to);
  /// The unscaled steady clock every driver uses when given none.
  static const DeviceClock& steady();

 private:
  double time_scale_;
  std::chrono::steady_clock::time_point origin_;
};

/// `s` seconds as a steady_clock duration (timer expiries, deadlines).
inline std::chrono::steady_clock::duration seconds_duration(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

/// Outcome of read_time_scale().
struct TimeScaleRead {
  double time_scale = 1;  ///< cellsim's time_scale (1 when the file has none)
  std::string error;      ///< why the file could not be read ("" on success)
};

/// Reads `time_scale` from cellsim's DIR/endpoints.json.
TimeScaleRead read_time_scale(const std::string& endpoints_json_path);

}  // namespace flexcast::drivers
