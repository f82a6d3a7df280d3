#include "drivers/device.h"

namespace flexcast::drivers {
namespace {

class DriverCategory : public std::error_category {
 public:
  const char* name() const noexcept override { return "flexcast.drivers"; }
  std::string message(int value) const override {
    switch (static_cast<DriverError>(value)) {
      case DriverError::kTimeout:
        return "the device did not answer in time";
      case DriverError::kLinkLost:
        return "the link to the device was lost (unplugged or closed)";
      case DriverError::kNotConnected:
        return "the device is not connected";
      case DriverError::kOpenFailed:
        return "the port or endpoint could not be opened";
      case DriverError::kWrongDevice:
        return "the peer is not the expected device";
      case DriverError::kDeviceAlarm:
        return "the device stopped with an alarm or fault";
      case DriverError::kRejected:
        return "the device refused the request";
      case DriverError::kAborted:
        return "the operation was aborted";
      case DriverError::kBusy:
        return "another operation is running";
      case DriverError::kPrinterReset:
        return "the printer rebooted during the job";
      case DriverError::kPrinterHalted:
        return "the printer firmware halted";
      case DriverError::kProtocolError:
        return "the device broke the protocol";
      case DriverError::kBadArgument:
        return "an argument is out of range";
      case DriverError::kShortShot:
        return "the shot ended before its volume was dispensed";
      case DriverError::kShotIdUsed:
        return "the shot id was already used on this device";
      case DriverError::kQueueFull:
        return "the request queue is full";
      case DriverError::kNotEnoughResin:
        return "a reservoir holds less resin than the shot needs";
      case DriverError::kPortInUse:
        return "the port is in use by another process";
    }
    return "unknown driver error";
  }
};

}  // namespace

const std::error_category& driver_category() {
  static const DriverCategory category;
  return category;
}

std::error_code make_error_code(DriverError error) {
  return {static_cast<int>(error), driver_category()};
}

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kConnected:
      return "connected";
    case EventKind::kLinkLost:
      return "link_lost";
    case EventKind::kReconnected:
      return "reconnected";
    case EventKind::kTimeoutPoke:
      return "timeout_poke";
    case EventKind::kPrinterReset:
      return "printer_reset";
    case EventKind::kThermalRunaway:
      return "thermal_runaway";
    case EventKind::kFirmwareError:
      return "firmware_error";
    case EventKind::kHalted:
      return "halted";
    case EventKind::kAlarm:
      return "alarm";
    case EventKind::kAlarmCleared:
      return "alarm_cleared";
    case EventKind::kFault:
      return "fault";
    case EventKind::kEmergencyStop:
      return "emergency_stop";
    case EventKind::kJobFinished:
      return "job_finished";
    case EventKind::kJobAborted:
      return "job_aborted";
    case EventKind::kWarning:
      return "warning";
    case EventKind::kWarningCleared:
      return "warning_cleared";
    case EventKind::kSilent:
      return "silent";
  }
  return "unknown";
}

}  // namespace flexcast::drivers
