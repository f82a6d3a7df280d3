#pragma once
// cellio: the device console for integrators commissioning real hardware (what pronsole and
// mbpoll are today), built only on the driver interfaces. Usage, exit codes and messages:
// `cellio --help` and drivers/README.md.

#include <ostream>

namespace flexcast::drivers {

/// Exit codes of cellio.
enum CellioExit : int {
  kCellioOk = 0,            ///< the command did what it was asked
  kCellioUsage = 1,         ///< bad command line (unknown command or option, bad number)
  kCellioUnreachable = 2,   ///< the port or endpoint cannot be opened or connected
  kCellioNoAnswer = 3,      ///< the device does not answer, or is not the expected device
  kCellioDeviceFailed = 4,  ///< the device refused or failed (alarm, fault, halt, reset, abort)
};

/// Runs cellio with its command line; results on `out`, one-line errors and progress on `err`.
int run_cellio(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace flexcast::drivers
