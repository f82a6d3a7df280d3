#pragma once
// The two-component resin dispenser as the cell sees it. ModbusDispenser (modbus_dispenser.h)
// implements it on a ModbusBus; the cell never knows whether the slave is real or cellsim's.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "drivers/device.h"

namespace flexcast::drivers {

/// What the dispenser is doing.
enum class DispenserState {
  kOffline,  ///< not activated, or not answering
  kIdle,     ///< ready for a shot
  kPriming,  ///< building pressure before dosing
  kDosing,   ///< pumping a shot
  kPurging,  ///< pushing resin through the mixer (purge or prime)
  kAlarm,    ///< stopped by an alarm; clear_alarms() once the cause is gone
};

/// Snapshot of the dispenser (read()).
struct DispenserStatus {
  DispenserState state = DispenserState::kOffline;  ///< what it is doing
  std::uint16_t alarm_bits = 0;                     ///< raw alarm bits (dispenser_registers.h)
  std::vector<std::string> alarms;                  ///< names of the raised stopping alarms
  std::uint32_t last_shot_id = 0;                   ///< id of the last executed shot
  std::uint32_t shot_counter = 0;                   ///< shots executed since manufacture
  double total_a_ml = 0;                            ///< component A dispensed in total, mL
  double total_b_ml = 0;                            ///< component B dispensed in total, mL
  double reservoir_a_ml = 0;                        ///< component A left, mL
  double reservoir_b_ml = 0;                        ///< component B left, mL
  double pressure_bar = 0;                          ///< mix-head pressure, bar
  double shot_dispensed_ml = 0;                     ///< A+B of the running or last shot, mL
  std::vector<std::string> warnings;                ///< names of the raised warnings (low level)
  double reservoir_capacity_ml = 0;                 ///< capacity of each reservoir, mL
  std::chrono::steady_clock::time_point time;       ///< when the device was read (driver clock)
};

/// A component of the resin.
enum class ResinPart {
  kA,  ///< part A (resin)
  kB,  ///< part B (hardener)
};

/// One shot to pour.
struct ShotRequest {
  std::uint32_t shot_id = 0;  ///< host-chosen id, above every id used before on this device
  double volume_ml = 0;       ///< A+B volume, mL
  double ratio_a = 1;         ///< parts of A by volume
  double ratio_b = 1;         ///< parts of B by volume
  double flow_ml_per_s = 10;  ///< A+B flow rate, mL/s
};

/// How a shot ended.
struct ShotResult {
  std::uint32_t shot_id = 0;      ///< the id
  double dispensed_ml = 0;        ///< A+B the device reports for the shot, mL
  bool already_executed = false;  ///< the id had run before this call: nothing was poured now
  int start_attempts = 0;         ///< start commands written (more than 1 after lost replies)
  int readbacks = 0;              ///< read-backs of last_shot_id after a lost reply
  double requested_ml = 0;        ///< A+B asked for, mL
  std::uint32_t device_last_shot_id = 0;  ///< the device's last_shot_id as last read
  DispenserState device_state = DispenserState::kOffline;  ///< device state at the end
  std::vector<std::string> alarms;                         ///< the alarms that ended the shot
  std::string message;                                     ///< on error: what happened, for people
};

/// Completion of a shot.
using ShotHandler = std::function<void(std::error_code, const ShotResult&)>;
/// Completion of a status refresh.
using DispenserStatusHandler = std::function<void(std::error_code, const DispenserStatus&)>;

/// A meter-mix resin dispenser.
class Dispenser {
 public:
  virtual ~Dispenser() = default;
  /// Checks the options (kBadArgument when they cannot work).
  virtual ReturnType configure() = 0;
  /// Checks the device identity, arms its watchdog, starts keep-alive polling.
  virtual void activate(CompletionHandler done) = 0;
  /// Disarms the watchdog and stops polling.
  virtual void deactivate() = 0;
  /// Pours one shot exactly once (see ModbusDispenser for the retry rule).
  virtual void shot(const ShotRequest& request, ShotHandler done) = 0;
  /// Fills the static mixer with `volume_ml` before the first shot (a purge of that volume).
  virtual void prime(double volume_ml, CompletionHandler done) = 0;
  /// Pushes `volume_ml` through the mixer to clear cured resin.
  virtual void purge(double volume_ml, CompletionHandler done) = 0;
  /// Clears latched alarms (kDeviceAlarm while the cause is still there).
  virtual void clear_alarms(CompletionHandler done) = 0;
  /// Stops any shot or purge now (ahead of queued requests).
  virtual void stop(CompletionHandler done) = 0;
  /// Reads the state, levels and counters from the device.
  virtual void refresh(DispenserStatusHandler done) = 0;
  /// The last polled state.
  virtual DispenserStatus read() const = 0;
  /// Receives alarms (raised and cleared) and link events.
  virtual void set_event_handler(EventHandler handler) = 0;
  /// Adds `volume_ml` to a reservoir, never above its capacity (kRejected by a dispenser that
  /// cannot refill, kBadArgument when it would overflow).
  virtual void refill(ResinPart part, double volume_ml, CompletionHandler done) {
    (void)part;
    (void)volume_ml;
    if (done) done(DriverError::kRejected);
  }
  /// The shot that the communication watchdog cut short while no host was connected, as found
  /// (and cleared) by activate(); nullopt when there was none.
  virtual std::optional<ShotResult> interrupted_shot() const { return std::nullopt; }
};

/// "A" or "B".
const char* to_string(ResinPart part);

/// A readable name of a dispenser state ("dosing").
const char* to_string(DispenserState state);

}  // namespace flexcast::drivers
