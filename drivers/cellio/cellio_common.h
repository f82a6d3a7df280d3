#pragma once
// What cellio's commands share: their flags, the usage error, cellsim's endpoints, the clock, and
// running one device action to completion on an io_context. Internal to cellio.

#include <boost/asio/io_context.hpp>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <system_error>

#include "drivers/cellio/cellio.h"
#include "drivers/device.h"
#include "drivers/device_clock.h"
#include "drivers/modbus/modbus_bus.h"

namespace flexcast::drivers::cellio {

/// A bad command line or input file: the message goes to stderr as one line, exit 1.
struct UsageError {
  std::string message;  ///< what is wrong, naming the flag or the file
};

/// A device that cannot be reached before anything is sent (exit 2).
struct UnreachableError {
  std::string message;  ///< what cannot be reached and why
};

/// The flags every device command takes.
struct CommonFlags {
  std::string endpoints;            ///< cellsim's DIR/endpoints.json ("" = none)
  std::optional<double> timeout_s;  ///< printer: silence before a poke; Modbus: reply timeout, s
  int retries = 2;                  ///< Modbus retries of idempotent requests after a timeout
};

/// Where cellsim's devices are, from its endpoints.json.
struct CellsimEndpoints {
  std::string printer_port;  ///< the printer's pty link
  std::string dispenser;     ///< Modbus endpoint text of the dispenser
  int dispenser_slave = 1;   ///< its unit id
  std::string tilt;          ///< Modbus endpoint text of the tilt table
  int tilt_slave = 2;        ///< its unit id
};

/// Reads cellsim's endpoints.json; a bad file throws UsageError, a cellsim that is no longer
/// running throws UnreachableError ("cellsim N is not running").
CellsimEndpoints read_cellsim_endpoints(const std::string& path);

/// The devices' clock for this process: cellsim's time scale with --endpoints, else steady time.
const DeviceClock* cell_clock(const CommonFlags& flags);

/// The bus options for Modbus endpoint text `endpoint` (UsageError when it does not parse).
ModbusBusOptions bus_options(const CommonFlags& common, const std::string& endpoint);

/// cellio's exit code for a driver error.
int exit_code(std::error_code ec);

/// Prints "cellio: WHAT: MESSAGE" and returns the exit code of `ec`.
int fail(std::ostream& err, std::error_code ec, const std::string& what);

/// Runs `io` until `done` is true (polling devices keep it busy forever otherwise).
void run_until(boost::asio::io_context& io, const bool& done);

/// Starts one device action and runs `io` until its completion handler has been called.
std::error_code wait_for(boost::asio::io_context& io,
                         const std::function<void(CompletionHandler)>& start);

/// Reads "A:B" (e.g. 1:1, 100:45) into two positive parts, or throws UsageError.
std::pair<double, double> parse_ratio(const std::string& text);

}  // namespace flexcast::drivers::cellio
