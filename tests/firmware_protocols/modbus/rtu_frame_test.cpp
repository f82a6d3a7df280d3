// Modbus RTU request framing: CRC-16 known values and request lengths by function code.
#include "firmware_protocols/modbus/rtu_frame.h"

#include <gtest/gtest.h>

#include <vector>

namespace flexcast::modbus {
namespace {

TEST(ProtoRtuFrame, CrcOfTheSpecificationExample) {
  // Read 10 holding registers from 0 at unit 1: 01 03 00 00 00 0A C5 CD.
  const std::vector<std::uint8_t> frame = {0x01, 0x03, 0x00, 0x00, 0x00, 0x0A, 0xC5, 0xCD};
  EXPECT_EQ(crc16(std::span(frame).first(6)), 0xCDC5);
  EXPECT_TRUE(crc_ok(frame));
  std::vector<std::uint8_t> broken = frame;
  broken[3] ^= 0x01;
  EXPECT_FALSE(crc_ok(broken));
}

TEST(ProtoRtuFrame, RequestLengthFromTheFunctionCode) {
  const std::vector<std::uint8_t> read = {0x01, 0x03};
  EXPECT_EQ(request_length(read).value(), 8u);
  const std::vector<std::uint8_t> write_head = {0x02, 0x10, 0x00, 0x10, 0x00, 0x02};
  EXPECT_FALSE(request_length(write_head).has_value());  // byte count not there yet
  const std::vector<std::uint8_t> write = {0x02, 0x10, 0x00, 0x10, 0x00, 0x02, 0x04};
  EXPECT_EQ(request_length(write).value(), 13u);
  const std::vector<std::uint8_t> other = {0x01, 0x2B};
  EXPECT_EQ(request_length(other).value(), 0u);
  EXPECT_FALSE(request_length(std::vector<std::uint8_t>{0x01}).has_value());
}

}  // namespace
}  // namespace flexcast::modbus
