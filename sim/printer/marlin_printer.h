#pragma once
// A Marlin 2.1-dialect printer firmware as a pure model: bytes in at a device time, bytes out,
// no I/O. The transport (printer_port.h) feeds it the bytes that arrived over the emulated line
// and calls advance() at next_event_s().
//
//   bytes ─► RX buffer (128 B, overrun drops) ─► line assembly (96 B, `;` comments)
//        ─► N/checksum check ──error──► "Error:...Last Line: n" "Resend: n+1" "ok", RX flushed
//        ─► command queue (4) ─► executor ─► planner (16 moves) ─► motion clock
//                                  └─ waits (M400, G28, G4, M109/M190, full planner) with
//                                     "echo:busy: processing" every keep-alive interval;
//                                     M0/M1 wait for M108 with "echo:busy: paused for user"
//                                  G60 saves the position in a slot, G61 moves back to it
// `ok` is sent when a command has been processed (a move planned, not finished; M400 waits for
// the motion). The emergency parser acts on M112 and M108 as soon as they arrive.

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "sim/fault_spec.h"

namespace flexcast::sim {

/// Configuration of the simulated printer.
struct PrinterOptions {
  double time_scale = 1;                 ///< device seconds per wall second
  double keepalive_interval_wall_s = 2;  ///< `busy: processing` period (Marlin's default 2 s)
  double boot_time_wall_s = 0.3;         ///< after a reset, input is ignored for this long
  bool advanced_ok = false;              ///< answer `ok N<n> P<planner free> B<queue free>`
  double ambient_c = 25;                 ///< room temperature, °C
  double hotend_time_constant_s = 15;    ///< first-order heating/cooling time constant, s
  double bed_time_constant_s = 60;       ///< first-order heating/cooling time constant, s
  double max_feedrate_mm_per_s = 300;    ///< feedrate cap of every move, mm/s
  double acceleration_mm_per_s2 = 1500;  ///< trapezoid acceleration, mm/s²
  double homing_feedrate_mm_per_s = 50;  ///< G28 speed, mm/s
  std::uint64_t seed = 1;                ///< random stream of the faults
  PrinterFaults faults;                  ///< injected faults
};

/// Counters for tests and benches.
struct PrinterStats {
  std::uint64_t bytes_received = 0;     ///< bytes that reached the RX buffer or were dropped
  std::uint64_t bytes_dropped = 0;      ///< bytes lost to RX overrun (or during boot)
  std::uint64_t line_errors = 0;        ///< Resend requests sent
  std::uint64_t commands_executed = 0;  ///< commands processed
  std::uint64_t resets = 0;             ///< reboots (reset_at_line fault)
  std::uint64_t oks_dropped = 0;        ///< `ok`s lost to the drop_ok fault
};

/// The simulated firmware.
class MarlinPrinter {
 public:
  /// Boots at device time 0 (the banner is in the first take_output()).
  explicit MarlinPrinter(const PrinterOptions& options = {});

  /// Bytes that finished arriving on the line at device time `now_s`.
  void receive(std::string_view bytes, double now_s);
  /// Runs the firmware up to device time `now_s`.
  void advance(double now_s);
  /// Device time of the next internal event (infinity when idle).
  double next_event_s() const;
  /// Bytes the firmware wrote since the last call.
  std::string take_output();
  /// Commands executed since the last call, as text without N and checksum.
  std::vector<std::string> take_executed();
  /// True after kill() (M112, thermal runaway): nothing is processed any more.
  bool halted() const { return halted_; }
  /// Counters.
  const PrinterStats& stats() const { return stats_; }
  /// Hotend temperature at `now_s`, °C.
  double hotend_c(double now_s) const { return hotend_.temperature(now_s); }
  /// Bed temperature at `now_s`, °C.
  double bed_c(double now_s) const { return bed_.temperature(now_s); }
  /// Moves in the planner at the last advance().
  std::size_t planned_moves() const { return planner_end_s_.size(); }
  /// Commands read from RX and waiting behind the one executing (at most BUFSIZE = 4).
  std::size_t queued_commands() const { return queue_.size(); }
  /// Bytes received and not yet read into a command.
  std::size_t rx_bytes() const { return rx_.size(); }

 private:
  struct Heater {
    double start_c = 25, start_s = 0, target_c = 0, ambient_c = 25, tau_s = 15;
    double setpoint() const { return target_c > 0 ? target_c : ambient_c; }
    double temperature(double t) const;
    void set_target(double target, double now_s);
    double time_to_reach(double window_c, double now_s) const;
  };
  using Position = std::array<double, 4>;    // X Y Z E, mm
  static constexpr int kSavedPositions = 1;  // SAVED_POSITIONS (G60/G61 slots)
  enum class Wait { kNone, kPlannerSlot, kSync, kUntil, kHeating, kUser };
  enum class AfterSync { kNothing, kHome, kDwell, kUser };
  struct Active {
    std::string command;
    std::optional<long> line_number;
    Wait wait = Wait::kNone;
    AfterSync after_sync = AfterSync::kNothing;
    double until_s = 0;
    double sync_extra_s = 0;
    double move_s = 0;
    bool heating_bed = false;
  };
  struct Queued {
    std::string command;
    std::optional<long> line_number;
  };

  void boot(double now_s);
  void kill(double now_s, std::string_view reason_line);
  void drain_rx(double now_s);
  void on_line(std::string line, double now_s);
  void line_error(std::string_view text, double now_s);
  void start_command(Queued command, double now_s);

  // One handler per G-code, looked up by handler_for() (Klipper's register_command): the handler
  // edits the state and says how the command ends. `number` is the code ("G91" → 91).
  enum class Outcome {
    kOk,       // done: the `ok` is sent now
    kWait,     // blocking: the command becomes active_ until try_finish() retires it
    kReplied,  // the handler wrote its own reply (M105) or none (M112)
  };
  using Handler = Outcome (MarlinPrinter::*)(Active& a, int number, double now_s);
  static Handler handler_for(char letter, int number);
  Outcome cmd_linear_move(Active& a, int number, double now_s);           // G0 G1
  Outcome cmd_dwell(Active& a, int number, double now_s);                 // G4, M0 M1
  Outcome cmd_home(Active& a, int number, double now_s);                  // G28
  Outcome cmd_save_position(Active& a, int number, double now_s);         // G60
  Outcome cmd_return_to_saved(Active& a, int number, double now_s);       // G61
  Outcome cmd_positioning_mode(Active& a, int number, double now_s);      // G90 G91
  Outcome cmd_set_position(Active& a, int number, double now_s);          // G92
  Outcome cmd_extruder_mode(Active& a, int number, double now_s);         // M82 M83
  Outcome cmd_finish_moves(Active& a, int number, double now_s);          // M18 M84 M400
  Outcome cmd_set_temperature(Active& a, int number, double now_s);       // M104 M140
  Outcome cmd_wait_for_temperature(Active& a, int number, double now_s);  // M109 M190
  Outcome cmd_report_temperature(Active& a, int number, double now_s);    // M105
  Outcome cmd_fan(Active& a, int number, double now_s);                   // M106 M107
  Outcome cmd_set_line_number(Active& a, int number, double now_s);       // M110
  Outcome cmd_kill(Active& a, int number, double now_s);                  // M112
  Outcome cmd_report_position(Active& a, int number, double now_s);       // M114
  Outcome cmd_firmware_info(Active& a, int number, double now_s);         // M115
  Outcome cmd_autoreport(Active& a, int number, double now_s);            // M155
  Outcome cmd_accept(Active& a, int number, double now_s);                // M108 M117
  bool drop_ok_fault();
  void set_feedrate(std::string_view command);
  std::optional<std::size_t> saved_slot(std::string_view command);
  bool try_finish(double now_s);
  void send_ok(const Active& command);
  void retire_moves(double now_s);
  double plan_move(double duration_s, double now_s);
  bool move_to(const Position& target, Active& a, double now_s);
  double motion_end_s() const;
  std::string temperature_text(double now_s) const;
  void emergency_parse(char c, double now_s);
  double to_device(double wall_s) const { return wall_s * options_.time_scale; }

  PrinterOptions options_;
  std::mt19937_64 rng_;
  PrinterStats stats_;
  std::string output_;
  std::vector<std::string> executed_;

  std::deque<char> rx_;
  std::string line_;
  bool line_skip_ = false;  // in a comment or past MAX_CMD_SIZE
  std::string emergency_line_;
  std::deque<Queued> queue_;
  std::optional<Active> active_;
  std::deque<double> planner_end_s_;
  long last_n_ = 0;
  bool halted_ = false;
  double booting_until_s_ = 0;
  bool reset_done_ = false;
  bool banner_pending_ = false;

  Position pos_ = {0, 0, 0, 0};                                           // X Y Z E, mm
  std::array<std::optional<Position>, kSavedPositions> saved_positions_;  // G60 slots
  bool relative_ = false;
  bool relative_e_ = false;
  double feedrate_mm_per_s_ = 25;
  int fan_ = 0;
  Heater hotend_;
  Heater bed_;
  double autoreport_interval_s_ = 0;  // device seconds, 0 = off
  double next_autoreport_s_ = std::numeric_limits<double>::infinity();
  double next_busy_s_ = std::numeric_limits<double>::infinity();
  double next_wait_report_s_ = std::numeric_limits<double>::infinity();
  bool runaway_done_ = false;
};

}  // namespace flexcast::sim
