#pragma once
// The three real drivers of a cell against one cellsim, each device on its own link (the
// printer's pty and two Modbus TCP ports), for the cross-device tests and the e-stop bench.
//
//   SimCell(io, sim, options) ─► buses started, nothing opened
//        └─ activate(io, limit) ─► printer, dispenser and tilt table activated together

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <memory>
#include <system_error>

#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/modbus/modbus_bus.h"
#include "drivers/printer/marlin_host.h"
#include "drivers/tilt/modbus_tilt_table.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"

namespace flexcast::drivers::testing {

/// The drivers' options; SimCell fills in where each device is (port, endpoint, slave id).
struct SimCellOptions {
  MarlinHostOptions printer;         ///< the printer host (serial.port: cellsim's pty)
  ModbusBusOptions bus;              ///< both buses (endpoint.port: the device's TCP port)
  ModbusDispenserOptions dispenser;  ///< the dispenser (slave_id: cellsim's dispenser unit)
  ModbusTiltTableOptions tilt;       ///< the tilt table (slave_id: cellsim's tilt unit)
};

/// The printer, the dispenser and the tilt table of `sim`, each on its own link.
class SimCell {
 public:
  /// The drivers of `sim`'s devices on `io`, with their buses started.
  SimCell(boost::asio::io_context& io, const CellsimProcess& sim, const SimCellOptions& options)
      : printer(io, at_port(options.printer, sim.printer_link)),
        dispenser_bus(io, at_port(options.bus, sim.dispenser_port)),
        tilt_bus(io, at_port(options.bus, sim.tilt_port)),
        dispenser(io, dispenser_bus, at_unit(options.dispenser, sim.dispenser_unit)),
        tilt(io, tilt_bus, at_unit(options.tilt, sim.tilt_unit)) {
    dispenser_bus.start();
    tilt_bus.start();
  }

  /// Activates the three drivers and runs `io` until all completed or `limit` passed; the first
  /// error, or std::errc::timed_out when one never completed.
  std::error_code activate(boost::asio::io_context& io, std::chrono::milliseconds limit) {
    struct Tally {
      int completed = 0;
      std::error_code first_error;
    };
    auto tally = std::make_shared<Tally>();  // outlives a timed-out wait
    auto count = [tally](std::error_code ec) {
      if (ec && !tally->first_error) tally->first_error = ec;
      ++tally->completed;
    };
    printer.activate(count);
    dispenser.activate(count);
    tilt.activate(count);
    if (!run_until(
            io, [&] { return tally->completed == 3; }, limit))
      return std::make_error_code(std::errc::timed_out);
    return tally->first_error;
  }

  MarlinHost printer;         ///< on cellsim's pty
  ModbusBus dispenser_bus;    ///< to the dispenser's TCP port
  ModbusBus tilt_bus;         ///< to the tilt table's TCP port
  ModbusDispenser dispenser;  ///< on dispenser_bus
  ModbusTiltTable tilt;       ///< on tilt_bus

 private:
  static MarlinHostOptions at_port(MarlinHostOptions options, const std::string& pty) {
    options.serial.port = pty;
    return options;
  }
  static ModbusBusOptions at_port(ModbusBusOptions options, int tcp_port) {
    options.endpoint.port = tcp_port;
    return options;
  }
  template <class DeviceOptions>
  static DeviceOptions at_unit(DeviceOptions options, int slave_id) {
    options.slave_id = slave_id;
    return options;
  }
};

}  // namespace flexcast::drivers::testing
