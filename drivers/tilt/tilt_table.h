#pragma once
// The tilt table that rocks filled molds, as the cell sees it. ModbusTiltTable
// (modbus_tilt_table.h) implements it on a ModbusBus.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <system_error>

#include "drivers/device.h"

namespace flexcast::drivers {

/// What the table is doing.
enum class TiltState {
  kOffline,   ///< not activated, or not answering
  kIdle,      ///< standing still
  kHoming,    ///< referencing its angle
  kMoving,    ///< moving to a target angle
  kRocking,   ///< running a rocking program
  kFault,     ///< drive fault latched; clear() then home()
  kEstopped,  ///< emergency stop latched; clear() then home()
};

/// Snapshot of the table (read()).
struct TiltStatus {
  TiltState state = TiltState::kOffline;       ///< what it is doing
  bool homed = false;                          ///< the angle is referenced
  double angle_deg = 0;                        ///< table angle, °
  double velocity_deg_per_s = 0;               ///< angular velocity, °/s
  int fault_code = 0;                          ///< last fault (1 = drive fault)
  std::uint32_t move_counter = 0;              ///< moves, rocks and homings completed
  int rock_cycles_done = 0;                    ///< cycles of the running or last rocking program
  std::chrono::steady_clock::time_point time;  ///< when the device was read (driver clock)
};

/// A rocking program around the current angle.
struct RockProgram {
  double amplitude_deg = 5;  ///< swing either side, °
  double period_s = 2;       ///< one full cycle, s
  int cycles = 10;           ///< cycles to run
};

/// Completion of a status refresh.
using TiltStatusHandler = std::function<void(std::error_code, const TiltStatus&)>;

/// A tilt table.
class TiltTable {
 public:
  virtual ~TiltTable() = default;
  /// Checks the options (kBadArgument when they cannot work).
  virtual ReturnType configure() = 0;
  /// Checks the device identity and starts polling.
  virtual void activate(CompletionHandler done) = 0;
  /// Stops polling.
  virtual void deactivate() = 0;
  /// References the angle; `done` when homed (kDeviceAlarm on a fault).
  virtual void home(CompletionHandler done) = 0;
  /// Moves to `angle_deg`; `done` when there (needs homed).
  virtual void move_to(double angle_deg, CompletionHandler done) = 0;
  /// Runs a rocking program; `done` when its cycles are complete.
  virtual void rock(const RockProgram& program, CompletionHandler done) = 0;
  /// Decelerates and stops; a running motion completes with kAborted.
  virtual void stop(CompletionHandler done) = 0;
  /// Stops at once and latches the e-stop (ahead of queued requests).
  virtual void emergency_stop(CompletionHandler done) = 0;
  /// Clears a fault or e-stop (the table must be homed again).
  virtual void clear(CompletionHandler done) = 0;
  /// Reads the state from the device.
  virtual void refresh(TiltStatusHandler done) = 0;
  /// The last polled state.
  virtual TiltStatus read() const = 0;
  /// Receives faults and link events.
  virtual void set_event_handler(EventHandler handler) = 0;
};

/// A readable name of a tilt state ("rocking").
const char* to_string(TiltState state);

}  // namespace flexcast::drivers
