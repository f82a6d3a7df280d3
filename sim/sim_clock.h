#pragma once
// The simulator's clock. Physical processes (motion, heating, pumping, tilting) run on device
// time = wall time × time_scale; host-facing intervals (busy keep-alives, auto-reports, the
// dispenser's communication watchdog, the emulated baud rate) stay in wall time because the
// host measures them with its own clock.
//
// Time is counted in whole ticks of one quantum, kSimTickS = 1 µs, everywhere in the simulator:
// a device that counts whole periods (the tilt table's rocking cycles) divides integers, so a
// count is exact after days of device time, where a floating-point division loses a period
// (at 1e7 s, (t − start) / 0.7 s is off by about 1e-9 of a cycle). Seconds given by a host or a
// test are rounded to the nearest tick once, at the edge (SimTime::at_seconds, sim_ticks).

#include <chrono>
#include <cmath>
#include <cstdint>

namespace flexcast::sim {

/// A count of simulator ticks (1 tick = kSimTickS).
using SimTicks = std::int64_t;
/// Ticks per second.
inline constexpr SimTicks kSimTicksPerS = 1'000'000;
/// The simulator's time quantum, s.
inline constexpr double kSimTickS = 1.0 / static_cast<double>(kSimTicksPerS);

/// `seconds` as the nearest whole number of ticks.
inline SimTicks sim_ticks(double seconds) {
  return static_cast<SimTicks>(std::llround(seconds * static_cast<double>(kSimTicksPerS)));
}
/// `ticks` in seconds.
inline double sim_seconds(SimTicks ticks) {
  return static_cast<double>(ticks) / static_cast<double>(kSimTicksPerS);
}

/// A point in time seen by a simulated device, in whole ticks.
struct SimTime {
  SimTicks device_ticks = 0;  ///< device time since the simulator started (scaled), ticks
  SimTicks wall_ticks = 0;    ///< wall-clock time since the simulator started, ticks
  /// Device seconds since the simulator started.
  double device_s() const { return sim_seconds(device_ticks); }
  /// Wall-clock seconds since the simulator started.
  double wall_s() const { return sim_seconds(wall_ticks); }
  /// The time at `device_s` device seconds and `wall_s` wall seconds, each rounded to a tick.
  static SimTime at_seconds(double device_s, double wall_s) {
    return {sim_ticks(device_s), sim_ticks(wall_s)};
  }
};

/// Maps the steady clock to device time.
class SimClock {
 public:
  /// Starts the clock now; `time_scale` device seconds pass per wall second.
  explicit SimClock(double time_scale = 1.0)
      : start_(std::chrono::steady_clock::now()), time_scale_(time_scale) {}
  /// Device seconds per wall second.
  double time_scale() const { return time_scale_; }
  /// The current time.
  SimTime now() const { return at(std::chrono::steady_clock::now()); }
  /// The time at a steady-clock point.
  /// Device time is rounded up to a tick, so a timer set at wall_point(t) sees device time ≥ t.
  SimTime at(std::chrono::steady_clock::time_point point) const {
    const double wall_ns = static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(point - start_).count());
    const double ns_per_tick = 1e9 / static_cast<double>(kSimTicksPerS);
    return {static_cast<SimTicks>(std::ceil(wall_ns * time_scale_ / ns_per_tick)),
            static_cast<SimTicks>(std::floor(wall_ns / ns_per_tick))};
  }
  /// The steady-clock point at which device time reaches `device_s`.
  std::chrono::steady_clock::time_point wall_point(double device_s) const {
    return start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double>(device_s / time_scale_));
  }

 private:
  std::chrono::steady_clock::time_point start_;
  double time_scale_;
};

}  // namespace flexcast::sim
