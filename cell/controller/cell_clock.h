#pragma once
// The cell's clock: device time, i.e. wall time scaled by time_scale (cellsim's), counted from
// an origin stored in the journal, so a restarted celld continues the same timeline (a cure that
// was due while celld was down is due at once).

#include <chrono>

namespace flexcast::cell {

/// Cell time in seconds since the journal's origin, scaled like the devices' time.
class CellClock {
 public:
  /// A clock with origin `epoch_unix_s` (Unix seconds) running `time_scale` times wall speed.
  CellClock(double epoch_unix_s = 0, double time_scale = 1)
      : epoch_unix_s_(epoch_unix_s), time_scale_(time_scale) {}
  /// Unix time now, s.
  static double unix_now_s() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  /// Cell time now, s.
  double now_s() const { return (unix_now_s() - epoch_unix_s_) * time_scale_; }
  /// Device seconds per wall second.
  double time_scale() const { return time_scale_; }
  /// The wall duration until cell time `cell_s` (zero when it has passed).
  std::chrono::steady_clock::duration wall_until(double cell_s) const {
    const double wall_s = (cell_s - now_s()) / time_scale_;
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(wall_s > 0 ? wall_s : 0));
  }

 private:
  double epoch_unix_s_;
  double time_scale_;
};

}  // namespace flexcast::cell
