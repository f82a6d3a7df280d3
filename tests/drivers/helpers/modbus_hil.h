#pragma once
// Helpers of the Modbus hardware-in-the-loop tests: bus options for a loaded two-core machine,
// and the simulator's CSV logs (dispenser_shots.csv, tilt_moves.csv) read back as rows.

#include <string>
#include <vector>

#include "helpers/cellsim_process.h"
#include "modbus/modbus_bus.h"

namespace flexcast::drivers::testing {

/// One row of a CSV log, as text cells.
struct CsvRow {
  std::vector<std::string> cells;  ///< the cells, in column order
  /// Cell `i` as a number.
  double number(std::size_t i) const { return std::stod(cells.at(i)); }
};

/// The rows of `name` in the simulator's state directory, without the header.
inline std::vector<CsvRow> read_csv(const CellsimProcess& sim, const std::string& name) {
  std::vector<CsvRow> rows;
  const auto lines = sim.log_lines(name);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    CsvRow row;
    std::string cell;
    for (char c : lines[i]) {
      if (c == ',') {
        row.cells.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    row.cells.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

/// A bus to cellsim's Modbus TCP `port`: short enough timeouts that lost replies cost little,
/// long enough for a reply on two loaded cores.
inline ModbusBusOptions hil_bus_options(int port) {
  ModbusBusOptions options;
  options.endpoint.kind = ModbusEndpoint::Kind::kTcp;
  options.endpoint.port = port;
  options.response_timeout_s = 0.15;
  options.retries = 3;
  options.reconnect_interval_s = 0.05;
  return options;
}

}  // namespace flexcast::drivers::testing
