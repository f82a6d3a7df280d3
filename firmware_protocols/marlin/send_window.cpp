#include "firmware_protocols/marlin/send_window.h"

#include <algorithm>

#include "firmware_protocols/marlin/line_framing.h"

namespace flexcast::marlin {

SendWindow::SendWindow(const SendWindowOptions& options) : options_(options) {
  if (options_.max_in_flight == 0) options_.max_in_flight = 1;
}

std::string SendWindow::push(std::string_view command) {
  const long number = next_number_++;
  std::string framed = frame_line(number, command) + "\n";
  history_.push_back({number, framed});
  while (history_.size() > options_.history_lines + options_.max_in_flight) history_.pop_front();
  ++in_flight_;
  return framed;
}

OkEffect SendWindow::on_ok() {
  if (oks_to_swallow_ > 0) {
    --oks_to_swallow_;
    return OkEffect::kAfterResend;
  }
  if (in_flight_ == 0) return OkEffect::kUnsolicited;
  --in_flight_;
  // Progress since the last resend: later duplicates can no longer come from old lines.
  if (in_flight_ == 0) duplicate_budget_ = 0;
  return OkEffect::kAcknowledged;
}

ResendResult SendWindow::on_resend(long line_number) {
  ResendResult result;
  ++oks_to_swallow_;  // Marlin sends exactly one `ok` after every Resend line
  if (line_number == last_resend_from_ && duplicate_budget_ > 0) {
    --duplicate_budget_;
    result.action = ResendResult::Action::kIgnored;
    return result;
  }
  if (history_.empty() || line_number < history_.front().number || line_number >= next_number_) {
    result.action = ResendResult::Action::kOutOfWindow;
    return result;
  }
  // Lines n..last were flushed or refused; the ones before n were accepted by the firmware.
  const std::size_t resent = static_cast<std::size_t>(next_number_ - line_number);
  const std::size_t accepted_in_flight = in_flight_ > resent ? in_flight_ - resent : 0;
  // Every resent line that was on the wire after the refused one may report the same error.
  duplicate_budget_ = resent > 0 ? std::min(resent, in_flight_) - 1 : 0;
  last_resend_from_ = line_number;
  in_flight_ = accepted_in_flight + resent;
  for (const Sent& sent : history_) {
    if (sent.number >= line_number) result.lines.push_back(sent.framed);
  }
  return result;
}

std::string SendWindow::reset() {
  history_.clear();
  in_flight_ = 1;
  oks_to_swallow_ = 0;
  last_resend_from_ = -1;
  duplicate_budget_ = 0;
  std::string framed = frame_line(0, "M110 N0") + "\n";
  history_.push_back({0, framed});
  next_number_ = 1;
  return framed;
}

}  // namespace flexcast::marlin
