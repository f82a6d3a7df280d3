#pragma once
// What every device driver shares: the small return enum of synchronous calls, the error codes
// that asynchronous completions carry (error_code first, nothing thrown), and the events a
// device raises on its own (alarms, link loss, resets).
//
// Lifecycle of every device (CONVENTIONS.md "Hardware"):
//
//   unconfigured ──configure()──► inactive ──activate(h)──► active ──deactivate()──► inactive
//                      ▲ (options rejected: stays)      │ (link/peer lost: event, retries)
//                      └────────────────────────────────┘

#include <chrono>
#include <functional>
#include <string>
#include <system_error>

namespace flexcast::drivers {

/// Result of a synchronous driver call (ros2_control's return_type, a little wider).
enum class ReturnType {
  kOk,            ///< done, or accepted for asynchronous completion
  kError,         ///< failed; the device's events say why
  kInvalidState,  ///< not allowed in the device's current state (e.g. stream while inactive)
  kBadArgument,   ///< an argument is out of range
};

/// Error codes carried by asynchronous completions (category "flexcast.drivers").
enum class DriverError {
  kTimeout = 1,     ///< the device did not answer in time (after pokes or retries)
  kLinkLost,        ///< the port or socket closed (unplugged, peer killed)
  kNotConnected,    ///< the device is not activated or its link is down
  kOpenFailed,      ///< the port or endpoint could not be opened
  kWrongDevice,     ///< the peer answered but is not the expected device
  kDeviceAlarm,     ///< the device stopped with an alarm or fault
  kRejected,        ///< the device refused the request (Modbus exception, unknown command)
  kAborted,         ///< cancelled by the host (abort, emergency stop, deactivate)
  kBusy,            ///< another operation of the same kind is running
  kPrinterReset,    ///< the printer rebooted (`start`) in the middle of a job
  kPrinterHalted,   ///< the firmware halted (kill(), thermal runaway, M112)
  kProtocolError,   ///< the peer broke the protocol (e.g. resend outside the history)
  kBadArgument,     ///< a request argument is out of range
  kShortShot,       ///< a shot or purge ended before its volume (stopped); the result says how much
  kShotIdUsed,      ///< the shot id is below the device's last shot id (used by someone else)
  kQueueFull,       ///< the request queue is full (the device or bus cannot keep up)
  kNotEnoughResin,  ///< a reservoir holds less than the shot needs (refused before it starts)
  kPortInUse,       ///< the serial port is held by another process (exclusive open)
};

/// The error category of DriverError.
const std::error_category& driver_category();
/// Wraps a DriverError in a std::error_code.
std::error_code make_error_code(DriverError error);

/// What happened, for DeviceEvent.
enum class EventKind {
  kConnected,       ///< the device answered and is ready
  kLinkLost,        ///< the link closed or the device stopped answering
  kReconnected,     ///< the link came back after kLinkLost
  kTimeoutPoke,     ///< printer silent: poked with M105 (not yet an error)
  kPrinterReset,    ///< the printer rebooted
  kThermalRunaway,  ///< the printer reported thermal runaway (halted)
  kFirmwareError,   ///< an `Error:` line other than a resend request
  kHalted,          ///< the printer firmware halted (kill())
  kAlarm,           ///< a dispenser alarm bit was raised (message names it)
  kAlarmCleared,    ///< dispenser alarms went back to none
  kFault,           ///< a tilt-table drive fault
  kEmergencyStop,   ///< an emergency stop was sent
  kJobFinished,     ///< a print job completed
  kJobAborted,      ///< a print job stopped before its end (message says why)
  kWarning,         ///< a warning bit was raised (reservoir low); the device keeps working
  kWarningCleared,  ///< the warning bits went back to none
  kSilent,          ///< an idle device stopped answering its keep-alive poll
};

/// An event a device raises on its own.
struct DeviceEvent {
  std::string device;                          ///< "printer", "dispenser", "tilt"
  EventKind kind = EventKind::kConnected;      ///< what happened
  std::string message;                         ///< one line for people
  std::chrono::steady_clock::time_point time;  ///< when the driver saw it
};

/// Receives device events (called on the device's io_context thread).
using EventHandler = std::function<void(const DeviceEvent&)>;
/// Completion of an operation without a result value.
using CompletionHandler = std::function<void(std::error_code)>;

/// A readable name of an event kind ("link_lost").
const char* to_string(EventKind kind);

}  // namespace flexcast::drivers

template <>
struct std::is_error_code_enum<flexcast::drivers::DriverError> : std::true_type {};
