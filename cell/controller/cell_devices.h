#pragma once
// The cell's three devices built from the configuration, all on one io_context: one ModbusBus per
// distinct Modbus line (the dispenser and the tilt table share one when their lines are equal,
// as on real RS-485), the Marlin printer on its serial port.

#include <boost/asio/io_context.hpp>
#include <memory>
#include <string>
#include <vector>

#include "cell/config/cell_config.h"
#include "drivers/device_clock.h"
#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/printer/marlin_host.h"
#include "drivers/tilt/modbus_tilt_table.h"

namespace flexcast::cell {

/// The drivers of one cell, all on one device clock (wall time × the config's time_scale).
class CellDevices {
 public:
  /// Builds (does not open) the drivers of `config` on `io`.
  CellDevices(boost::asio::io_context& io, const CellConfig& config);
  ~CellDevices();
  CellDevices(const CellDevices&) = delete;
  CellDevices& operator=(const CellDevices&) = delete;
  /// Configures every driver; "" or what is wrong.
  std::string configure();
  /// Stops polling and closes every link.
  void deactivate();
  /// The printer.
  drivers::Printer& printer() { return *printer_; }
  /// The dispenser.
  drivers::Dispenser& dispenser() { return *dispenser_; }
  /// The tilt table.
  drivers::TiltTable& tilt() { return *tilt_; }
  /// The Modbus buses (one or two).
  const std::vector<std::unique_ptr<drivers::ModbusBus>>& buses() const { return buses_; }

 private:
  drivers::ModbusBus& bus_for(boost::asio::io_context& io, const std::string& line,
                              const ModbusConfig& timing);
  drivers::DeviceClock clock_;  // device time (wall × time_scale) for every driver
  std::vector<std::string> lines_;
  std::vector<std::unique_ptr<drivers::ModbusBus>> buses_;
  std::unique_ptr<drivers::MarlinHost> printer_;
  std::unique_ptr<drivers::ModbusDispenser> dispenser_;
  std::unique_ptr<drivers::ModbusTiltTable> tilt_;
};

/// Fills the printer port, Modbus lines, slaves and time scale from cellsim's endpoints.json;
/// "" or what is wrong.
std::string apply_endpoints(const std::string& endpoints_path, CellConfig& config);

}  // namespace flexcast::cell
