// Host-side resend bookkeeping: no line lost or sent twice for one error.
#include "firmware_protocols/marlin/send_window.h"

#include <gtest/gtest.h>

#include "firmware_protocols/marlin/line_framing.h"

namespace flexcast::marlin {
namespace {

TEST(ProtoSendWindow, PingPongNumbersAndAcknowledges) {
  SendWindow window;
  EXPECT_EQ(window.reset(), frame_line(0, "M110 N0") + "\n");
  EXPECT_FALSE(window.can_send());
  EXPECT_EQ(window.on_ok(), OkEffect::kAcknowledged);
  EXPECT_EQ(window.push("G28"), frame_line(1, "G28") + "\n");
  EXPECT_FALSE(window.can_send());
  EXPECT_EQ(window.on_ok(), OkEffect::kAcknowledged);
  EXPECT_TRUE(window.can_send());
  EXPECT_EQ(window.on_ok(), OkEffect::kUnsolicited);
}

TEST(ProtoSendWindow, ResendRepeatsTheLineAndSwallowsTheErrorOk) {
  SendWindow window;
  window.push("G1 X1");
  window.on_ok();
  const std::string line2 = window.push("G1 X2");
  // Marlin: Error:checksum mismatch, Last Line: 1 / Resend: 2 / ok
  const ResendResult r = window.on_resend(2);
  ASSERT_EQ(r.action, ResendResult::Action::kResend);
  ASSERT_EQ(r.lines.size(), 1u);
  EXPECT_EQ(r.lines[0], line2);
  EXPECT_EQ(window.on_ok(), OkEffect::kAfterResend);
  EXPECT_EQ(window.in_flight(), 1u);
  EXPECT_EQ(window.on_ok(), OkEffect::kAcknowledged);
  EXPECT_EQ(window.in_flight(), 0u);
  EXPECT_EQ(window.next_line_number(), 3);
}

TEST(ProtoSendWindow, DuplicateResendsFromLinesAlreadyOnTheWireAreIgnored) {
  SendWindow window({.max_in_flight = 3, .history_lines = 8});
  window.push("G1 X1");
  window.push("G1 X2");
  window.push("G1 X3");
  // Line 1 corrupted: Resend 1; lines 2 and 3 then arrive out of sequence, each Resend 1 again.
  const ResendResult first = window.on_resend(1);
  ASSERT_EQ(first.action, ResendResult::Action::kResend);
  EXPECT_EQ(first.lines.size(), 3u);
  EXPECT_EQ(window.on_resend(1).action, ResendResult::Action::kIgnored);
  EXPECT_EQ(window.on_resend(1).action, ResendResult::Action::kIgnored);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(window.on_ok(), OkEffect::kAfterResend);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(window.on_ok(), OkEffect::kAcknowledged);
  EXPECT_EQ(window.in_flight(), 0u);
}

TEST(ProtoSendWindow, ResendOutsideTheHistoryAsksForAReset) {
  SendWindow window({.max_in_flight = 1, .history_lines = 2});
  for (int i = 0; i < 6; ++i) {
    window.push("G1 X" + std::to_string(i));
    window.on_ok();
  }
  EXPECT_EQ(window.on_resend(1).action, ResendResult::Action::kOutOfWindow);
  EXPECT_EQ(window.on_resend(99).action, ResendResult::Action::kOutOfWindow);
}

}  // namespace
}  // namespace flexcast::marlin
