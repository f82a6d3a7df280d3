#pragma once
// Emergency stop of every device at once: M112 to the printer (ahead of its queue), STOP to the
// dispenser and E-STOP to the tilt table (each ahead of its bus queue). All three are started
// before any completes, so one slow or dead device never delays the others.
//
//   emergency_stop_all ─┬─► printer.emergency_stop ──► done ─┐
//                       ├─► dispenser.stop ──────────► done ─┼─► all done ─► report
//                       └─► tilt.emergency_stop ─────► done ─┘

#include <functional>
#include <system_error>

#include "drivers/dispenser/dispenser.h"
#include "drivers/printer/printer.h"
#include "drivers/tilt/tilt_table.h"

namespace flexcast::drivers {

/// The devices to stop (null = not present).
struct EmergencyStopTargets {
  Printer* printer = nullptr;      ///< gets M112
  Dispenser* dispenser = nullptr;  ///< gets STOP
  TiltTable* tilt = nullptr;       ///< gets E-STOP
};

/// How one device's stop went.
struct EmergencyStopLeg {
  bool attempted = false;  ///< the device was given
  std::error_code error;   ///< empty when the stop was delivered
  double latency_ms = 0;   ///< from the call to the device's completion, ms
};

/// How the emergency stop went.
struct EmergencyStopReport {
  EmergencyStopLeg printer;    ///< M112 on the wire
  EmergencyStopLeg dispenser;  ///< STOP acknowledged by the dispenser
  EmergencyStopLeg tilt;       ///< E-STOP acknowledged by the tilt table
  double total_ms = 0;         ///< until the last completion, ms
  /// True when every attempted stop was delivered.
  bool all_delivered() const {
    return (!printer.attempted || !printer.error) && (!dispenser.attempted || !dispenser.error) &&
           (!tilt.attempted || !tilt.error);
  }
};

/// Stops every given device in parallel; `done` runs once all have completed.
void emergency_stop_all(const EmergencyStopTargets& targets,
                        std::function<void(const EmergencyStopReport&)> done);

}  // namespace flexcast::drivers
