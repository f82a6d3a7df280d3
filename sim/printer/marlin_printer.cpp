#include "sim/printer/marlin_printer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "firmware_protocols/marlin/line_framing.h"
#include "firmware_protocols/marlin/response_parser.h"

namespace flexcast::sim {
namespace {

constexpr std::size_t kPlannerBlocks = 16;        // BLOCK_BUFFER_SIZE
constexpr double kTempWindowC = 1.0;              // TEMP_WINDOW / TEMP_BED_WINDOW
constexpr double kResidencyS = 10.0;              // TEMP_RESIDENCY_TIME / TEMP_BED_RESIDENCY_TIME
constexpr double kHotendMaxTargetC = 260.0;       // HEATER_0_MAXTEMP 275 - HOTEND_OVERSHOOT 15
constexpr double kBedMaxTargetC = 140.0;          // BED_MAXTEMP 150 - BED_OVERSHOOT 10
constexpr double kWaitReportWallS = 1.0;          // M109/M190 print temperatures every second
constexpr double kHomingBumpS = 0.5;              // back-off and slow re-approach of G28
constexpr double kStepsPerMm[3] = {80, 80, 400};  // DEFAULT_AXIS_STEPS_PER_UNIT X Y Z (M114 counts)
constexpr std::string_view kKilled = "Error:Printer halted. kill() called!\n";

// Value of parameter `letter` in a command ("G1 X10 F300", 'X' → 10).
std::optional<double> param(std::string_view command, char letter) {
  for (std::size_t i = 1; i < command.size(); ++i) {
    if (command[i] == letter && command[i - 1] == ' ') {
      double value = 0;
      const char* begin = command.data() + i + 1;
      const char* end = command.data() + command.size();
      if (begin < end && *begin == '+') ++begin;
      auto [ptr, ec] = std::from_chars(begin, end, value);
      if (ec == std::errc() && ptr != begin) return value;
      return 0.0;  // a letter without a number, like "G28 X"
    }
  }
  return std::nullopt;
}

bool has_letter(std::string_view command, char letter) {
  for (std::size_t i = 1; i < command.size(); ++i) {
    if (command[i] == letter && command[i - 1] == ' ') return true;
  }
  return false;
}

constexpr std::array<char, 4> kAxes = {'X', 'Y', 'Z', 'E'};  // the order of Position

// Whether G28/G61 acts on axis `i` (0..2): the axes it names, X Y Z when it names none.
bool xyz_selected(std::string_view command, std::size_t i) {
  const bool any = has_letter(command, 'X') || has_letter(command, 'Y') || has_letter(command, 'Z');
  return !any || has_letter(command, kAxes[i]);
}

// "G1 X2" → ('G', 1); nullopt when the command does not start with a letter and a number.
std::optional<std::pair<char, int>> command_code(std::string_view command) {
  if (command.size() < 2 || (command[0] != 'G' && command[0] != 'M' && command[0] != 'T')) {
    return std::nullopt;
  }
  int code = 0;
  auto [ptr, ec] = std::from_chars(command.data() + 1, command.data() + command.size(), code);
  if (ec != std::errc() || ptr == command.data() + 1) return std::nullopt;
  if (ptr != command.data() + command.size() && *ptr != ' ' && *ptr != '.') return std::nullopt;
  return std::make_pair(command[0], code);
}

std::string format2(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", value);
  return buffer;
}

}  // namespace

double MarlinPrinter::Heater::temperature(double t) const {
  const double dt = std::max(0.0, t - start_s);
  return setpoint() + (start_c - setpoint()) * std::exp(-dt / tau_s);
}

void MarlinPrinter::Heater::set_target(double target, double now_s) {
  start_c = temperature(now_s);
  start_s = now_s;
  target_c = target;
}

double MarlinPrinter::Heater::time_to_reach(double window_c, double now_s) const {
  const double gap = std::abs(temperature(now_s) - setpoint());
  if (gap <= window_c) return 0;
  return tau_s * std::log(gap / window_c) + 1e-6;
}

MarlinPrinter::MarlinPrinter(const PrinterOptions& options)
    : options_(options), rng_(options.seed) {
  hotend_ = {options.ambient_c, 0, 0, options.ambient_c, options.hotend_time_constant_s};
  bed_ = {options.ambient_c, 0, 0, options.ambient_c, options.bed_time_constant_s};
  boot(0);
  booting_until_s_ = 0;  // power-on: the banner is ready at once
}

void MarlinPrinter::boot(double now_s) {
  rx_.clear();
  line_.clear();
  line_skip_ = false;
  emergency_line_.clear();
  queue_.clear();
  active_.reset();
  planner_end_s_.clear();
  last_n_ = 0;
  std::fill(std::begin(pos_), std::end(pos_), 0.0);
  saved_positions_ = {};  // RAM: a reboot forgets the G60 slots
  relative_ = false;
  relative_e_ = false;
  feedrate_mm_per_s_ = 25;
  fan_ = 0;
  hotend_.set_target(0, now_s);
  bed_.set_target(0, now_s);
  autoreport_interval_s_ = 0;
  next_autoreport_s_ = std::numeric_limits<double>::infinity();
  next_busy_s_ = std::numeric_limits<double>::infinity();
  next_wait_report_s_ = std::numeric_limits<double>::infinity();
  booting_until_s_ = now_s + to_device(options_.boot_time_wall_s);
  banner_pending_ = true;
}

void MarlinPrinter::kill(double now_s, std::string_view reason_line) {
  output_ += reason_line;
  output_ += kKilled;
  halted_ = true;
  hotend_.set_target(0, now_s);
  bed_.set_target(0, now_s);
  active_.reset();
  queue_.clear();
  rx_.clear();
}

void MarlinPrinter::receive(std::string_view bytes, double now_s) {
  advance(now_s);
  for (char c : bytes) {
    ++stats_.bytes_received;
    if (halted_) continue;
    if (banner_pending_ || now_s < booting_until_s_) {
      ++stats_.bytes_dropped;
      continue;
    }
    emergency_parse(c, now_s);
    if (halted_) continue;
    if (rx_.size() >= marlin::kRxBufferBytes) {
      ++stats_.bytes_dropped;
      continue;
    }
    rx_.push_back(c);
    // The main loop reads and runs commands between bytes unless a command is blocking.
    if ((c == '\n' || c == '\r') && !active_) advance(now_s);
  }
  advance(now_s);
}

void MarlinPrinter::emergency_parse(char c, double now_s) {
  if (c != '\n' && c != '\r') {
    if (emergency_line_.size() < marlin::kMaxCommandBytes) emergency_line_ += c;
    return;
  }
  std::string_view text = emergency_line_;
  if (!text.empty() && text.front() == 'N') {
    const auto space = text.find(' ');
    text = space == std::string_view::npos ? std::string_view() : text.substr(space + 1);
  }
  text = text.substr(0, text.find('*'));
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (text == "M112" || text.rfind("M112 ", 0) == 0) {
    executed_.emplace_back("M112");
    kill(now_s, "");
  } else if ((text == "M108" || text.rfind("M108 ", 0) == 0) && active_ &&
             (active_->wait == Wait::kHeating || active_->wait == Wait::kUser)) {
    active_->until_s = now_s;  // wait_for_heatup = wait_for_user = false
  }
  emergency_line_.clear();
}

void MarlinPrinter::drain_rx(double now_s) {
  while (!rx_.empty() && queue_.size() < marlin::kCommandQueueSlots && !halted_) {
    const char c = rx_.front();
    rx_.pop_front();
    if (c == '\n' || c == '\r') {
      std::string line = std::move(line_);
      line_.clear();
      line_skip_ = false;
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      on_line(std::move(line), now_s);
      if (banner_pending_) return;  // rebooted
    } else if (!line_skip_) {
      if (c == ';') {
        line_skip_ = true;
      } else {
        line_ += c;
        if (line_.size() >= marlin::kMaxCommandBytes - 1) line_skip_ = true;  // overflow
      }
    }
  }
}

void MarlinPrinter::on_line(std::string line, double now_s) {
  if (options_.faults.corrupt_probability > 0 &&
      std::uniform_real_distribution<double>(0, 1)(rng_) < options_.faults.corrupt_probability) {
    const auto star = line.rfind('*');
    const std::size_t body = star == std::string::npos ? line.size() : star;
    if (body >= 2) {
      const std::size_t at = std::uniform_int_distribution<std::size_t>(1, body - 1)(rng_);
      constexpr std::string_view kReplacements = "0123456789XYZEFGM";
      char replacement = line[at];
      while (replacement == line[at]) {
        replacement = kReplacements[std::uniform_int_distribution<std::size_t>(
            0, kReplacements.size() - 1)(rng_)];
      }
      line[at] = replacement;
    }
  }
  const marlin::ReceivedLine received = marlin::parse_received_line(line);
  if (received.line_number && options_.faults.reset_at_line >= 0 && !reset_done_ &&
      *received.line_number == options_.faults.reset_at_line && !received.is_m110) {
    reset_done_ = true;
    ++stats_.resets;
    boot(now_s);
    return;
  }
  const marlin::LineCheck check = marlin::check_received_line(received, last_n_);
  if (check != marlin::LineCheck::kAccepted) {
    line_error(marlin::line_error_text(check), now_s);
    return;
  }
  if (received.line_number) last_n_ = *received.line_number;
  if (received.command.empty() && !received.line_number)
    return;  // a numbered empty line gets its ok
  queue_.push_back({received.command, received.line_number});
}

void MarlinPrinter::line_error(std::string_view text, double) {
  output_ += "Error:";
  output_ += text;
  output_ += std::to_string(last_n_) + "\nResend: " + std::to_string(last_n_ + 1) + "\nok\n";
  rx_.clear();
  line_.clear();
  line_skip_ = false;
  ++stats_.line_errors;
}

void MarlinPrinter::retire_moves(double now_s) {
  while (!planner_end_s_.empty() && planner_end_s_.front() <= now_s) planner_end_s_.pop_front();
}

double MarlinPrinter::plan_move(double duration_s, double now_s) {
  const double start = planner_end_s_.empty() ? now_s : std::max(now_s, planner_end_s_.back());
  planner_end_s_.push_back(start + duration_s);
  return start + duration_s;
}

std::string MarlinPrinter::temperature_text(double now_s) const {
  auto power = [&](const Heater& h) {
    if (h.target_c <= 0) return 0;
    return std::clamp(static_cast<int>(std::lround(20 + 10 * (h.target_c - h.temperature(now_s)))),
                      0, 127);
  };
  marlin::TemperatureReport report;
  report.has_hotend = report.has_bed = true;
  report.hotend_c = hotend_.temperature(now_s);
  report.hotend_target_c = hotend_.target_c;
  report.bed_c = bed_.temperature(now_s);
  report.bed_target_c = bed_.target_c;
  report.hotend_power = power(hotend_);
  report.bed_power = power(bed_);
  return marlin::temperature_text(report);
}

bool MarlinPrinter::drop_ok_fault() {
  if (options_.faults.drop_ok_probability <= 0 ||
      std::uniform_real_distribution<double>(0, 1)(rng_) >= options_.faults.drop_ok_probability) {
    return false;
  }
  ++stats_.oks_dropped;
  return true;
}

void MarlinPrinter::send_ok(const Active& command) {
  if (drop_ok_fault()) return;
  output_ += "ok";
  if (options_.advanced_ok) {
    if (command.line_number) output_ += " N" + std::to_string(*command.line_number);
    output_ += " P" + std::to_string(kPlannerBlocks - planner_end_s_.size()) + " B" +
               std::to_string(marlin::kCommandQueueSlots - queue_.size());
  }
  output_ += '\n';
}

MarlinPrinter::Handler MarlinPrinter::handler_for(char letter, int number) {
  struct Entry {
    char letter;
    int number;
    Handler handler;
  };
  static constexpr Entry kCommands[] = {
      {'G', 0, &MarlinPrinter::cmd_linear_move},
      {'G', 1, &MarlinPrinter::cmd_linear_move},
      {'G', 4, &MarlinPrinter::cmd_dwell},
      {'G', 28, &MarlinPrinter::cmd_home},
      {'G', 60, &MarlinPrinter::cmd_save_position},
      {'G', 61, &MarlinPrinter::cmd_return_to_saved},
      {'G', 90, &MarlinPrinter::cmd_positioning_mode},
      {'G', 91, &MarlinPrinter::cmd_positioning_mode},
      {'G', 92, &MarlinPrinter::cmd_set_position},
      {'M', 0, &MarlinPrinter::cmd_dwell},
      {'M', 1, &MarlinPrinter::cmd_dwell},
      {'M', 18, &MarlinPrinter::cmd_finish_moves},
      {'M', 82, &MarlinPrinter::cmd_extruder_mode},
      {'M', 83, &MarlinPrinter::cmd_extruder_mode},
      {'M', 84, &MarlinPrinter::cmd_finish_moves},
      {'M', 104, &MarlinPrinter::cmd_set_temperature},
      {'M', 105, &MarlinPrinter::cmd_report_temperature},
      {'M', 106, &MarlinPrinter::cmd_fan},
      {'M', 107, &MarlinPrinter::cmd_fan},
      {'M', 108, &MarlinPrinter::cmd_accept},
      {'M', 109, &MarlinPrinter::cmd_wait_for_temperature},
      {'M', 110, &MarlinPrinter::cmd_set_line_number},
      {'M', 112, &MarlinPrinter::cmd_kill},
      {'M', 114, &MarlinPrinter::cmd_report_position},
      {'M', 115, &MarlinPrinter::cmd_firmware_info},
      {'M', 117, &MarlinPrinter::cmd_accept},
      {'M', 140, &MarlinPrinter::cmd_set_temperature},
      {'M', 155, &MarlinPrinter::cmd_autoreport},
      {'M', 190, &MarlinPrinter::cmd_wait_for_temperature},
      {'M', 400, &MarlinPrinter::cmd_finish_moves},
  };
  for (const Entry& entry : kCommands) {
    if (entry.letter == letter && entry.number == number) return entry.handler;
  }
  return nullptr;
}

void MarlinPrinter::start_command(Queued queued, double now_s) {
  Active a{queued.command, queued.line_number};
  if (queued.command.empty()) {
    send_ok(a);
    return;
  }
  executed_.push_back(queued.command);
  ++stats_.commands_executed;
  const auto code = command_code(a.command);
  const Handler handler = code ? handler_for(code->first, code->second) : nullptr;
  if (!handler) {
    output_ += "echo:Unknown command: \"" + a.command + "\"\n";
    send_ok(a);
    return;
  }
  switch ((this->*handler)(a, code->second, now_s)) {
    case Outcome::kOk:
      send_ok(a);
      return;
    case Outcome::kReplied:
      return;
    case Outcome::kWait:
      break;
  }
  if (a.wait != Wait::kHeating) {
    next_busy_s_ = now_s + to_device(options_.keepalive_interval_wall_s);
  }
  active_ = std::move(a);
}

void MarlinPrinter::set_feedrate(std::string_view command) {
  if (auto f = param(command, 'F'); f && *f > 0) feedrate_mm_per_s_ = *f / 60.0;  // mm/min
}

std::optional<std::size_t> MarlinPrinter::saved_slot(std::string_view command) {
  const int slot = static_cast<int>(param(command, 'S').value_or(0));
  if (slot < 0 || slot >= kSavedPositions) {
    output_ += "echo:Invalid slot. Total: " + std::to_string(kSavedPositions) + "\n";
    return std::nullopt;
  }
  return static_cast<std::size_t>(slot);
}

MarlinPrinter::Outcome MarlinPrinter::cmd_linear_move(Active& a, int, double now_s) {
  set_feedrate(a.command);
  Position target = pos_;
  for (std::size_t i = 0; i < kAxes.size(); ++i) {
    if (auto v = param(a.command, kAxes[i])) {
      const bool relative = kAxes[i] == 'E' ? relative_e_ : relative_;
      target[i] = relative ? pos_[i] + *v : *v;
    }
  }
  return move_to(target, a, now_s) ? Outcome::kOk : Outcome::kWait;
}

// G4 and M0/M1: finish the moves, then wait P milliseconds or S seconds; M0/M1 also end on M108
// (and wait for it forever when no time is given).
MarlinPrinter::Outcome MarlinPrinter::cmd_dwell(Active& a, int, double) {
  a.wait = Wait::kSync;
  a.after_sync = a.command[0] == 'G' ? AfterSync::kDwell : AfterSync::kUser;
  if (auto p = param(a.command, 'P')) a.sync_extra_s = *p / 1000.0;
  if (auto s = param(a.command, 'S')) a.sync_extra_s = *s;
  return Outcome::kWait;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_home(Active& a, int, double) {
  a.wait = Wait::kSync;
  a.after_sync = AfterSync::kHome;
  return Outcome::kWait;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_save_position(Active& a, int, double) {
  if (const auto slot = saved_slot(a.command)) saved_positions_[*slot] = pos_;
  return Outcome::kOk;
}

// Back to a G60 slot, always absolute: the named axes (saved + the value given, if any), X Y Z
// when none is named; E is never moved. An unsaved slot does nothing.
MarlinPrinter::Outcome MarlinPrinter::cmd_return_to_saved(Active& a, int, double now_s) {
  set_feedrate(a.command);
  const auto slot = saved_slot(a.command);
  if (!slot || !saved_positions_[*slot]) return Outcome::kOk;
  const Position& saved = *saved_positions_[*slot];
  Position target = pos_;
  for (std::size_t i = 0; i < 3; ++i) {
    if (xyz_selected(a.command, i)) target[i] = saved[i] + param(a.command, kAxes[i]).value_or(0.0);
  }
  return move_to(target, a, now_s) ? Outcome::kOk : Outcome::kWait;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_positioning_mode(Active&, int number, double) {
  relative_ = relative_e_ = number == 91;
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_set_position(Active& a, int, double) {
  bool any = false;
  for (std::size_t i = 0; i < kAxes.size(); ++i) {
    if (auto v = param(a.command, kAxes[i])) {
      pos_[i] = *v;
      any = true;
    }
  }
  if (!any) std::fill(std::begin(pos_), std::end(pos_), 0.0);
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_extruder_mode(Active&, int number, double) {
  relative_e_ = number == 83;
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_finish_moves(Active& a, int, double) {
  a.wait = Wait::kSync;
  return Outcome::kWait;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_set_temperature(Active& a, int number, double now_s) {
  const bool bed = number == 140;
  if (auto s = param(a.command, 'S')) {
    (bed ? bed_ : hotend_)
        .set_target(std::clamp(*s, 0.0, bed ? kBedMaxTargetC : kHotendMaxTargetC), now_s);
  }
  return Outcome::kOk;
}

// M109/M190 S waits for heating only, R for heating or cooling; no S or R does nothing.
MarlinPrinter::Outcome MarlinPrinter::cmd_wait_for_temperature(Active& a, int number,
                                                               double now_s) {
  const bool bed = number == 190;
  Heater& heater = bed ? bed_ : hotend_;
  const auto s = param(a.command, 'S');
  const auto r = param(a.command, 'R');
  if (!s && !r) return Outcome::kOk;
  heater.set_target(std::clamp(s ? *s : *r, 0.0, bed ? kBedMaxTargetC : kHotendMaxTargetC), now_s);
  const bool cooling = heater.temperature(now_s) > heater.target_c;
  if (heater.target_c <= 0 || (cooling && !r)) return Outcome::kOk;
  a.wait = Wait::kHeating;
  a.heating_bed = bed;
  a.until_s = now_s + heater.time_to_reach(kTempWindowC, now_s) + kResidencyS;
  next_wait_report_s_ = now_s + to_device(kWaitReportWallS);
  return Outcome::kWait;
}

// The report rides on the `ok` line ("ok T:..."), which the drop_ok fault can lose.
MarlinPrinter::Outcome MarlinPrinter::cmd_report_temperature(Active&, int, double now_s) {
  if (!drop_ok_fault()) output_ += "ok " + temperature_text(now_s) + "\n";
  return Outcome::kReplied;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_fan(Active& a, int number, double) {
  fan_ = number == 107
             ? 0
             : static_cast<int>(std::clamp(param(a.command, 'S').value_or(255.0), 0.0, 255.0));
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_set_line_number(Active& a, int, double) {
  if (auto n = param(a.command, 'N')) last_n_ = std::lround(*n);
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_kill(Active&, int, double now_s) {
  kill(now_s, "");
  return Outcome::kReplied;
}

// Position and stepper counts, "X:1.00 Y:2.00 Z:0.50 E:0.00 Count X:80 Y:160 Z:200".
MarlinPrinter::Outcome MarlinPrinter::cmd_report_position(Active&, int, double) {
  output_ += "X:" + format2(pos_[0]) + " Y:" + format2(pos_[1]) + " Z:" + format2(pos_[2]) +
             " E:" + format2(pos_[3]) +
             " Count X:" + std::to_string(std::lround(pos_[0] * kStepsPerMm[0])) +
             " Y:" + std::to_string(std::lround(pos_[1] * kStepsPerMm[1])) +
             " Z:" + std::to_string(std::lround(pos_[2] * kStepsPerMm[2])) + "\n";
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_firmware_info(Active&, int, double) {
  output_ +=
      "FIRMWARE_NAME:Marlin 2.1.2.1 (FlexCast cellsim) "
      "SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin "
      "PROTOCOL_VERSION:1.0 MACHINE_TYPE:FlexCast support printer EXTRUDER_COUNT:1\n"
      "Cap:AUTOREPORT_TEMP:1\nCap:EMERGENCY_PARSER:1\nCap:ADVANCED_OK:";
  output_ += options_.advanced_ok ? "1\n" : "0\n";
  return Outcome::kOk;
}

MarlinPrinter::Outcome MarlinPrinter::cmd_autoreport(Active& a, int, double now_s) {
  const double s = std::max(0.0, param(a.command, 'S').value_or(1.0));
  autoreport_interval_s_ = to_device(s);
  next_autoreport_s_ =
      s > 0 ? now_s + autoreport_interval_s_ : std::numeric_limits<double>::infinity();
  return Outcome::kOk;
}

// M108 (acted on by the emergency parser) and M117 (no display) only answer `ok`.
MarlinPrinter::Outcome MarlinPrinter::cmd_accept(Active&, int, double) {
  return Outcome::kOk;
}

bool MarlinPrinter::move_to(const Position& target, Active& a, double now_s) {
  double delta[4];
  for (int i = 0; i < 4; ++i) delta[i] = target[i] - pos_[i];
  pos_ = target;
  double distance = std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]);
  if (distance == 0) distance = std::abs(delta[3]);
  if (distance == 0) return true;
  const double v = std::min(feedrate_mm_per_s_, options_.max_feedrate_mm_per_s);
  const double a_mm_s2 = options_.acceleration_mm_per_s2;
  a.move_s =
      distance >= v * v / a_mm_s2 ? distance / v + v / a_mm_s2 : 2 * std::sqrt(distance / a_mm_s2);
  if (planner_end_s_.size() < kPlannerBlocks) {
    plan_move(a.move_s, now_s);
    return true;
  }
  a.wait = Wait::kPlannerSlot;
  return false;
}

bool MarlinPrinter::try_finish(double now_s) {
  Active& a = *active_;
  switch (a.wait) {
    case Wait::kPlannerSlot:
      if (planner_end_s_.size() >= kPlannerBlocks) return false;
      plan_move(a.move_s, now_s);
      break;
    case Wait::kSync:
      if (!planner_end_s_.empty()) return false;
      if (a.after_sync == AfterSync::kNothing) break;
      if (a.after_sync == AfterSync::kHome) {
        double longest = 0;
        for (std::size_t i = 0; i < 3; ++i) {
          if (xyz_selected(a.command, i)) {
            longest = std::max(longest, std::abs(pos_[i]) / options_.homing_feedrate_mm_per_s);
            pos_[i] = 0;
          }
        }
        a.sync_extra_s = longest + kHomingBumpS;
      }
      if (a.after_sync == AfterSync::kUser) {
        a.wait = Wait::kUser;
        a.until_s =
            a.sync_extra_s > 0 ? now_s + a.sync_extra_s : std::numeric_limits<double>::infinity();
        return true;
      }
      a.wait = Wait::kUntil;
      a.until_s = now_s + a.sync_extra_s;
      return true;
    case Wait::kUntil:
    case Wait::kHeating:
    case Wait::kUser:
      if (now_s < a.until_s) return false;
      break;
    case Wait::kNone:
      break;
  }
  send_ok(a);
  active_.reset();
  next_busy_s_ = std::numeric_limits<double>::infinity();
  next_wait_report_s_ = std::numeric_limits<double>::infinity();
  return true;
}

void MarlinPrinter::advance(double now_s) {
  if (halted_) return;
  if (banner_pending_) {
    if (now_s < booting_until_s_) return;
    output_ +=
        "start\necho:Marlin 2.1.2.1 (FlexCast cellsim)\n"
        "echo: Last Updated: 2023-07-28 | Author: (FlexCast)\n"
        "echo: Free Memory: 2612  PlannerBufferBytes: 1216\n";
    banner_pending_ = false;
  }
  if (options_.faults.thermal_runaway_at_s >= 0 && !runaway_done_ &&
      now_s >= options_.faults.thermal_runaway_at_s) {
    runaway_done_ = true;
    kill(now_s, "Error:Thermal Runaway, system stopped! Heater_ID: 0\n");
    return;
  }
  for (int guard = 0; guard < 100000; ++guard) {
    retire_moves(now_s);
    bool progress = false;
    if (active_) progress = try_finish(now_s);
    if (!active_) {
      const std::size_t before = rx_.size();
      drain_rx(now_s);
      if (halted_ || banner_pending_) return;
      if (!queue_.empty()) {
        Queued next = std::move(queue_.front());
        queue_.pop_front();
        start_command(std::move(next), now_s);
        progress = true;
        if (halted_) return;
      } else if (rx_.size() != before) {
        progress = true;
      }
    }
    if (!progress) break;
  }
  if (active_ && active_->wait != Wait::kHeating && now_s >= next_busy_s_) {
    output_ +=
        active_->wait == Wait::kUser ? "echo:busy: paused for user\n" : "echo:busy: processing\n";
    next_busy_s_ = now_s + to_device(options_.keepalive_interval_wall_s);
  }
  if (active_ && active_->wait == Wait::kHeating && now_s >= next_wait_report_s_) {
    const Heater& h = active_->heating_bed ? bed_ : hotend_;
    const double remaining = active_->until_s - now_s;
    const bool residing = std::abs(h.temperature(now_s) - h.setpoint()) <= kTempWindowC;
    output_ += ' ';
    output_ += temperature_text(now_s);
    output_ += " W:";
    output_ += residing ? std::to_string(static_cast<int>(std::ceil(remaining))) : std::string("?");
    output_ += '\n';
    next_wait_report_s_ = now_s + to_device(kWaitReportWallS);
  }
  if (autoreport_interval_s_ > 0 && now_s >= next_autoreport_s_) {
    output_ += ' ';
    output_ += temperature_text(now_s);
    output_ += '\n';
    next_autoreport_s_ = now_s + autoreport_interval_s_;
  }
}

double MarlinPrinter::next_event_s() const {
  double t = std::numeric_limits<double>::infinity();
  if (halted_) return t;
  if (banner_pending_) return booting_until_s_;
  if (options_.faults.thermal_runaway_at_s >= 0 && !runaway_done_) {
    t = std::min(t, options_.faults.thermal_runaway_at_s);
  }
  if (active_) {
    switch (active_->wait) {
      case Wait::kPlannerSlot:
      case Wait::kSync:
        if (!planner_end_s_.empty()) t = std::min(t, planner_end_s_.front());
        break;
      case Wait::kUntil:
      case Wait::kHeating:
      case Wait::kUser:
        t = std::min(t, active_->until_s);
        break;
      case Wait::kNone:
        break;
    }
    t = std::min({t, next_busy_s_, next_wait_report_s_});
  }
  return std::min(t, next_autoreport_s_);
}

std::string MarlinPrinter::take_output() {
  std::string out;
  out.swap(output_);
  const double p = options_.faults.corrupt_reply_probability;
  if (p > 0) {  // one byte of a reply line garbled on its way to the host
    std::size_t start = 0;
    for (auto eol = out.find('\n'); eol != std::string::npos; eol = out.find('\n', start)) {
      if (eol > start && std::uniform_real_distribution<double>(0, 1)(rng_) < p) {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(start, eol - 1)(rng_);
        out[at] = out[at] == '#' ? '%' : '#';
      }
      start = eol + 1;
    }
  }
  return out;
}

std::vector<std::string> MarlinPrinter::take_executed() {
  std::vector<std::string> out;
  out.swap(executed_);
  return out;
}

}  // namespace flexcast::sim
