#pragma once
// The cell's clock: device time, i.e. wall time scaled by time_scale (cellsim's). It runs on the
// steady clock, so a system clock set back or forward while celld runs moves no deadline. The
// journal keeps a mark of the timeline (Unix time, cell time, time scale), rewritten with every
// journal write, and a restarted celld resumes from it:
//
//   resumed cell time = mark.cell_s + max(0, unix_now − mark.unix_s) × mark.time_scale
//
// i.e. the downtime runs at the scale that was in force (a cure that fell due while celld was
// down is due at once), never backwards (a system clock set back across the restart resumes
// at the mark), and from there the clock runs at the new time scale: a cellsim restarted with
// another --time-scale changes how fast cell time passes, not where the timeline is, so every
// deadline kept in cell time (cure, rock, prompts) stays right.

#include <algorithm>
#include <chrono>

namespace flexcast::cell {

/// A point of the cell's timeline, as the journal keeps it.
struct ClockMark {
  double unix_s = 0;      ///< Unix time of the mark, s
  double cell_s = 0;      ///< cell time then, s
  double time_scale = 0;  ///< device seconds per wall second then (0 = no mark)
};

/// The cell time a clock restarted at Unix time `unix_now_s` resumes from (see above), s.
inline double resume_cell_s(const ClockMark& mark, double unix_now_s) {
  return mark.cell_s + std::max(0.0, unix_now_s - mark.unix_s) * mark.time_scale;
}

/// Cell time in seconds since the journal's origin, scaled like the devices' time.
class CellClock {
 public:
  /// A clock reading `start_cell_s` now and running `time_scale` times wall speed.
  explicit CellClock(double start_cell_s = 0, double time_scale = 1)
      : start_cell_s_(start_cell_s),
        time_scale_(time_scale),
        steady_origin_(std::chrono::steady_clock::now()) {}
  /// Unix time now, s.
  static double unix_now_s() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  /// Cell time now, s.
  double now_s() const {
    const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - steady_origin_;
    return start_cell_s_ + wall.count() * time_scale_;
  }
  /// Device seconds per wall second.
  double time_scale() const { return time_scale_; }
  /// The timeline's point now, for the journal.
  ClockMark mark() const { return {unix_now_s(), now_s(), time_scale_}; }
  /// The wall duration until cell time `cell_s` (zero when it has passed).
  std::chrono::steady_clock::duration wall_until(double cell_s) const {
    const double wall_s = (cell_s - now_s()) / time_scale_;
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(wall_s > 0 ? wall_s : 0));
  }

 private:
  double start_cell_s_;
  double time_scale_;
  std::chrono::steady_clock::time_point steady_origin_;
};

}  // namespace flexcast::cell
