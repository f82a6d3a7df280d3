#pragma once
// The fixture of the dispenser's hardware-in-the-loop tests against one cellsim: the options of
// a dispenser at cellsim's unit, shots started or poured through the driver and waited for, the
// status read now, and the result column of the simulator's shot log (dispenser_shots.csv).

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "drivers/dispenser/modbus_dispenser.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/modbus_hil.h"

namespace flexcast::drivers::testing {

/// A shot's completion as a test sees it.
struct ShotOutcome {
  bool done = false;   ///< the completion came
  std::error_code ec;  ///< its error
  ShotResult result;   ///< its result
};

/// ModbusDeviceHilTest with the dispenser's shots and logs.
class DispenserHilTest : public ModbusDeviceHilTest {
 protected:
  /// A dispenser at cellsim's dispenser unit, polled every `poll_interval_s` (s).
  ModbusDispenserOptions dispenser_options(double poll_interval_s = 0.05) const {
    ModbusDispenserOptions options;
    options.slave_id = sim_.dispenser_unit;
    options.poll_interval_s = poll_interval_s;
    return options;
  }
  /// Starts `shot` on `dispenser`; the outcome fills in when its completion comes.
  std::shared_ptr<ShotOutcome> start_shot(ModbusDispenser& dispenser, const ShotRequest& shot) {
    auto outcome = std::make_shared<ShotOutcome>();
    dispenser.shot(shot, [outcome](std::error_code ec, const ShotResult& r) {
      outcome->ec = ec;
      outcome->result = r;
      outcome->done = true;
    });
    return outcome;
  }
  /// Pours `shot` and waits up to `limit` for its completion, which must come.
  ShotOutcome pour(ModbusDispenser& dispenser, const ShotRequest& shot,
                   std::chrono::milliseconds limit = std::chrono::seconds(20)) {
    auto outcome = start_shot(dispenser, shot);
    EXPECT_TRUE(run_until(
        io_, [&] { return outcome->done; }, limit))
        << "shot " << shot.shot_id << " never completed";
    return *outcome;
  }
  /// The dispenser's status read now (the read must answer within 2 s).
  void refresh(ModbusDispenser& dispenser, DispenserStatus& status) {
    bool refreshed = false;
    dispenser.refresh([&](std::error_code ec, const DispenserStatus& s) {
      EXPECT_FALSE(ec) << ec.message();
      status = s;
      refreshed = true;
    });
    ASSERT_TRUE(run_until(
        io_, [&] { return refreshed; }, std::chrono::seconds(2)));
  }
  /// The result column of the logged shots, in the order they ran.
  std::vector<std::string> shot_results() const {
    std::vector<std::string> results;
    for (const CsvRow& row : read_csv(sim_, "dispenser_shots.csv"))
      results.push_back(row.cells.at(5));
    return results;
  }
};

}  // namespace flexcast::drivers::testing
