#pragma once
// cellio's commands, one function per device, each taking its parsed flags (cellio.cpp builds
// them with CLI11). Results go to `out`, one-line errors and progress to `err`; each returns an
// exit code of CellioExit. Internal to cellio.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "drivers/cellio/cellio_common.h"

namespace flexcast::drivers::cellio {

/// `cellio ports`.
struct PortsFlags {
  bool json = false;      ///< print a JSON array
  std::string endpoints;  ///< also list the simulated cell's ports from this endpoints.json
};
/// Lists serial ports (and, with --endpoints, cellsim's ptys).
int run_ports(const PortsFlags& flags, std::ostream& out);

/// `cellio printer`.
struct PrinterFlags {
  CommonFlags common;                  ///< --endpoints, --timeout-s
  std::string port;                    ///< device path or usb:VID:PID[:SERIAL]
  int baud = 115200;                   ///< line rate, baud
  int window = 1;                      ///< lines in flight (1..4)
  std::optional<double> start_wait_s;  ///< wait for the boot banner (default 2; 0.1 with cellsim)
  std::string action;                  ///< "stream" or "send"
  std::string file;                    ///< stream: the G-code file
  std::vector<std::string> commands;   ///< send: the commands, in order
};
/// Streams a G-code file or sends commands, then restores the printer's auto-report (M155 S0).
int run_printer(const PrinterFlags& flags, std::ostream& out, std::ostream& err);

/// `cellio dispenser` and `cellio tilt`: where the Modbus device is.
struct ModbusFlags {
  CommonFlags common;        ///< --endpoints, --timeout-s, --retries
  std::string modbus;        ///< rtu:PORT[:BAUD[:8E1]] or tcp:HOST:PORT
  std::optional<int> slave;  ///< unit id (default: the device's, 1 or 2)
};

/// `cellio dispenser ACTION`.
struct DispenserFlags {
  ModbusFlags where;                ///< the device
  std::string action;               ///< status|shot|prime|purge|refill|clear|stop
  std::string part;                 ///< refill: A or B
  std::optional<double> volume_ml;  ///< shot, prime, purge, refill: volume, ml
  std::optional<long> shot_id;      ///< shot: id (default: the device's last + 1)
  std::string ratio;                ///< shot: A:B by volume ("" = the device's 1:1)
  double flow_ml_s = 10;            ///< shot: flow, ml/s
};
/// Runs one dispenser action.
int run_dispenser(const DispenserFlags& flags, std::ostream& out, std::ostream& err);

/// `cellio tilt ACTION`.
struct TiltFlags {
  ModbusFlags where;                  ///< the device
  std::string action;                 ///< status|home|move|rock|stop|clear
  std::optional<double> speed_deg_s;  ///< move speed, °/s
  double angle_deg = 0;               ///< move: target angle, °
  double amplitude_deg = 0;           ///< rock: amplitude, °
  double period_s = 0;                ///< rock: period, s
  int cycles = 0;                     ///< rock: cycles
};
/// Runs one tilt-table action.
int run_tilt(const TiltFlags& flags, std::ostream& out, std::ostream& err);

/// `cellio estop`.
struct EstopFlags {
  CommonFlags common;                  ///< --endpoints, --timeout-s, --retries
  std::string port;                    ///< printer port ("" = none)
  int baud = 115200;                   ///< printer line rate
  std::string dispenser;               ///< dispenser endpoint ("" = none)
  std::optional<int> dispenser_slave;  ///< its unit id
  std::string tilt;                    ///< tilt-table endpoint ("" = none)
  std::optional<int> tilt_slave;       ///< its unit id
  std::optional<double> start_wait_s;  ///< printer: wait for the boot banner after opening, s
};
/// Stops every device given at once: M112 and both Modbus stops.
int run_estop(const EstopFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace flexcast::drivers::cellio
