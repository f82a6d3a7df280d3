// Register maps: packing, request checks, and the published CSV files match the constexpr tables.
#include "firmware_protocols/modbus/register_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "firmware_protocols/modbus/dispenser_registers.h"
#include "firmware_protocols/modbus/tilt_registers.h"

namespace flexcast::modbus {
namespace {

std::string read_text(const std::string& relative) {
  std::ifstream in(std::string(FLEXCAST_SOURCE_DIR) + "/" + relative);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ProtoRegisterMap, PacksHighWordFirst) {
  std::uint16_t words[2];
  encode(RegisterType::kU32, 0x12345678, words);
  EXPECT_EQ(words[0], 0x1234);
  EXPECT_EQ(words[1], 0x5678);
  EXPECT_EQ(decode(RegisterType::kU32, words), 0x12345678);
  encode(RegisterType::kI16, -4500, words);
  EXPECT_EQ(decode(RegisterType::kI16, words), -4500);
  encode(RegisterType::kI32, -7, words);
  EXPECT_EQ(decode(RegisterType::kI32, words), -7);
}

TEST(ProtoRegisterMap, TablesDoNotOverlapAndStayInRange) {
  for (RegisterTable table :
       {RegisterTable(dispenser::kRegisters), RegisterTable(tilt::kRegisters)}) {
    for (const RegisterSpec& a : table) {
      EXPECT_LE(a.min_raw, a.max_raw) << a.name;
      for (const RegisterSpec& b : table) {
        if (&a == &b) continue;
        const bool overlap = a.address < b.address + word_count(b.type) &&
                             b.address < a.address + word_count(a.type);
        EXPECT_FALSE(overlap) << a.name << " overlaps " << b.name;
      }
    }
  }
}

TEST(ProtoRegisterMap, ChecksRequestsLikeADevice) {
  const RegisterTable t = dispenser::kRegisters;
  EXPECT_EQ(check_read(t, dispenser::kDeviceType, 21), ExceptionCode::kNone);
  EXPECT_EQ(check_read(t, 21, 1), ExceptionCode::kIllegalDataAddress);  // gap
  EXPECT_EQ(check_read(t, 1000, 1), ExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(check_read(t, 0, 0), ExceptionCode::kIllegalDataValue);
  const std::uint16_t one = 1;
  EXPECT_EQ(check_write(t, dispenser::kState, {&one, 1}), ExceptionCode::kIllegalDataAddress);
  std::uint16_t volume[2];
  encode(RegisterType::kU32, 50, volume);  // below the 100 µL minimum
  EXPECT_EQ(check_write(t, dispenser::kShotVolumeUl, volume), ExceptionCode::kIllegalDataValue);
  encode(RegisterType::kU32, 25000, volume);
  EXPECT_EQ(check_write(t, dispenser::kShotVolumeUl, volume), ExceptionCode::kNone);
  EXPECT_EQ(check_write(t, dispenser::kShotVolumeUl, {volume, 1}),
            ExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(to_raw(*find_register(RegisterTable(tilt::kRegisters), "angle_cdeg"), 12.345), 1235);
}

TEST(ProtoRegisterMap, ScalesIntoTheUnitsTheDriversUse) {
  const RegisterTable d = dispenser::kRegisters;
  const RegisterSpec& volume = *find_register(d, dispenser::kShotVolumeUl);
  EXPECT_DOUBLE_EQ(value_in(volume, 25000, "mL"), 25.0);
  EXPECT_EQ(raw_from(volume, 25.0004, "mL"), 25000);
  EXPECT_DOUBLE_EQ(value_in(*find_register(d, dispenser::kPressureCbar), 812, "bar"), 8.12);
  EXPECT_EQ(raw_from(*find_register(d, dispenser::kFlowRateUlPerS), 12.5, "mL/s"), 12500);
  const RegisterSpec& period = *find_register(RegisterTable(tilt::kRegisters), "rock_period_ms");
  EXPECT_EQ(raw_from(period, 2.5, "s"), 2500);
  EXPECT_TRUE(std::isnan(value_in(volume, 1, "bar")));  // no such conversion
  EXPECT_FALSE(in_range(volume, raw_from(volume, 1, "bar")));
  // The refill registers and commands exist, with the capacity readable.
  EXPECT_NE(find_register(d, "reservoir_capacity_ul"), nullptr);
  EXPECT_NE(find_register(d, "refill_volume_ul"), nullptr);
}

TEST(ProtoRegisterMap, PublishedCsvMatchesTheTables) {
  EXPECT_EQ(read_text("firmware_protocols/modbus/dispenser.csv"), to_csv(dispenser::kRegisters));
  EXPECT_EQ(read_text("firmware_protocols/modbus/tilt_table.csv"), to_csv(tilt::kRegisters));
}

TEST(ProtoRegisterMap, PublishedMarkdownHoldsTheTables) {
  const std::string page = read_text("firmware_protocols/modbus/README.md");
  EXPECT_NE(page.find(to_markdown_table(dispenser::kRegisters)), std::string::npos)
      << "regenerate with: register_tables dispenser --markdown";
  EXPECT_NE(page.find(to_markdown_table(tilt::kRegisters)), std::string::npos)
      << "regenerate with: register_tables tilt_table --markdown";
}

}  // namespace
}  // namespace flexcast::modbus
