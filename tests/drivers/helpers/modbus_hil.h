#pragma once
// Helpers of the Modbus tests: bus options for a loaded two-core machine, the simulator's CSV
// logs (dispenser_shots.csv, tilt_moves.csv) read back as rows, and the fixture of a device
// test against one cellsim (ModbusDeviceHilTest).

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/device.h"
#include "drivers/modbus/modbus_bus.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"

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

/// A bus to a Modbus TCP `port` on this machine that reconnects every 50 ms, waiting
/// `response_timeout_s` for a reply and repeating a timed-out request `retries` times.
inline ModbusBusOptions tcp_bus_options(int port, double response_timeout_s, int retries) {
  ModbusBusOptions options;
  options.endpoint.kind = ModbusEndpoint::Kind::kTcp;
  options.endpoint.port = port;
  options.response_timeout_s = response_timeout_s;
  options.retries = retries;
  options.reconnect_interval_s = 0.05;
  return options;
}

/// A bus to cellsim's Modbus TCP `port`: short enough timeouts that lost replies cost little,
/// long enough for a reply on two loaded cores.
inline ModbusBusOptions hil_bus_options(int port) {
  return tcp_bus_options(port, 0.15, 3);
}

/// A Modbus device driver against one cellsim: the simulator, the io_context the driver runs
/// on, and the events it raised (push them from the driver's event handler).
class ModbusDeviceHilTest : public ::testing::Test {
 protected:
  /// Starts cellsim with `args`; fails the test when it does not start.
  void start_sim(std::vector<std::string> args) {
    ASSERT_TRUE(sim_.start(args)) << sim_.stderr_text();
  }
  /// The bus options of hil_bus_options() for cellsim's TCP `port`.
  ModbusBusOptions bus_options(int port) { return hil_bus_options(port); }
  /// A started bus with `options` that lives until the test ends (after the test's drivers).
  ModbusBus& start_bus(const ModbusBusOptions& options) {
    buses_.push_back(std::make_unique<ModbusBus>(io_, options));
    buses_.back()->start();
    return *buses_.back();
  }
  /// start_bus() with the bus options of hil_bus_options() for cellsim's TCP `port`.
  ModbusBus& start_bus(int port) { return start_bus(bus_options(port)); }
  /// Records the events `driver` raises in events_, then activates it; the completion's error.
  template <class Driver>
  std::error_code activate(Driver& driver) {
    driver.set_event_handler([this](const DeviceEvent& e) { events_.push_back(e); });
    return wait([&](CompletionHandler h) { driver.activate(h); });
  }
  /// Runs `start` and waits up to `limit` for its completion, which must come.
  std::error_code wait(const std::function<void(CompletionHandler)>& start,
                       std::chrono::milliseconds limit = std::chrono::seconds(10)) {
    const std::error_code result = complete(io_, start, limit);
    EXPECT_NE(result, std::make_error_code(std::errc::timed_out)) << "no completion";
    return result;
  }
  /// True when an event of `kind` whose message contains `text` was raised.
  bool saw(EventKind kind, const std::string& text = "") const {
    return std::any_of(events_.begin(), events_.end(), [&](const DeviceEvent& e) {
      return e.kind == kind && e.message.find(text) != std::string::npos;
    });
  }

  boost::asio::io_context io_;
  CellsimProcess sim_;
  std::vector<DeviceEvent> events_;
  std::vector<std::unique_ptr<ModbusBus>> buses_;  ///< of start_bus(), destroyed before io_
};

}  // namespace flexcast::drivers::testing
