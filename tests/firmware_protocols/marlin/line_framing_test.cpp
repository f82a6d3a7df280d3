// Marlin line framing and the firmware-side checks, with Marlin's exact error texts.
#include "firmware_protocols/marlin/line_framing.h"

#include <gtest/gtest.h>

namespace flexcast::marlin {
namespace {

TEST(ProtoLineFraming, ChecksumIsXorOfEveryByteBeforeStar) {
  // Known values (RepRap wiki example and printcore's M110 line).
  EXPECT_EQ(frame_line(3, "T0"), "N3 T0*57");
  EXPECT_EQ(frame_line(-1, "M110"), "N-1 M110*15");
  EXPECT_EQ(checksum("N3 T0"), 57);
}

TEST(ProtoLineFraming, StripsCommentsAndBlanks) {
  EXPECT_EQ(strip_comment("G1 X10 ; move\r\n"), "G1 X10");
  EXPECT_EQ(strip_comment("  ; only a comment"), "");
  EXPECT_EQ(strip_comment("M105"), "M105");
}

TEST(ProtoLineFraming, ParsesWhatItFrames) {
  const ReceivedLine r = parse_received_line(frame_line(42, "G1 X1.5 Y-2 F3000"));
  EXPECT_EQ(r.line_number.value(), 42);
  EXPECT_TRUE(r.checksum_ok);
  EXPECT_EQ(r.command, "G1 X1.5 Y-2 F3000");
  EXPECT_EQ(check_received_line(r, 41), LineCheck::kAccepted);
}

TEST(ProtoLineFraming, RefusesLikeMarlin) {
  EXPECT_EQ(check_received_line(parse_received_line(frame_line(43, "G1 X1")), 41),
            LineCheck::kWrongLineNumber);
  std::string corrupted = frame_line(42, "G1 X1");
  corrupted[4] = '2';
  EXPECT_EQ(check_received_line(parse_received_line(corrupted), 41), LineCheck::kChecksumMismatch);
  EXPECT_EQ(check_received_line(parse_received_line("N42 G1 X1"), 41), LineCheck::kNoChecksum);
  EXPECT_EQ(check_received_line(parse_received_line("G1 X1"), 41), LineCheck::kAccepted);
  EXPECT_EQ(line_error_text(LineCheck::kChecksumMismatch), "checksum mismatch, Last Line: ");
  EXPECT_EQ(line_error_text(LineCheck::kWrongLineNumber),
            "Line Number is not Last Line Number+1, Last Line: ");
  EXPECT_EQ(line_error_text(LineCheck::kNoChecksum), "No Checksum with line number, Last Line: ");
}

TEST(ProtoLineFraming, M110SetsTheLineNumberWithoutTheSequenceCheck) {
  const ReceivedLine printcore = parse_received_line("N-1 M110*15");
  EXPECT_TRUE(printcore.is_m110);
  EXPECT_EQ(printcore.line_number.value(), -1);
  EXPECT_EQ(check_received_line(printcore, 500), LineCheck::kAccepted);
  const ReceivedLine explicit_n = parse_received_line(frame_line(7, "M110 N100"));
  EXPECT_EQ(explicit_n.line_number.value(), 100);
  EXPECT_EQ(check_received_line(explicit_n, 3), LineCheck::kAccepted);
}

}  // namespace
}  // namespace flexcast::marlin
