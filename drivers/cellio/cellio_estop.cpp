// cellio estop: M112 to the printer and a stop to both Modbus devices, at once.
#include <iomanip>
#include <memory>

#include "drivers/cellio/cellio_commands.h"
#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/emergency_stop.h"
#include "drivers/printer/marlin_host.h"
#include "drivers/tilt/modbus_tilt_table.h"

namespace flexcast::drivers::cellio {
namespace {

// The devices of one e-stop, opened from the flags (and cellsim's endpoints.json).
struct EstopDevices {
  std::unique_ptr<MarlinHost> printer;
  std::unique_ptr<ModbusBus> dispenser_bus, tilt_bus;
  std::unique_ptr<ModbusDispenser> dispenser;
  std::unique_ptr<ModbusTiltTable> tilt;
  EmergencyStopTargets targets;
};

int open_devices(boost::asio::io_context& io, const EstopFlags& flags, EstopDevices& devices,
                 std::ostream& err) {
  std::optional<CellsimEndpoints> sim;
  if (!flags.common.endpoints.empty()) sim = read_cellsim_endpoints(flags.common.endpoints);
  const std::string port = !flags.port.empty() ? flags.port : sim ? sim->printer_port : "";
  const std::string dispenser_ep = !flags.dispenser.empty() ? flags.dispenser
                                   : sim                    ? sim->dispenser
                                                            : "";
  const std::string tilt_ep = !flags.tilt.empty() ? flags.tilt : sim ? sim->tilt : "";
  if (port.empty() && dispenser_ep.empty() && tilt_ep.empty())
    throw UsageError{"estop needs --port P, --dispenser EP, --tilt EP or --endpoints FILE"};
  int code = kCellioOk;
  if (!port.empty()) {
    MarlinHostOptions options;
    options.serial.port = port;
    options.serial.baud = flags.baud;
    options.start_wait_s = flags.start_wait_s.value_or(options.start_wait_s);
    devices.printer = std::make_unique<MarlinHost>(io, options);
    // M112 goes to Marlin's emergency parser: no line-number sync needed, only an open port.
    devices.printer->activate([](std::error_code) {});
    if (devices.printer->read().state == PrinterState::kInactive) {
      err << "cellio: estop: printer: " << devices.printer->read().last_error << "\n";
      code = kCellioUnreachable;
      devices.printer.reset();
    } else {
      devices.targets.printer = devices.printer.get();
    }
  }
  if (!dispenser_ep.empty()) {
    devices.dispenser_bus =
        std::make_unique<ModbusBus>(io, bus_options(flags.common, dispenser_ep));
    devices.dispenser_bus->start();
    ModbusDispenserOptions options;
    options.slave_id = flags.dispenser_slave.value_or(sim ? sim->dispenser_slave : 1);
    devices.dispenser = std::make_unique<ModbusDispenser>(io, *devices.dispenser_bus, options);
    devices.targets.dispenser = devices.dispenser.get();
  }
  if (!tilt_ep.empty()) {
    // One RTU line carries both devices: one bus for both, as on real RS-485.
    const bool shared = devices.dispenser_bus && tilt_ep == dispenser_ep;
    if (!shared) {
      devices.tilt_bus = std::make_unique<ModbusBus>(io, bus_options(flags.common, tilt_ep));
      devices.tilt_bus->start();
    }
    ModbusTiltTableOptions options;
    options.slave_id = flags.tilt_slave.value_or(sim ? sim->tilt_slave : 2);
    devices.tilt = std::make_unique<ModbusTiltTable>(
        io, shared ? *devices.dispenser_bus : *devices.tilt_bus, options);
    devices.targets.tilt = devices.tilt.get();
  }
  return code;
}

}  // namespace

int run_estop(const EstopFlags& flags, std::ostream& out, std::ostream& err) {
  boost::asio::io_context io;
  EstopDevices devices;
  int code = open_devices(io, flags, devices, err);
  bool done = false;
  EmergencyStopReport report;
  emergency_stop_all(devices.targets, [&](const EmergencyStopReport& r) {
    report = r;
    done = true;
  });
  run_until(io, done);
  auto leg = [&](const char* name, const EmergencyStopLeg& l) {
    if (!l.attempted) return;
    if (l.error) {
      err << "cellio: estop: " << name << ": " << l.error.message() << "\n";
      code = std::max(code, exit_code(l.error));
    } else {
      out << name << ": stopped in " << std::fixed << std::setprecision(1) << l.latency_ms
          << " ms\n";
    }
  };
  leg("printer", report.printer);
  leg("dispenser", report.dispenser);
  leg("tilt", report.tilt);
  return code;
}

}  // namespace flexcast::drivers::cellio
