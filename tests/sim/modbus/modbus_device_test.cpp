// Both simulated Modbus devices take any request without crashing, and answer each with the
// exception its register table implies: the table's own verdict for a bad address, quantity or
// value, nothing for a good write to a setting, and a state-dependent refusal only from the
// command register.
#include "sim/modbus/modbus_device.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "firmware_protocols/modbus/dispenser_registers.h"
#include "firmware_protocols/modbus/tilt_registers.h"
#include "sim/modbus/resin_dispenser.h"
#include "sim/modbus/tilt_table.h"

namespace flexcast::sim {
namespace {

using modbus::ExceptionCode;

bool is_command_refusal(ExceptionCode code) {
  return code == ExceptionCode::kNone || code == ExceptionCode::kIllegalDataValue ||
         code == ExceptionCode::kServerDeviceFailure || code == ExceptionCode::kServerDeviceBusy;
}

// Random reads and writes; `command_address` is the register whose writes may be refused by state.
void fuzz(ModbusDevice& device, std::uint16_t command_address, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint16_t> words(130);
  int command_writes = 0, good_writes = 0;
  for (int i = 0; i < 20000; ++i) {
    const SimTime now = SimTime::at_seconds(0.01 * (i + 1), 0.01 * (i + 1));
    const auto address = static_cast<std::uint16_t>(rng() % 70);
    const auto count = static_cast<std::uint16_t>(rng() % 8);
    for (auto& w : words) w = static_cast<std::uint16_t>(rng() % 4 == 0 ? rng() : rng() % 200);
    if (rng() % 2) {
      const ExceptionCode code = device.read_registers(address, count, words.data(), now);
      ASSERT_EQ(code, modbus::check_read(device.table(), address, count))
          << "read of " << count << " at " << address;
      continue;
    }
    const std::span<const std::uint16_t> written(words.data(), count);
    const ExceptionCode code = device.write_registers(address, written, now);
    const ExceptionCode table_says = modbus::check_write(device.table(), address, written);
    if (table_says != ExceptionCode::kNone) {
      ASSERT_EQ(code, table_says) << "write of " << count << " at " << address;
    } else if (address <= command_address && command_address < address + count) {
      ++command_writes;
      ASSERT_TRUE(is_command_refusal(code))
          << "command write at " << address << " answered " << static_cast<int>(code);
    } else {
      ++good_writes;
      ASSERT_EQ(code, ExceptionCode::kNone) << "valid write of " << count << " at " << address;
    }
  }
  EXPECT_GT(command_writes, 10) << "the fuzz must reach the command register";
  EXPECT_GT(good_writes, 30) << "the fuzz must reach the settings";
}

TEST(SimModbusDevice, DispenserSurvivesRandomRequests) {
  ResinDispenser dispenser;
  fuzz(dispenser, modbus::dispenser::kCommand, 1);
}

TEST(SimModbusDevice, TiltTableSurvivesRandomRequests) {
  TiltTable tilt;
  fuzz(tilt, modbus::tilt::kCommand, 2);
}

}  // namespace
}  // namespace flexcast::sim
