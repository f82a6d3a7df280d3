// cellio ports: the serial ports of this machine, and with --endpoints the simulated cell's.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "drivers/cellio/cellio_commands.h"
#include "drivers/serial/serial_ports.h"

namespace flexcast::drivers::cellio {
namespace {

std::string hex4(int value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%04x", value & 0xFFFF);
  return buffer;
}

nlohmann::json port_json(const SerialPortInfo& p) {
  nlohmann::json item = {
      {"path", p.path}, {"description", p.description}, {"transport", p.transport}};
  if (p.usb_vid >= 0) {
    item["usb_vid"] = hex4(p.usb_vid);
    item["usb_pid"] = hex4(p.usb_pid);
    item["serial"] = p.usb_serial;
    item["manufacturer"] = p.manufacturer;
    item["product"] = p.product;
  }
  return item;
}

void print_port(std::ostream& out, const SerialPortInfo& p) {
  out << p.path;
  if (p.usb_vid >= 0) {
    out << "  usb:" << hex4(p.usb_vid) << ":" << hex4(p.usb_pid);
    if (!p.usb_serial.empty()) out << ":" << p.usb_serial;
    if (!p.manufacturer.empty() || !p.product.empty())
      out << "  " << p.manufacturer << " " << p.product;
  } else {
    out << "  " << p.transport;
  }
  if (!p.description.empty()) out << "  (" << p.description << ")";
  out << "\n";
}

}  // namespace

int run_ports(const PortsFlags& flags, std::ostream& out) {
  std::vector<SerialPortInfo> ports = list_serial_ports();
  if (!flags.endpoints.empty()) {
    const CellsimEndpoints sim = read_cellsim_endpoints(flags.endpoints);
    SerialPortInfo printer;
    printer.path = sim.printer_port;
    printer.transport = "pty";
    printer.description = "cellsim printer (Marlin)";
    ports.push_back(printer);
  }
  if (flags.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const SerialPortInfo& p : ports) list.push_back(port_json(p));
    out << list.dump(2) << "\n";
    return kCellioOk;
  }
  if (ports.empty()) {
    out << "no serial ports found (pseudo-terminals such as cellsim's are listed only with "
           "--endpoints)\n";
    return kCellioOk;
  }
  for (const SerialPortInfo& p : ports) print_port(out, p);
  return kCellioOk;
}

}  // namespace flexcast::drivers::cellio
