#include "drivers/printer/marlin_host.h"

#include <algorithm>
#include <boost/asio/post.hpp>

#include "firmware_protocols/marlin/line_framing.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;

LinkCounters minus(const LinkCounters& a, const LinkCounters& b) {
  LinkCounters d;
  d.lines_sent = a.lines_sent - b.lines_sent;
  d.resend_requests = a.resend_requests - b.resend_requests;
  d.resends_ignored = a.resends_ignored - b.resends_ignored;
  d.lines_resent = a.lines_resent - b.lines_resent;
  d.timeouts = a.timeouts - b.timeouts;
  d.lost_oks = a.lost_oks - b.lost_oks;
  d.busy_seen = a.busy_seen - b.busy_seen;
  return d;
}

}  // namespace

const char* to_string(PrinterState state) {
  switch (state) {
    case PrinterState::kInactive:
      return "inactive";
    case PrinterState::kConnecting:
      return "connecting";
    case PrinterState::kIdle:
      return "idle";
    case PrinterState::kPrinting:
      return "printing";
    case PrinterState::kPaused:
      return "paused";
    case PrinterState::kHalted:
      return "halted";
    case PrinterState::kLinkLost:
      return "link_lost";
  }
  return "unknown";
}

MarlinHost::MarlinHost(boost::asio::io_context& io, const MarlinHostOptions& options)
    : io_(io),
      options_(options),
      link_(io),
      window_({std::max<std::size_t>(1, options.window_lines), options.history_lines}),
      silence_timer_(io),
      sync_timer_(io),
      idle_timer_(io) {}

MarlinHost::~MarlinHost() {
  *alive_ = false;
  silence_timer_.cancel();
  sync_timer_.cancel();
  idle_timer_.cancel();
  link_.close();
}

ReturnType MarlinHost::configure() {
  configured_ = false;
  const MarlinHostOptions& o = options_;
  if (o.serial.port.empty()) {
    last_error_ = "no printer port given";
  } else if (o.serial.baud <= 0) {
    last_error_ = "baud rate must be positive";
  } else if (o.window_lines < 1 || o.window_lines > marlin::kCommandQueueSlots) {
    last_error_ = "window_lines must be 1.." + std::to_string(marlin::kCommandQueueSlots) +
                  " (Marlin's command queue), got " + std::to_string(o.window_lines);
  } else if (!(o.response_timeout_s > 0) || !(o.sync_timeout_s > 0) || o.start_wait_s < 0) {
    last_error_ = "timeouts must be positive";
  } else if (o.max_pokes < 1 || o.sync_attempts < 1) {
    last_error_ = "max_pokes and sync_attempts must be at least 1";
  } else {
    configured_ = true;
    return ReturnType::kOk;
  }
  return ReturnType::kBadArgument;
}

void MarlinHost::activate(CompletionHandler done) {
  auto finish = [&](std::error_code ec) {
    boost::asio::post(io_, [done, ec] {
      if (done) done(ec);
    });
  };
  if (!configured_ && configure() != ReturnType::kOk) return finish(DriverError::kBadArgument);
  if (state_ != PrinterState::kInactive && state_ != PrinterState::kLinkLost &&
      state_ != PrinterState::kHalted) {
    return finish(DriverError::kBusy);
  }
  link_.close();
  if (const std::error_code ec = link_.open(options_.serial)) {
    last_error_ = link_.error_text();
    state_ = PrinterState::kInactive;
    return finish(ec);
  }
  splitter_ = marlin::LineSplitter();
  counters_ = {};
  unacked_.clear();
  user_queue_.clear();
  reply_lines_.clear();
  pokes_outstanding_ = 0;
  pokes_in_a_row_ = 0;
  credit_limit_ = options_.window_lines;
  stale_suspected_ = false;
  probe_sent_ = false;
  busy_while_connecting_ = false;
  state_ = PrinterState::kConnecting;
  activate_done_ = std::move(done);
  std::weak_ptr<bool> alive = alive_;
  link_.start_reading([this, alive](std::error_code ec, std::string_view bytes) {
    if (alive.expired()) return;
    on_bytes(ec, bytes);
  });
  sync_attempt_ = 0;
  // Opening a USB port resets most boards: give the firmware time to print `start`.
  sync_timer_.expires_after(seconds_duration(options_.start_wait_s));
  sync_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired() || state_ != PrinterState::kConnecting) return;
    send_sync_line();
  });
}

void MarlinHost::begin_sync() {
  state_ = PrinterState::kConnecting;
  sync_attempt_ = 0;
  sync_timer_.cancel();
  send_sync_line();
}

void MarlinHost::send_sync_line() {
  if (++sync_attempt_ > options_.sync_attempts) {
    last_error_ = "no answer from the printer on " + link_.path() + " at " +
                  std::to_string(options_.serial.baud) +
                  " baud (is it a Marlin printer, powered, and is the baud rate right?)";
    state_ = PrinterState::kInactive;
    link_.close();
    if (activate_done_) {
      boost::asio::post(io_, [done = std::move(activate_done_)] { done(DriverError::kTimeout); });
      activate_done_ = nullptr;
    }
    return;
  }
  unacked_.clear();
  reply_lines_.clear();
  pokes_outstanding_ = 0;
  const std::string framed = window_.reset();
  unacked_[0] = Sent{Origin::kSync, 0, nullptr};
  link_.write(framed);
  ++counters_.lines_sent;
  std::weak_ptr<bool> alive = alive_;
  arm_sync_timer();
}

// A printer that reports being busy (a previous host's M109, G28, ...) is alive: its silence is
// not a failed attempt, so the wait is extended instead of sending M110 again.
void MarlinHost::arm_sync_timer() {
  std::weak_ptr<bool> alive = alive_;
  sync_timer_.expires_after(seconds_duration(options_.sync_timeout_s));
  sync_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired() || state_ != PrinterState::kConnecting) return;
    // Marlin says busy every 2 s and reports heating every 1 s: a printer heard from within
    // 3 s is still working through an earlier command.
    if (busy_while_connecting_ && std::chrono::steady_clock::now() - last_busy_seen_ < 3s)
      return arm_sync_timer();
    busy_while_connecting_ = false;
    send_sync_line();
  });
}

// While connecting behind a busy printer, the oks of commands a previous host queued arrive
// before ours: the first ok sends an unnumbered M105, and only its `ok T:` (after our M110 in
// the firmware's FIFO) completes the synchronisation.
bool MarlinHost::on_connecting_ok(const marlin::Response& r) {
  if (!stale_suspected_) return false;
  if (!probe_sent_) {
    probe_sent_ = true;
    link_.write("M105\n");
    arm_sync_timer();
    return true;
  }
  if (!r.temperature) return true;  // stale, or our M110's own ok
  window_.on_ok();
  acknowledge_through(oldest_in_flight());
  return true;
}

void MarlinHost::sync_done() {
  sync_timer_.cancel();
  sync_attempt_ = 0;
  stale_suspected_ = probe_sent_ = busy_while_connecting_ = false;
  state_ = PrinterState::kIdle;
  if (options_.temperature_interval_s > 0) {
    user_queue_.push_front({"M155 S" + std::to_string(options_.temperature_interval_s), nullptr,
                            Origin::kHousekeeping});
  }
  if (activate_done_) {
    boost::asio::post(io_, [done = std::move(activate_done_)] { done({}); });
    activate_done_ = nullptr;
  }
  emit(EventKind::kConnected, "printer on " + link_.path() + " synchronised");
  schedule_idle_poll();
  pump();
}

// An idle printer is asked for its temperatures now and then: a silent one is found (by the
// usual pokes) before the next job needs it.
void MarlinHost::schedule_idle_poll() {
  if (!(options_.idle_poll_s > 0)) return;
  std::weak_ptr<bool> alive = alive_;
  idle_timer_.expires_after(seconds_duration(options_.idle_poll_s));
  idle_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired()) return;
    if (state_ != PrinterState::kIdle && state_ != PrinterState::kPrinting &&
        state_ != PrinterState::kPaused)
      return;
    if (state_ == PrinterState::kIdle && window_.in_flight() == 0 && user_queue_.empty()) {
      user_queue_.push_back({"M105", nullptr, Origin::kHousekeeping});
      pump();
    }
    schedule_idle_poll();
  });
}

void MarlinHost::deactivate() {
  finish_job(DriverError::kAborted);
  fail_pending(DriverError::kAborted);
  silence_timer_.cancel();
  sync_timer_.cancel();
  idle_timer_.cancel();
  link_.close();
  state_ = PrinterState::kInactive;
  if (activate_done_) {
    boost::asio::post(io_, [done = std::move(activate_done_)] { done(DriverError::kAborted); });
    activate_done_ = nullptr;
  }
}

ReturnType MarlinHost::stream(GcodeJob job, JobHandler done) {
  if (state_ != PrinterState::kIdle || job_) return ReturnType::kInvalidState;
  Job j;
  j.gcode = std::move(job);
  j.done = std::move(done);
  j.bytes_total = j.gcode.command_bytes();
  j.started = clock().now();
  j.link_at_start = counters_;
  job_ = std::move(j);
  paused_ = false;
  state_ = PrinterState::kPrinting;
  if (job_->gcode.commands.empty()) {
    finish_job({});
    return ReturnType::kOk;
  }
  report_progress(true);
  pump();
  return ReturnType::kOk;
}

ReturnType MarlinHost::send(std::string command, ReplyHandler done) {
  if (state_ != PrinterState::kIdle && state_ != PrinterState::kPrinting &&
      state_ != PrinterState::kPaused) {
    return ReturnType::kInvalidState;
  }
  std::string stripped = marlin::strip_comment(command);
  if (stripped.empty() || stripped.size() > marlin::kMaxCommandBytes - 16)
    return ReturnType::kBadArgument;
  user_queue_.push_back({std::move(stripped), std::move(done), Origin::kUser});
  pump();
  return ReturnType::kOk;
}

ReturnType MarlinHost::pause() {
  if (state_ != PrinterState::kPrinting) return ReturnType::kInvalidState;
  paused_ = true;
  state_ = PrinterState::kPaused;
  park_ = Park::kDraining;
  pump();  // parks at once when no job line is in flight
  return ReturnType::kOk;
}

ReturnType MarlinHost::resume() {
  if (state_ != PrinterState::kPaused) return ReturnType::kInvalidState;
  if (park_ == Park::kParking || park_ == Park::kParked) {
    for (const std::string& command : options_.unpark_commands)
      user_queue_.push_back({command, nullptr, Origin::kHousekeeping});
    for (std::string& command : job_->modes.restore_commands())
      user_queue_.push_back({std::move(command), nullptr, Origin::kHousekeeping});
  }
  park_ = Park::kNone;
  paused_ = false;
  state_ = PrinterState::kPrinting;
  pump();
  return ReturnType::kOk;
}

bool MarlinHost::job_lines_in_flight() const {
  return std::any_of(unacked_.begin(), unacked_.end(),
                     [](const auto& entry) { return entry.second.origin == Origin::kJob; });
}

// The park goes behind whatever the user queued; its M400's answer means the head is parked.
void MarlinHost::queue_park() {
  park_ = Park::kParking;
  std::weak_ptr<bool> alive = alive_;
  for (std::size_t i = 0; i < options_.park_commands.size(); ++i) {
    UserCommand command{options_.park_commands[i], nullptr, Origin::kHousekeeping, true};
    if (i + 1 == options_.park_commands.size()) {
      command.origin = Origin::kUser;
      command.reply = [this, alive](std::error_code ec, const std::vector<std::string>&) {
        if (!ec && !alive.expired() && park_ == Park::kParking) park_ = Park::kParked;
      };
    }
    user_queue_.push_back(std::move(command));
  }
  if (options_.park_commands.empty()) park_ = Park::kParked;
}

void MarlinHost::drop_queued_park() {
  std::erase_if(user_queue_, [](const UserCommand& command) { return command.park; });
  park_ = Park::kNone;
}

ReturnType MarlinHost::abort() {
  if (!job_) return ReturnType::kInvalidState;
  finish_job(DriverError::kAborted);
  make_safe();
  return ReturnType::kOk;
}

// After an abort: M108 ends a heating or user wait at once (emergency parser), then the heaters
// go off and the head is parked, queued ahead of anything the user sends next.
void MarlinHost::make_safe() {
  if (!link_.is_open()) return;
  link_.write_urgent("M108\n");
  for (auto it = options_.abort_commands.rbegin(); it != options_.abort_commands.rend(); ++it)
    user_queue_.push_front({*it, nullptr, Origin::kHousekeeping});
  pump();
}

void MarlinHost::emergency_stop(CompletionHandler done) {
  if (!link_.is_open()) {
    boost::asio::post(io_, [done] {
      if (done) done(DriverError::kNotConnected);
    });
    return;
  }
  link_.write_urgent("M112\n", std::move(done));
  state_ = PrinterState::kHalted;
  last_error_ = "emergency stop (M112) sent";
  silence_timer_.cancel();
  emit(EventKind::kEmergencyStop, "M112 sent");
  finish_job(DriverError::kAborted);
  fail_pending(DriverError::kAborted);
}

const DeviceClock& MarlinHost::clock() const {
  return options_.clock ? *options_.clock : DeviceClock::steady();
}

PrinterStatus MarlinHost::read() const {
  PrinterStatus status;
  status.time = clock().now();
  status.state = state_;
  status.temperatures = temperatures_;
  if (job_) status.job = progress();
  status.parked = park_ == Park::kParked;
  status.link = counters_;
  status.last_error = last_error_;
  return status;
}

void MarlinHost::on_bytes(std::error_code ec, std::string_view bytes) {
  if (ec) {
    link_lost(DriverError::kLinkLost,
              "the printer port " + link_.path() + " closed (unplugged or powered off)");
    return;
  }
  splitter_.push(bytes);
  std::weak_ptr<bool> alive = alive_;
  while (auto line = splitter_.next_line()) {
    on_line(*line);
    if (alive.expired() || state_ == PrinterState::kInactive || state_ == PrinterState::kLinkLost)
      return;
  }
}

void MarlinHost::on_line(const std::string& line) {
  const marlin::Response r = marlin::parse_response(line);
  if (r.temperature && r.temperature->has_hotend) {
    temperatures_.valid = true;
    temperatures_.hotend_c = r.temperature->hotend_c;
    temperatures_.hotend_target_c = r.temperature->hotend_target_c;
    if (r.temperature->has_bed) {
      temperatures_.bed_c = r.temperature->bed_c;
      temperatures_.bed_target_c = r.temperature->bed_target_c;
    }
  }
  switch (r.kind) {
    case marlin::ResponseKind::kOk:
      on_ok(r);
      break;
    case marlin::ResponseKind::kResend:
      on_resend(r);
      break;
    case marlin::ResponseKind::kBusy:
    case marlin::ResponseKind::kPausedForUser:
      ++counters_.busy_seen;
      note_busy();
      break;
    case marlin::ResponseKind::kError:
      on_error_line(r);
      break;
    case marlin::ResponseKind::kStart:
      on_start();
      break;
    case marlin::ResponseKind::kTemperature:
      // M109/M190 report while heating ("W:"); auto-reports come regardless and prove nothing.
      if (r.temperature && r.temperature->heating_wait) note_busy();
      break;
    case marlin::ResponseKind::kWait:
      break;
    case marlin::ResponseKind::kEcho:
    case marlin::ResponseKind::kUnknownCommand:
    case marlin::ResponseKind::kOther: {
      const auto oldest = unacked_.find(oldest_in_flight());
      if (oldest != unacked_.end() && oldest->second.origin == Origin::kUser)
        reply_lines_.push_back(line);
      break;
    }
  }
}

long MarlinHost::oldest_in_flight() const {
  return window_.next_line_number() - static_cast<long>(window_.in_flight());
}

void MarlinHost::on_ok(const marlin::Response& r) {
  if (state_ == PrinterState::kConnecting && on_connecting_ok(r)) return;
  if (r.temperature && pokes_outstanding_ > 0) {
    // The answer to our unnumbered M105 poke. If the line in flight when we poked is still in
    // flight, the firmware processed it (FIFO) and only its `ok` was lost.
    --pokes_outstanding_;
    pokes_in_a_row_ = 0;
    if (window_.in_flight() > 0 && oldest_in_flight() == poke_for_line_) {
      window_.on_ok();
      ++counters_.lost_oks;
      acknowledge_through(oldest_in_flight());
    }
    arm_silence_timer();
    pump();
    return;
  }
  pokes_in_a_row_ = 0;
  const auto oldest = unacked_.find(oldest_in_flight());
  if (oldest != unacked_.end() && oldest->second.origin == Origin::kUser) {
    reply_lines_.push_back(r.text.empty() ? "ok" : "ok " + r.text);
  }
  if (options_.window_lines > 1 && r.line_number) {
    const long first = oldest_in_flight();
    const long n = *r.line_number;
    if (window_.in_flight() > 0 && n >= first) {
      const long count = std::min<long>(n - first + 1, static_cast<long>(window_.in_flight()));
      for (long i = 0; i < count; ++i) window_.on_ok();
    }
  } else {
    window_.on_ok();
  }
  if (r.queue_free) credit_limit_ = window_.in_flight() + static_cast<std::size_t>(*r.queue_free);
  acknowledge_through(oldest_in_flight());
  if (state_ == PrinterState::kInactive || state_ == PrinterState::kLinkLost) return;
  arm_silence_timer();
  pump();
}

void MarlinHost::acknowledge_through(long oldest) {
  bool job_progress = false;
  while (!unacked_.empty() && unacked_.begin()->first < oldest) {
    Sent sent = std::move(unacked_.begin()->second);
    unacked_.erase(unacked_.begin());
    switch (sent.origin) {
      case Origin::kSync:
        if (state_ == PrinterState::kConnecting) sync_done();
        break;
      case Origin::kHousekeeping:
        break;
      case Origin::kUser:
        if (sent.reply) {
          boost::asio::post(io_, [reply = std::move(sent.reply), lines = std::move(reply_lines_)] {
            reply({}, lines);
          });
        }
        reply_lines_.clear();
        break;
      case Origin::kJob:
        if (job_ && sent.job_index == job_->gcode.commands.size()) {
          job_->drained = true;  // the M400 behind the job: every move is done
          job_progress = true;
        } else if (job_ && sent.job_index < job_->gcode.commands.size()) {
          const std::string& command = job_->gcode.commands[sent.job_index];
          job_->last_acked_index = sent.job_index;
          ++job_->lines_done;
          job_->bytes_done += command.size() + 1;
          if (auto left = m73_remaining_min(command)) job_->m73_left_min = left;
          job_progress = true;
        }
        break;
    }
  }
  if (job_progress && job_) {
    if (job_->lines_done >= job_->gcode.commands.size() &&
        job_->next_index >= job_->gcode.commands.size() &&
        (job_->drained || !options_.finish_with_m400)) {
      finish_job({});
    } else {
      report_progress(false);
    }
  }
}

void MarlinHost::on_resend(const marlin::Response& r) {
  if (!r.line_number) return;
  marlin::ResendResult result = window_.on_resend(*r.line_number);
  switch (result.action) {
    case marlin::ResendResult::Action::kResend:
      ++counters_.resend_requests;
      for (std::string& framed : result.lines) {
        link_.write(std::move(framed));
        ++counters_.lines_sent;
        ++counters_.lines_resent;
      }
      arm_silence_timer();
      break;
    case marlin::ResendResult::Action::kIgnored:
      ++counters_.resends_ignored;
      break;
    case marlin::ResendResult::Action::kOutOfWindow:
      if (state_ == PrinterState::kConnecting) break;  // left over from before our M110
      last_error_ = "the printer asked for line " + std::to_string(*r.line_number) +
                    ", outside the lines the host still has; line numbers re-synchronised";
      emit(EventKind::kFirmwareError, last_error_);
      finish_job(DriverError::kProtocolError);
      fail_pending(DriverError::kProtocolError);
      begin_sync();
      break;
  }
}

void MarlinHost::on_error_line(const marlin::Response& r) {
  using marlin::ErrorKind;
  if (r.error == ErrorKind::kChecksumMismatch || r.error == ErrorKind::kWrongLineNumber ||
      r.error == ErrorKind::kNoChecksum) {
    return;  // a Resend request follows
  }
  if (r.halts()) {
    const bool already = state_ == PrinterState::kHalted;
    // The first halting line names the cause (a thermal runaway); Marlin's "Printer halted.
    // kill() called!" follows it and must not hide it.
    if (!already) last_error_ = r.text;
    state_ = PrinterState::kHalted;
    silence_timer_.cancel();
    if (r.error == ErrorKind::kThermalRunaway || r.error == ErrorKind::kHeatingFailed ||
        r.error == ErrorKind::kMaxTemp || r.error == ErrorKind::kMinTemp) {
      emit(EventKind::kThermalRunaway, r.text);
    } else if (!already) {
      emit(EventKind::kHalted, r.text);
    }
    finish_job(DriverError::kPrinterHalted);
    fail_pending(DriverError::kPrinterHalted);
    return;
  }
  last_error_ = r.text;
  emit(EventKind::kFirmwareError, r.text);
  finish_job(DriverError::kDeviceAlarm);
}

void MarlinHost::on_start() {
  if (state_ == PrinterState::kConnecting) {
    // Booted (again): whatever we sent during the boot was dropped; synchronise now.
    sync_attempt_ = 0;
    sync_timer_.cancel();
    send_sync_line();
    return;
  }
  if (state_ == PrinterState::kInactive || state_ == PrinterState::kLinkLost) return;
  last_error_ = "the printer rebooted";
  emit(EventKind::kPrinterReset,
       job_ ? "the printer rebooted during " + job_->gcode.name : "the printer rebooted");
  finish_job(DriverError::kPrinterReset);
  fail_pending(DriverError::kPrinterReset);
  silence_timer_.cancel();
  begin_sync();
}

void MarlinHost::pump() {
  if (state_ != PrinterState::kIdle && state_ != PrinterState::kPrinting &&
      state_ != PrinterState::kPaused) {
    return;
  }
  if (park_ == Park::kDraining && state_ == PrinterState::kPaused && !job_lines_in_flight())
    queue_park();
  while (window_.can_send() && window_.in_flight() < credit_limit_) {
    if (!user_queue_.empty()) {
      UserCommand next = std::move(user_queue_.front());
      user_queue_.pop_front();
      send_numbered(next.command, Sent{next.origin, 0, std::move(next.reply)});
      continue;
    }
    if (job_ && state_ == PrinterState::kPrinting && !paused_ &&
        job_->next_index < job_->gcode.commands.size()) {
      const std::size_t index = job_->next_index++;
      job_->modes.note(job_->gcode.commands[index]);
      send_numbered(job_->gcode.commands[index], Sent{Origin::kJob, index, nullptr});
      continue;
    }
    if (job_ && state_ == PrinterState::kPrinting && options_.finish_with_m400 &&
        !job_->drain_sent && job_->lines_done >= job_->gcode.commands.size()) {
      // Every line is queued: M400 answers once the last move is done.
      job_->drain_sent = true;
      send_numbered("M400", Sent{Origin::kJob, job_->gcode.commands.size(), nullptr});
      continue;
    }
    break;
  }
}

void MarlinHost::send_numbered(const std::string& command, Sent sent) {
  const bool was_idle = window_.in_flight() == 0;
  const long number = window_.next_line_number();
  link_.write(window_.push(command));
  unacked_[number] = std::move(sent);
  ++counters_.lines_sent;
  if (was_idle) arm_silence_timer();
}

// "busy" or a heating wait: while connecting it hints at a session left running (a stale
// printer); once connected it proves the printer alive, so the silence timer starts again.
void MarlinHost::note_busy() {
  if (state_ == PrinterState::kConnecting) {
    stale_suspected_ = busy_while_connecting_ = true;
    last_busy_seen_ = std::chrono::steady_clock::now();
    return;
  }
  arm_silence_timer();
}

void MarlinHost::arm_silence_timer() {
  std::weak_ptr<bool> alive = alive_;
  silence_timer_.expires_after(seconds_duration(options_.response_timeout_s));
  silence_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired()) return;
    on_silence();
  });
}

void MarlinHost::on_silence() {
  if (state_ != PrinterState::kIdle && state_ != PrinterState::kPrinting &&
      state_ != PrinterState::kPaused) {
    return;
  }
  if (window_.in_flight() == 0 && pokes_outstanding_ == 0) return;
  if (pokes_in_a_row_ >= options_.max_pokes) {
    link_lost(DriverError::kTimeout, "the printer on " + link_.path() + " stopped answering (" +
                                         std::to_string(pokes_in_a_row_) +
                                         " M105 pokes unanswered)");
    return;
  }
  ++pokes_in_a_row_;
  ++pokes_outstanding_;
  ++counters_.timeouts;
  poke_for_line_ = oldest_in_flight();
  emit(EventKind::kTimeoutPoke,
       "no answer for line " + std::to_string(poke_for_line_) + ", poking with M105");
  link_.write("M105\n");
  arm_silence_timer();
}

void MarlinHost::finish_job(std::error_code ec) {
  if (!job_) return;
  report_progress(true);
  JobSummary summary;
  summary.progress = progress();
  summary.link = minus(counters_, job_->link_at_start);
  summary.duration_s = std::chrono::duration<double>(clock().now() - job_->started).count();
  summary.last_acknowledged_index = job_->last_acked_index;
  if (job_->last_acked_index)
    summary.last_acknowledged_command = job_->gcode.commands[*job_->last_acked_index];
  JobHandler done = std::move(job_->done);
  const std::string name = job_->gcode.name;
  job_.reset();
  paused_ = false;
  drop_queued_park();
  if (state_ == PrinterState::kPrinting || state_ == PrinterState::kPaused)
    state_ = PrinterState::kIdle;
  // Lines of the job still in flight are acknowledged later but count for nothing.
  for (auto& [number, sent] : unacked_) {
    if (sent.origin == Origin::kJob) sent.origin = Origin::kHousekeeping;
  }
  if (ec) {
    emit(EventKind::kJobAborted, name + ": " + ec.message());
  } else {
    emit(EventKind::kJobFinished,
         name + ": " + std::to_string(summary.progress.lines_done) + " lines");
  }
  if (done) boost::asio::post(io_, [done = std::move(done), ec, summary] { done(ec, summary); });
}

void MarlinHost::fail_pending(std::error_code ec) {
  for (auto& [number, sent] : unacked_) {
    if (sent.origin == Origin::kUser && sent.reply) {
      boost::asio::post(io_, [reply = std::move(sent.reply), ec] { reply(ec, {}); });
      sent.reply = nullptr;
    }
  }
  for (UserCommand& command : user_queue_) {
    if (command.reply)
      boost::asio::post(io_, [reply = std::move(command.reply), ec] { reply(ec, {}); });
  }
  user_queue_.clear();
  reply_lines_.clear();
}

void MarlinHost::link_lost(std::error_code ec, const std::string& why) {
  if (state_ == PrinterState::kInactive || state_ == PrinterState::kLinkLost) return;
  if (state_ == PrinterState::kIdle && ec == make_error_code(DriverError::kTimeout))
    emit(EventKind::kSilent, "the idle printer stopped answering: " + why);
  idle_timer_.cancel();
  last_error_ = why;
  state_ = PrinterState::kLinkLost;
  silence_timer_.cancel();
  sync_timer_.cancel();
  emit(EventKind::kLinkLost, why);
  finish_job(ec);
  fail_pending(ec);
  if (activate_done_) {
    boost::asio::post(io_, [done = std::move(activate_done_), ec] { done(ec); });
    activate_done_ = nullptr;
  }
  link_.close();
}

// Posted, never called inline: the handler runs after the state change the event reports, and
// a handler that calls back into the host (abort(), say) cannot change the outcome being reported.
void MarlinHost::emit(EventKind kind, std::string message) {
  if (!on_event_) return;
  std::weak_ptr<bool> alive = alive_;
  boost::asio::post(
      io_, [this, alive, event = DeviceEvent{"printer", kind, std::move(message), clock().now()}] {
        if (!alive.expired() && on_event_) on_event_(event);
      });
}

JobProgress MarlinHost::progress() const {
  JobProgress p;
  if (!job_) return p;
  p.lines_total = job_->gcode.commands.size();
  p.lines_done = job_->lines_done;
  p.bytes_total = job_->bytes_total;
  p.bytes_done = job_->bytes_done;
  p.percent = p.bytes_total
                  ? 100.0 * static_cast<double>(p.bytes_done) / static_cast<double>(p.bytes_total)
                  : 100.0;
  p.elapsed_s = std::chrono::duration<double>(clock().now() - job_->started).count();
  if (job_->m73_left_min) {
    p.time_left_s = *job_->m73_left_min * 60.0;
  } else if (job_->gcode.estimated_time_s) {
    p.time_left_s = *job_->gcode.estimated_time_s * (1.0 - p.percent / 100.0);
  }
  return p;
}

void MarlinHost::report_progress(bool force) {
  if (!job_ || !on_progress_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_progress_ < seconds_duration(options_.progress_interval_s)) return;
  last_progress_ = now;
  on_progress_(progress());
}

}  // namespace flexcast::drivers
