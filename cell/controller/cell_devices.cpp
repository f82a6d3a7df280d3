#include "cell/controller/cell_devices.h"

#include <fstream>
#include <nlohmann/json.hpp>

namespace flexcast::cell {

CellDevices::CellDevices(boost::asio::io_context& io, const CellConfig& config)
    : clock_(config.time_scale) {
  drivers::MarlinHostOptions printer;
  printer.clock = &clock_;
  printer.serial.port = config.printer.port;
  printer.serial.baud = config.printer.baud;
  printer.response_timeout_s = config.printer.response_timeout_s;
  printer.start_wait_s = config.printer.start_wait_s;
  printer_ = std::make_unique<drivers::MarlinHost>(io, printer);
  drivers::ModbusDispenserOptions dispenser;
  dispenser.slave_id = config.dispenser.slave;
  dispenser.clock = &clock_;
  dispenser_ = std::make_unique<drivers::ModbusDispenser>(
      io, bus_for(io, config.dispenser_line(), config.modbus), dispenser);
  drivers::ModbusTiltTableOptions tilt;
  tilt.slave_id = config.tilt.slave;
  tilt.clock = &clock_;
  tilt_ = std::make_unique<drivers::ModbusTiltTable>(
      io, bus_for(io, config.tilt_line(), config.modbus), tilt);
}

CellDevices::~CellDevices() {
  deactivate();
}

drivers::ModbusBus& CellDevices::bus_for(boost::asio::io_context& io, const std::string& line,
                                         const ModbusConfig& timing) {
  for (std::size_t i = 0; i < lines_.size(); ++i)
    if (lines_[i] == line) return *buses_[i];
  drivers::ModbusBusOptions options;
  options.endpoint = drivers::parse_modbus_endpoint(line).endpoint;
  options.response_timeout_s = timing.response_timeout_s;
  options.retries = timing.retries;
  options.reconnect_interval_s = timing.reconnect_interval_s;
  lines_.push_back(line);
  buses_.push_back(std::make_unique<drivers::ModbusBus>(io, options));
  return *buses_.back();
}

std::string CellDevices::configure() {
  if (printer_->configure() != drivers::ReturnType::kOk)
    return "printer: " + printer_->read().last_error;
  if (dispenser_->configure() != drivers::ReturnType::kOk) return "dispenser: bad options";
  if (tilt_->configure() != drivers::ReturnType::kOk) return "tilt table: bad options";
  for (auto& bus : buses_) bus->start();
  return "";
}

void CellDevices::deactivate() {
  if (printer_) printer_->deactivate();
  if (dispenser_) dispenser_->deactivate();
  if (tilt_) tilt_->deactivate();
  for (auto& bus : buses_) bus->stop();
}

std::string apply_endpoints(const std::string& endpoints_path, CellConfig& config) {
  std::ifstream in(endpoints_path);
  if (!in) return endpoints_path + ": cannot read (is cellsim running on that state dir?)";
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("printer") || !j.contains("dispenser") ||
      !j.contains("tilt")) {
    return endpoints_path + ": not a cellsim endpoints.json";
  }
  auto tcp = [](const nlohmann::json& device) {
    return "tcp:" + device["tcp"].value("host", std::string("127.0.0.1")) + ":" +
           std::to_string(device["tcp"].value("port", 502));
  };
  config.printer.port = j["printer"].value("link", j["printer"].value("pty", std::string()));
  config.printer.baud = j["printer"].value("baud", 115200);
  config.printer.start_wait_s = 0.5;
  config.dispenser.line = tcp(j["dispenser"]);
  config.dispenser.slave = j["dispenser"].value("unit_id", 1);
  config.tilt.line = tcp(j["tilt"]);
  config.tilt.slave = j["tilt"].value("unit_id", 2);
  config.time_scale = j.value("time_scale", 1.0);
  return "";
}

}  // namespace flexcast::cell
